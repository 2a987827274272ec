"""The claims audit's tables: every headline claim in one short row, each in full, every row of claims.csv, and the
audit's looks (waves.csv); and the sentence that says how every verdict is decided.

The words are the stats stage's (claims.csv's question, method, detail, assumes, needed); the method names and
references come from :mod:`picker.stats.intervals`, so the report says what the code did.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import pandas as pd

from picker.report.board import claim_anchor, claim_label, claims_with_cost, decide_text, shorten, verdict_cell
from picker.report.data import StatsBundle, confidence, is_missing
from picker.report.formatting import Cell, Table, as_float, fmt, fmt_int, int_cell, interval_cell, num_cell, text_cell
from picker.stats.claims import ONE_RUN
from picker.stats.intervals import BETTING, BETTING_CS, HOEFFDING, NO_MEAN, SIGN, SIGN_SEQ, T


#: the columns that name one claims row's claim: its part rows share them (claims.csv)
CLAIM_KEY = ("claim_id", "env", "scenario", "variant", "level", "quantity")
#: the headline claims table's longest question, in characters: three lines of its PDF column (0.3\linewidth)
CLAIMS_QUESTION_CHARS = 80


def _part_count(claims: pd.DataFrame, r: pd.Series) -> int:
    """How many ``part`` rows the claim of row ``r`` has (0: a claim of one part, written without part rows)."""
    parts = claims[(claims["role"] == "part") & (claims["quantity"] == r["quantity"])
                   & (claims["level"] == r["level"])]
    for col in CLAIM_KEY:
        parts = parts[parts[col] == r[col]]
    return len(parts)


def _evidence_text(r: pd.Series, n_parts: int = 0) -> str:
    """"across runs · greedy share · 5 seeds · deciding part k6 (of 2 parts)": the level, the quantity, the samples
    behind a claims row and, when the row names one, the part whose interval it shows (the one that decided it)."""
    n = as_float(r["n"])
    count = f"{round(n)} {r['unit']}" if not math.isnan(n) and n > 0 else f"no {r['unit']}"
    text = f"{r['level']} · {r['quantity']} · {count}"
    if r["part"]:
        text += f" · deciding part {r['part']}" + (f" (of {n_parts} parts)" if n_parts > 1 else "")
    return text


def _claim_scenario(r: pd.Series, several_envs: bool = False) -> Cell:
    """"differ / paper": a claims row's scenario and, where it has one, variant; and its env (task), "differ / paper
    (HopperBulletEnv-v0)", when the claims run on several envs."""
    return text_cell(r["scenario"] + (f" / {r['variant']}" if r.get("variant") else "")
                     + (f" ({r['env']})" if several_envs else ""))


def several_envs(claims: pd.DataFrame) -> bool:
    """Whether the claims run on more than one env (task): then every claims row names its env."""
    return not claims.empty and claims["env"].nunique() > 1


def _needed_cell(r: pd.Series) -> Cell:
    """"What would decide it", and beside an inconclusive verdict what one more seed of the claim costs."""
    text = r["needed"] or "–"
    cost = as_float(r.get("seed_cost_seconds", math.nan))
    if r["verdict"] == "inconclusive" and r["level"] == "across runs" and math.isfinite(cost):
        text += f" (one more seed: {cost / 60:.1f} CPU-min over {fmt_int(r['configurations'])} configurations)"
    return Cell(text, {"n_needed": as_float(r["n_needed"]), "seed_cost_seconds": cost})


def methods_sentence(meta: dict[str, Any]) -> str:
    """What each headline asks, how it is decided, and why no verdict rests on a mean of returns.

    Worded from the stats stage's own method records (:mod:`picker.stats.intervals`), so it stays what they say."""
    alpha = 1 - confidence(meta)
    return (f"Each headline asks what most runs do (column question): is the fraction of runs (seeds) strictly beyond "
            f"the claim's bound above one half? It is decided by the exact sign test (“{SIGN.name}”: "
            f"{SIGN.reference}), one-sided at {alpha:g} each way, which holds for every distribution of returns or "
            f"shares at every n: minority collapses, long tails and ties change the fraction, not the test's error. "
            f"A claim over several parts (terms, members) is supported only if every part is, and not supported if "
            f"any part is at {alpha:g} / parts. Comparisons are paired: a picker of seed s and its baselines of "
            f"seed s share their final-evaluation episodes. The mean stays beside it as the estimate. A share's mean "
            f"gets a betting interval (“{BETTING.name}”, {BETTING.reference}), valid at every n; a return's mean "
            f"gets none (“{NO_MEAN.name}”): the calibrated t interval covers 0.64 for a promised 0.95 at 10 seeds "
            f"when 10% of them collapse (“{T.name}” is not used). Within run, one run's episodes take the same "
            f"sign test; several runs' pooled episodes take Hoeffding's interval (“{HOEFFDING.name}”)."
            + sequential_sentence(meta))


def sequential_sentence(meta: dict[str, Any]) -> str:
    """How a sequential audit keeps its verdicts valid (nothing for a fixed design)."""
    audit = meta.get("audit") or {}
    if not audit.get("sequential"):
        return ""
    looks = ", ".join(str(n) for n in audit.get("looks") or [])
    return (f" This run's audit is sequential: it looked at {looks} picker seeds (planned before any result) and "
            f"stopped when no claim was left to decide or a cap was reached. So that stopping on what it saw keeps "
            f"every verdict valid, the sign test's boundary is group-sequential (“{SIGN_SEQ.name}”: fixed in advance "
            f"over the planned looks, its exact probability of ever crossing at most alpha), and the shares' means "
            f"get the betting confidence sequence (“{BETTING_CS.name}”: valid uniformly over n). A claim's rows come "
            f"from the look that decided it (column wave).")


def claims_table(stats: StatsBundle, meta: dict[str, Any]) -> Table:
    """The headline verdict of every claim: one short row per (claim, scenario, variant), at the level it rests on;
    each row's id links to the claim's subsection of the per-claim section, which holds the long words."""
    claims = claims_with_cost(stats)
    head = claims[claims["headline"]]
    rows, anchors = [], []
    for _, r in head.iterrows():
        anchors.append(claim_anchor(r) + "-row")
        rows.append([Cell(r["claim_id"], link=claim_anchor(r)), _claim_scenario(r, several_envs(claims)),
                     text_cell(shorten(str(r["question"]), CLAIMS_QUESTION_CHARS)),
                     interval_cell(r["measurement"], r["ci_low"], r["ci_high"], 3),
                     Cell(fmt(as_float(r["mean"])), {"value": as_float(r["mean"])}), verdict_cell(r),
                     text_cell(decide_text(r))])
    return Table(id="claims", title="Claims audit",
                 caption=("The headline verdict of each claim of the paper: is the fraction of runs beyond the claim's "
                          "bound above one half? Its exact sign-test interval: above 0.5 supported, below not "
                          "supported. Mean: the estimate. Each claim in full (its evidence, method, what it assumes, "
                          "what would decide it): its id, in the per-claim section."
                          + (" The claims run on several envs (tasks): each row's env is in brackets after its "
                             "scenario, and the verdicts counted over the tasks are in the section Across tasks."
                             if several_envs(claims) else "")),
                 columns=["id", "scenario", "question", "fraction beyond [CI]", "mean", "verdict",
                          "what would decide it"],
                 rows=rows, align="llp{0.3\\linewidth}rrlp{0.18\\linewidth}", row_ids=anchors)


@dataclass
class ClaimDetail:
    """One headline claim in full: a subsection of the per-claim section (``id``: the anchor the board and the
    claims table link to), its long words as (label, text) pairs."""

    id: str
    title: str
    verdict: str
    fields: list[tuple[str, str]]


def claim_details(stats: StatsBundle, meta: dict[str, Any]) -> list[ClaimDetail]:
    """Each headline claim's long words (claims.csv and claim_cost.csv as they are): the claim, its question, the
    verdict with its numbers, the evidence, the method, how it was measured, what the method assumes, and what
    would decide it, in the stats stage's words."""
    claims = claims_with_cost(stats)
    head = claims[claims["headline"]]
    out = []
    for _, r in head.iterrows():
        evidence = _evidence_text(r, _part_count(claims, r)) + (f" ({ONE_RUN})" if r["level"] == "within run" else "")
        if (meta.get("audit") or {}).get("sequential"):
            evidence += f" · from wave {fmt_int(r['wave'])}"
        interval = interval_cell(r["measurement"], r["ci_low"], r["ci_high"], 3).text
        fields = [("claim", str(r["claim"])), ("question", str(r["question"])),
                  ("verdict", f"{r['verdict']}: fraction beyond {interval}; mean {fmt(as_float(r['mean']))}"),
                  ("evidence", evidence), ("method", str(r["method"] or "–")),
                  ("how it was measured", str(r["detail"] or "–")),
                  ("what its method assumes", str(r["assumes"] or "–")),
                  ("what would decide it", _needed_cell(r).text)]
        out.append(ClaimDetail(claim_anchor(r), f"{claim_label(r, head)}: {r['claim']}", str(r["verdict"]), fields))
    return out


def claims_levels_table(stats: StatsBundle, meta: dict[str, Any]) -> Table | None:
    """Every row of claims.csv: each claim at every level of evidence and on every quantity measured, each part of a
    claim with several, and the C2/C3 typical-run rows; the headline rows marked."""
    claims = claims_with_cost(stats)
    if claims.empty:
        return None
    rows, css = [], []
    for _, r in claims.iterrows():
        n = as_float(r["n"])
        rows.append([text_cell(r["claim_id"]), _claim_scenario(r, several_envs(claims)), text_cell(r["level"]), text_cell(r["quantity"]),
                     text_cell(r["role"]), text_cell(r["part"] or "–"),
                     Cell(f"{round(n)} {r['unit']}" if not math.isnan(n) else "–", {"n": n}),
                     interval_cell(r["measurement"], r["ci_low"], r["ci_high"], 3), text_cell(r["method"] or "–"),
                     verdict_cell(r), _needed_cell(r)])
        css.append("headline" if r["headline"] else "")
    return Table(id="claims_levels", title="Claims at every level of evidence",
                 caption=("Every row of claims.csv. Each claim across runs (one number per seed) and within run (the "
                          "episodes of the final evaluations pooled, or a published last curve point's mean, std and n; "
                          "it says nothing about seed-to-seed variation), and for C2/C3 on the greedy evaluation's and "
                          "the training's selection share. Role claim: the claim's verdict, combining all its parts, "
                          "with the interval of the part that decided it; role part: each part of a claim with several "
                          "(a picking term, or a comparison such as k3 - ppo), judged alone; role typical: whether most "
                          "runs are beyond the bound (the fraction of runs beyond it, supported if its interval lies "
                          "above 0.5), the headline's question. " + methods_sentence(meta) + " Each row has its own "
                          "verdict under the "
                          "same rule; the rows the headline rests on are marked (bold)."),
                 columns=["id", "scenario", "level", "quantity", "role", "part", "n", "measurement [CI]", "method",
                          "verdict", "what would decide it"], rows=rows,
                 align="lllllllrllp{0.3\\linewidth}", row_css=css)


def waves_table(stats: StatsBundle, meta: dict[str, Any]) -> Table | None:
    """The claims audit's looks (waves.csv): seeds, runs, planned CPU, claims decided and still open, why it stopped."""
    waves = stats["waves"]
    if waves.empty:
        return None
    envs = set(stats["claims"]["env"]) if not stats["claims"].empty else set()

    def claims_text(value: Any) -> str:
        """The claims a wave names, without their env when the run has one ("C1 differ/paper")."""
        text = "" if is_missing(value) else str(value)
        return (text.replace(f"{next(iter(envs))}/", "") if len(envs) == 1 else text) or "–"

    rows = [[int_cell(r["wave"]), text_cell(r["seeds"]), int_cell(r["runs"]), num_cell(r["planned_cpu_seconds"] / 3600, 2),
             num_cell(r["planned_cpu_total"] / 3600, 2), text_cell(claims_text(r["decided"])),
             text_cell(claims_text(r["pursued"])),
             text_cell(r["stop"] or f"next: {fmt_int(r['next_configurations'])} configurations")]
            for _, r in waves.iterrows()]
    return Table(id="waves", title="The claims audit, wave by wave",
                 caption=("Each look of the claims audit: the picker seeds so far (always the first n, in order), the "
                          "runs the wave added, the CPU-hours it and the run so far were planned to take (the job-cost "
                          "model of the DAG, the same on every machine; the measured cost is under Provenance), the "
                          "claims decided at this look, those still pursued (whose 'what would decide it' lies within "
                          "audit.max_seeds), and what came next: the configurations the pursued claims use, or why the "
                          "audit stopped. A fixed design (audit.sequential: false) has one look. Claims are named id, scenario "
                          "and variant (and env, when the run has several)."),
                 columns=["wave", "seeds", "runs", "CPU-h", "CPU-h so far", "decided", "pursued", "next"], rows=rows,
                 align="rp{0.1\\linewidth}rrrp{0.16\\linewidth}p{0.16\\linewidth}p{0.3\\linewidth}")
