"""The verdict board, the report's first lines: one short row per headline claim, and the sentences above it.

Also the pieces the claims tables share with it: a claim's name and anchor, its verdict cell, and the short
"what would decide it" (:func:`decide_text`) worded from the stats stage's counts.
"""

from __future__ import annotations

import math
import re
from typing import Any

import pandas as pd

from picker.report.data import StatsBundle, confidence
from picker.report.formatting import Cell, Table, as_float, fmt, fmt_pct, text_cell

#: the CSS class of each verdict (the template's --ok / --bad / --warn colours)
VERDICT_CSS = {"supported": "ok", "not supported": "bad", "inconclusive": "warn"}
#: the mark the HTML board puts before each verdict's word (the word, not the colour or the mark, carries it)
VERDICT_MARKS = {"supported": "✓", "not supported": "✗", "inconclusive": "?"}

#: the board's longest question, in characters: three lines of its PDF column (0.27\linewidth, footnotesize)
BOARD_QUESTION_CHARS = 80
#: the board's longest "what would decide it", in characters: three lines of its PDF column
BOARD_DECIDE_CHARS = 48


def shorten(text: str, limit: int) -> str:
    """``text`` cut at a word boundary to at most ``limit`` characters, "…" marking the cut."""
    if len(text) <= limit:
        return text
    return text[:limit - 1].rsplit(" ", 1)[0].rstrip(",;:") + "…"


def claim_anchor(r: pd.Series) -> str:
    """The HTML anchor of a headline claim's row in the claims table, which the verdict board links to."""
    raw = f"claim-{r['claim_id']}-{r['env']}-{r['scenario']}-{r['variant']}"
    return "".join(ch if ch.isalnum() or ch in "-_" else "-" for ch in raw)


def short_env(env: str, envs: list[str]) -> str:
    """A task's short name in a board label: ``HopperBulletEnv-v0`` -> ``Hopper``, ``Pendulum-v1`` -> ``Pendulum``
    (the id without pybullet's ``BulletEnv`` and the version), or the whole id where two of ``envs`` would share
    it."""
    def short(name: str) -> str:
        return re.sub(r"(BulletEnv)?-v\d+$", "", name) or name

    return short(env) if sum(short(e) == short(env) for e in set(envs)) == 1 else env


def claim_label(r: pd.Series, head: pd.DataFrame) -> str:
    """"C1 similar": a headline claim named by its id, scenario and, only where the board holds several, env (its
    short name, so that the PDF's first column stays narrow) and variant."""
    label = f"{r['claim_id']} {r['scenario']}".strip()
    if head["variant"].nunique() > 1 and r["variant"]:
        label += f"/{r['variant']}"
    if head["env"].nunique() > 1:
        label += f" ({short_env(str(r['env']), [str(e) for e in head['env'].unique()])})"
    return label


def claims_with_cost(stats: StatsBundle) -> pd.DataFrame:
    """claims.csv with claim_cost.csv's seconds per added seed beside each row of its claim."""
    cost = stats["claim_cost"][["claim_id", "env", "scenario", "variant", "seed_cost_seconds"]]
    return stats["claims"].merge(cost, on=["claim_id", "env", "scenario", "variant"], how="left")


def verdict_cell(r: pd.Series) -> Cell:
    """A claims row's verdict in words, classed by its colour."""
    return text_cell(r["verdict"], "verdict " + VERDICT_CSS.get(r["verdict"], ""))


def cpu_text(seconds: float) -> str:
    """"≈ 10 CPU-min", or in CPU-hours from two hours on: a planned cost, rounded as an estimate."""
    minutes = seconds / 60
    return f"≈\u00a0{minutes / 60:.1f} CPU-h" if minutes >= 120 else f"≈\u00a0{max(minutes, 1):.0f} CPU-min"


def decide_text(r: pd.Series) -> str:
    """The board's short "what would decide it": "–" when decided, else "+4 agreeing seeds (≈ 10 CPU-min)",
    "train longer", or why no affordable number of runs decides it. The stats stage's full words stay in the
    claims table (column needed); the counts here are its n_needed and n."""
    if r["verdict"] != "inconclusive":
        return "–"
    needed = str(r["needed"] or "")
    parts = []
    if needed.startswith("train longer") or "; train longer" in needed:
        parts.append("train longer")
    n_needed, n = as_float(r["n_needed"]), as_float(r["n"])
    if math.isfinite(n_needed) and math.isfinite(n):
        more = max(round(n_needed - n), 1)
        unit = str(r["unit"] or "runs")
        words = f"+{more} {unit} not beyond the bound" if "not beyond the bound" in needed else f"+{more} agreeing {unit}"
        cost = as_float(r.get("seed_cost_seconds", math.nan))
        if unit == "seeds" and math.isfinite(cost) and cost > 0:
            words += f" ({cpu_text(more * cost)})"
        parts.append(words)
    elif "split evenly" in needed:
        parts.append(f"{r['unit'] or 'runs'} split evenly; no majority to extend")
    elif "split" in needed:
        parts.append(f"{r['unit'] or 'runs'} split; no affordable number decides it")
    elif "no affordable" in needed:
        parts.append("no affordable number decides it")
    elif needed and not parts:
        parts.append(needed.split(";")[0])
    return shorten("; ".join(parts) or "–", BOARD_DECIDE_CHARS)


def _estimate_cell(r: pd.Series) -> Cell:
    """The headline's estimate: the mean of the quantity (a share in %, a return ratio or difference as a number)."""
    mean = as_float(r["mean"])
    if "share" in str(r["quantity"]):
        return Cell(fmt_pct(mean), {"value": mean})
    return Cell(fmt(mean, 2 if math.isfinite(mean) and abs(mean) < 10 else 0), {"value": mean})


def _beyond_cell(r: pd.Series) -> Cell:
    """"11 of 12 seeds": the runs strictly beyond the bound, the count behind the sign test's fraction."""
    fraction, n = as_float(r["measurement"]), as_float(r["n"])
    if not (math.isfinite(fraction) and math.isfinite(n)) or n <= 0:
        return Cell("–", {"value": fraction, "n": n})
    return Cell(f"{round(fraction * n)} of {round(n)} {r['unit']}", {"value": fraction, "n": n})


def board_table(stats: StatsBundle, meta: dict[str, Any]) -> Table | None:
    """The verdict board: one short line per headline claim (claims.csv headline rows), nothing over three lines.

    Each line: the claim and its question, the estimate (the mean), the runs beyond the bound, the sign test's
    interval of that fraction (drawn against 0.5 in the HTML), the verdict in words, and what would decide it."""
    claims = claims_with_cost(stats)
    head = claims[claims["headline"]]
    if head.empty:
        return None
    rows, css = [], []
    for _, r in head.iterrows():
        label = Cell(claim_label(r, head), link=claim_anchor(r))
        interval = Cell(f"[{fmt(r['ci_low'], 2)}, {fmt(r['ci_high'], 2)}]",
                        {"value": as_float(r["measurement"]), "low": as_float(r["ci_low"]), "high": as_float(r["ci_high"])},
                        "interval")
        verdict = verdict_cell(r)
        rows.append([label, text_cell(shorten(str(r["question"]), BOARD_QUESTION_CHARS)), _estimate_cell(r),
                     _beyond_cell(r), interval, verdict, text_cell(decide_text(r))])
        css.append("board-" + VERDICT_CSS.get(r["verdict"], ""))
    alpha = 1 - confidence(meta)
    return Table(id="board", title="Verdicts at a glance",
                 caption=(f"One line per headline claim: does a typical run (most seeds) beat the claim's bound? "
                          f"Runs beyond: the seeds (or episodes) strictly beyond it; interval: the exact sign test's "
                          f"one-sided bounds on that fraction at {alpha:g} each way, supported above 0.5, not "
                          f"supported below. Mean: the quantity's mean, the estimate. Full words: each claim's subsection, which "
                          f"its name links to."),
                 columns=["claim", "question", "mean", "runs beyond", "interval", "verdict", "what would decide it"],
                 rows=rows, align="lp{0.27\\linewidth}rrrlp{0.17\\linewidth}", row_css=css)


def _open_words(what: str, ids: list[str]) -> str:
    """One clause of the summary's last sentence: the open claims ``ids`` that share the short "what would decide
    it" ``what``."""
    who = ", ".join(ids)
    if what.startswith(("+", "train")):
        return f"{who} {'needs' if len(ids) == 1 else 'need'} {what}"
    if "split evenly" in what:
        return f"{who}: the runs so far split evenly, so no majority for more seeds to agree with"
    if "split" in what:
        return (f"{who}: the runs so far split, and no affordable number of agreeing runs decides "
                f"{'it' if len(ids) == 1 else 'them'}")
    return f"{who}: {what}"


def unbuilt_sentence(stats: StatsBundle) -> list[str]:
    """The scenarios whose members their rule could not split (scenario_checks.csv), in one sentence; [] if none."""
    checks = stats.tables.get("scenario_checks")
    if checks is None or checks.empty:
        return []
    unbuilt = checks[~checks["built"].astype(str).isin(["True", "true"])]
    if unbuilt.empty:
        return []
    several = checks["env"].nunique() > 1
    names = [f"{r['env'] + ' ' if several else ''}{r['scenario']} ({r['reason']}"
             f"{'; ' + str(r['reach']) if isinstance(r.get('reach'), str) and r.get('reach') else ''})"
             for _, r in unbuilt.iterrows()]
    one = len(names) == 1
    return [f"Not built, so no claim is decided on {'it' if one else 'them'} ({'its' if one else 'their'} runs are "
            f"shown): {'; '.join(names)}."]


def board_summary(stats: StatsBundle) -> list[str]:
    """Two to five sentences above the board, from the headline rows: what is decided, what the rest need, and
    which scenarios were not built."""
    claims = claims_with_cost(stats)
    head = claims[claims["headline"]]
    if head.empty:
        return ["No headline claim could be computed from these statistics."] + unbuilt_sentence(stats)
    names = {i: claim_label(r, head) for i, r in head.iterrows()}
    decided = head[head["verdict"] != "inconclusive"]
    open_ = head[head["verdict"] == "inconclusive"]
    out = []
    if decided.empty:
        out.append(f"Nothing is decided at this budget: all {len(head)} headline claims are open.")
    else:
        words = "; ".join(f"{verdict} {', '.join(names[i] for i in group.index)}"
                          for verdict, group in decided.groupby("verdict", sort=False))
        out.append(f"{len(decided)} of {len(head)} headline claims decided at this budget: {words}.")
    if not open_.empty:
        by_decide: dict[str, list[str]] = {}  # open claims grouped by what would decide them, first seen first
        for i, r in open_.iterrows():
            by_decide.setdefault(decide_text(r), []).append(names[i])
        words = [_open_words(what, ids) for what, ids in by_decide.items()]
        out.append(f"{'The rest' if not decided.empty else 'What would decide them'}: {'; '.join(words)}.")
    out += unbuilt_sentence(stats)
    out.append("Each verdict asks whether most runs (seeds) are beyond the claim's bound, by an exact sign test; "
               "the bar is that fraction's interval, against one half.")
    return out
