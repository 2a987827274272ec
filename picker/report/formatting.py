"""The report's tables: one data model rendered both to HTML and to booktabs LaTeX.

A ``Table`` is a list of rows of ``Cell``s. A cell keeps the exact numbers it shows
(``values``: the table cells it was formatted from) beside its text, so the HTML carries them as
``data-*`` attributes and a test can check that the report shows what the statistics say.
Builders here only select, order and format rows of the statistics tables; they compute nothing.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import pandas as pd

from picker.report.data import StatsBundle, confidence, is_missing
from picker.stats.claims import ONE_RUN
from picker.stats.intervals import BETTING, BETTING_CS, HOEFFDING, NO_MEAN, SIGN, SIGN_SEQ, T


@dataclass
class Cell:
    """One table cell: ``text`` as shown, ``values`` the source numbers (name -> float), ``css`` a class."""

    text: str
    values: dict[str, float] = field(default_factory=dict)
    css: str = ""
    link: str = ""  # an anchor in the report this cell links to ("" for none)


@dataclass
class Table:
    """A captioned table. ``id`` names its files (tables/<id>.tex) and its HTML anchor."""

    id: str
    title: str
    caption: str
    columns: list[str]
    rows: list[list[Cell]]
    align: str = ""  # LaTeX column spec; default: first column left, others right
    row_css: list[str] = field(default_factory=list)
    row_ids: list[str] = field(default_factory=list)  # HTML anchors of rows ("" for none)

    def __post_init__(self) -> None:
        self.row_css = list(self.row_css) + [""] * (len(self.rows) - len(self.row_css))
        self.row_ids = list(self.row_ids) + [""] * (len(self.rows) - len(self.row_ids))

    def col_spec(self) -> str:
        return self.align or ("l" + "r" * (len(self.columns) - 1))

    def col_classes(self) -> list[str]:
        """HTML class of each column from the LaTeX spec: ``l`` left, ``r`` right, ``p{..}`` wrapped text."""
        spec, out, i = self.col_spec(), [], 0
        while i < len(spec):
            ch = spec[i]
            if ch == "p":
                depth, i = 0, i + 1
                while i < len(spec):
                    depth += {"{": 1, "}": -1}.get(spec[i], 0)
                    i += 1
                    if depth == 0:
                        break
                out.append("w")
                continue
            if ch in "lrc":
                out.append({"l": "l", "r": "r", "c": "c"}[ch])
            i += 1
        return out + ["r"] * (len(self.columns) - len(out))


# ---- formatting: the only place numbers become text ----
def _num(value: Any) -> float:
    return float("nan") if is_missing(value) else float(value)


def fmt(value: Any, digits: int = 1) -> str:
    """A number with ``digits`` decimals; "–" for a missing value."""
    v = _num(value)
    return "–" if math.isnan(v) else f"{v:.{digits}f}"


def fmt_int(value: Any) -> str:
    v = _num(value)
    return "–" if math.isnan(v) else f"{round(v):,}"


def fmt_pct(value: Any, digits: int = 0) -> str:
    """A fraction (0.42) shown as a percentage ("42%")."""
    v = _num(value)
    return "–" if math.isnan(v) else f"{100 * v:.{digits}f}%"


def num_cell(value: Any, digits: int = 1) -> Cell:
    return Cell(fmt(value, digits), {"value": _num(value)})


def int_cell(value: Any) -> Cell:
    return Cell(fmt_int(value), {"value": _num(value)})


def pct_cell(value: Any, digits: int = 0) -> Cell:
    return Cell(fmt_pct(value, digits), {"value": _num(value)})


def text_cell(value: Any, css: str = "") -> Cell:
    return Cell("" if is_missing(value) else str(value), {}, css)


def interval_cell(value: Any, low: Any, high: Any, digits: int = 1, pct: bool = False) -> Cell:
    """``value [low, high]``: an estimate and its interval, as given by the statistics stage."""
    f = (lambda x: fmt_pct(x, digits)) if pct else (lambda x: fmt(x, digits))
    text = f(value) if is_missing(low) else f"{f(value)} [{f(low)}, {f(high)}]"
    return Cell(text, {"value": _num(value), "low": _num(low), "high": _num(high)})


def term_text(value: Any) -> str:
    return "" if is_missing(value) else str(int(value))


# ---- builders ----
def _scenario_rows(frame: pd.DataFrame, scenario: str) -> pd.DataFrame:
    return frame[frame["scenario"] == scenario]


def _paper(stats: StatsBundle, figure: str, scenario: str) -> pd.DataFrame:
    paper = stats["paper"]
    if paper.empty:
        return paper
    return paper[(paper["figure"].astype(str) == figure) & (paper["scenario"] == scenario)]


def _paper_value(paper: pd.DataFrame, term: int, quantity: str, member: str = "") -> float | None:
    rows = paper[(paper["term"] == term) & (paper["quantity"] == quantity) & (paper["member"] == member)]
    return None if rows.empty else float(rows["value"].iloc[0])


def _paper_value_any_term(paper: pd.DataFrame, quantity: str, member: str) -> float | None:
    rows = paper[(paper["quantity"] == quantity) & (paper["member"] == member)]
    return None if rows.empty else float(rows["value"].iloc[0])


def selection_phase(stats: StatsBundle) -> str:
    """Phase shown in selection tables: ``train`` (the paper counts selections over training) if present."""
    phases = list(dict.fromkeys(stats["selection_summary"]["phase"]))
    return "train" if "train" in phases else (phases[0] if phases else "train")


def selection_table(stats: StatsBundle, scenario: str, figure: str, meta: dict[str, Any]) -> Table | None:
    """Fig. 4/5 mirror: env-step share of each member per picking term, beside the paper's shares."""
    summary = _scenario_rows(stats["selection_summary"], scenario)
    if summary.empty:
        return None
    phase = selection_phase(stats)
    summary = summary[summary["phase"] == phase]
    members = list(dict.fromkeys(summary["member"]))
    f6 = _scenario_rows(stats["figure6"], scenario)
    paper = _paper(stats, figure, scenario)
    rows, css = [], []
    groups = list(summary.groupby(["term", "variant"], sort=True))
    for index, ((term, variant), group) in enumerate(groups):
        row = [text_cell(term_text(term)), text_cell(variant)]
        for member in members:
            m = group[group["member"] == member]
            if m.empty:
                row.append(Cell("–"))
                continue
            r = m.iloc[0]
            cell = interval_cell(r["share_mean"], r["share_ci_low"], r["share_ci_high"], 0, pct=True)
            cell.text += f" · {fmt_int(r['env_steps_mean'])}"
            cell.values["env_steps"] = _num(r["env_steps_mean"])
            row.append(cell)
        fr = f6[(f6["variant"] == variant) & (f6["term"] == term)]
        row.append(num_cell(fr["final_reward"].iloc[0]) if not fr.empty else Cell("–"))
        n = int(group["n_seeds"].iloc[0]) if not is_missing(group["n_seeds"].iloc[0]) else 0
        row.append(int_cell(n))
        rows.append(row)
        css.append("")
        last_of_term = index + 1 == len(groups) or groups[index + 1][0][0] != term
        if last_of_term and not paper.empty and _paper_value(paper, int(term), "share", members[0] if members else "") is not None:
            prow = [text_cell(term_text(term)), text_cell(f"paper (Fig. {figure})", "paper")]
            for member in members:
                share = _paper_value(paper, int(term), "share", member)
                steps = _paper_value(paper, int(term), "env_steps", member)
                text = fmt_pct(share) + (f" · {fmt_int(steps)}" if steps is not None else "")
                prow.append(Cell(text, {"value": _num(share)}, "paper") if share is not None else Cell("–"))
            final = _paper_value(paper, int(term), "final_reward")
            prow.append(num_cell(final, 0) if final is not None else Cell("–"))
            prow.append(Cell(""))
            rows.append(prow)
            css.append("paper")
    ci = int(round(100 * confidence(meta)))
    caption = (f"Share of environment steps each member controlled ({phase} phase), mean over seeds with a "
               f"{ci}% interval across seeds, then the mean env-step count; final reward is the mean of the "
               f"last evaluation point (Fig. 6 definition). Rows marked paper are the paper's Figure {figure}.")
    headers = []
    for member in members:
        reward = None if paper.empty else _paper_value_any_term(paper, "subpolicy_reward", member)
        headers.append(f"{member} (paper {fmt(reward, 0)})" if reward is not None else member)
    return Table(id=f"fig{figure}_selection_{scenario}", title=f"Fig. {figure}: selections, “{scenario}” scenario",
                 caption=caption, columns=["k", "variant", *headers, "final reward", "seeds"], rows=rows,
                 align="ll" + "r" * (len(members) + 2), row_css=css)


def figure6_table(stats: StatsBundle, scenario: str, meta: dict[str, Any]) -> Table | None:
    """Fig. 6 mirror: last-evaluation mean, std and normal-distribution confidence vs thresholds."""
    f6 = _scenario_rows(stats["figure6"], scenario).sort_values(["term", "variant"]).reset_index(drop=True)
    if f6.empty:
        return None
    paper = _paper(stats, "6", scenario)
    rows, css = [], []
    for i, r in f6.iterrows():
        rows.append([text_cell(term_text(r["term"])), text_cell(r["variant"]), num_cell(r["final_reward"]),
                     num_cell(r["std"]), pct_cell(r["conf_min"]), pct_cell(r["conf_avg"]), pct_cell(r["conf_max"])])
        css.append("")
        term = int(r["term"])
        last_of_term = i + 1 == len(f6) or int(f6["term"].iloc[i + 1]) != term
        if last_of_term and not paper.empty and _paper_value(paper, term, "final_reward") is not None:
            rows.append([text_cell(str(term)), text_cell("paper (Fig. 6)", "paper")] + [
                Cell(f(v), {"value": v}, "paper") if v is not None else Cell("–")
                for f, v in [(fmt, _paper_value(paper, term, "final_reward")), (fmt, _paper_value(paper, term, "std")),
                             (fmt_pct, _paper_value(paper, term, "conf_min")),
                             (fmt_pct, _paper_value(paper, term, "conf_avg")),
                             (fmt_pct, _paper_value(paper, term, "conf_max"))]])
            css.append("paper")
    first = f6.iloc[0]
    caption = (f"As the paper computes it, from the last curve point: final reward = mean over seeds of that point's "
               f"episode mean, std = pooled std of its episodes (ddof 0), and 1 − Φ((threshold − mean)/std), the "
               f"chance that one episode drawn from N(mean, std) beats the min / avg / max member reward "
               f"({fmt(first['threshold_min'])} / {fmt(first['threshold_avg'])} / {fmt(first['threshold_max'])}). "
               f"A statement about single episodes, not about the mean: see the next table.")
    return Table(id=f"fig6_{scenario}", title=f"Fig. 6: normal-distribution analysis, “{scenario}” scenario",
                 caption=caption,
                 columns=["k", "variant", "final reward", "std", "conf. min", "conf. avg", "conf. max"],
                 rows=rows, align="llrrrrr", row_css=css)


def figure6_sound_table(stats: StatsBundle, scenario: str, meta: dict[str, Any]) -> Table | None:
    """The sound counterpart of Fig. 6: intervals for the mean, over episodes (t) and over seeds (bootstrap)."""
    f6 = _scenario_rows(stats["figure6"], scenario).sort_values(["term", "variant"])
    if f6.empty:
        return None
    ci = int(round(100 * confidence(meta)))
    rows = [[text_cell(term_text(r["term"])), text_cell(r["variant"]),
             interval_cell(r["mean"], r["t_ci_low"], r["t_ci_high"]),
             interval_cell(r["mean"], r["seed_boot_low"], r["seed_boot_high"]),
             pct_cell(r["p_mean_gt_min"]), pct_cell(r["p_mean_gt_avg"]), pct_cell(r["p_mean_gt_max"]),
             int_cell(r["n_episodes"]), int_cell(r["n_seeds"])] for _, r in f6.iterrows()]
    caption = (f"From the final evaluation: the picker's mean return over all seeds' final episodes with a {ci}% "
               f"Student-t interval over those episodes (within-run noise only), and a {ci}% percentile bootstrap "
               f"interval over the seeds' final means (across-run uncertainty; seeds are runs). P > threshold is the "
               f"one-sided t confidence that the mean, not one episode, exceeds the min / avg / max member reward.")
    return Table(id=f"fig6_sound_{scenario}", title=f"Fig. 6, sound version: the mean and its uncertainty, “{scenario}”",
                 caption=caption,
                 columns=["k", "variant", "mean [t CI]", "mean [seed bootstrap]", "P>min", "P>avg", "P>max",
                          "episodes", "seeds"], rows=rows, align="llrrrrrrr")


METRIC_NAMES = {"iqm": "IQM", "median": "median", "mean": "mean", "optimality_gap": "optimality gap"}


def aggregates_table(stats: StatsBundle, meta: dict[str, Any]) -> Table:
    """rliable aggregates: one row per (scenario, label), one column per metric, estimate [interval]."""
    agg = stats["aggregates"]
    metrics = [m for m in METRIC_NAMES if m in set(agg["metric"])]
    rows = []
    for (scenario, label), group in agg.groupby(["scenario", "label"], sort=False):
        row = [text_cell(scenario), text_cell(label)]
        for metric in metrics:
            m = group[group["metric"] == metric]
            row.append(interval_cell(m["estimate"].iloc[0], m["ci_low"].iloc[0], m["ci_high"].iloc[0], 3)
                       if not m.empty else Cell("–"))
        row += [int_cell(group["n_runs"].iloc[0]), text_cell(group["normalization"].iloc[0])]
        rows.append(row)
    ci = int(round(100 * confidence(meta)))
    reps = meta.get("bootstrap_reps", "?")
    caption = (f"rliable aggregates of normalised final scores over runs (seeds), with {ci}% stratified bootstrap "
               f"intervals ({reps} resamples). IQM: interquartile mean; optimality gap: mean shortfall below 1 "
               f"(lower is better). Normalisation as named in the last column.")
    return Table(id="aggregates", title="Aggregate performance (rliable)", caption=caption,
                 columns=["scenario", "label", *[METRIC_NAMES[m] for m in metrics], "runs", "normalisation"],
                 rows=rows, align="ll" + "r" * (len(metrics) + 1) + "l")


def improvement_table(stats: StatsBundle, meta: dict[str, Any]) -> Table | None:
    imp = stats["improvement"]
    if imp.empty:
        return None
    rows = [[text_cell(r["scenario"]), text_cell(r["label"]), text_cell(r["baseline"]),
             interval_cell(r["probability"], r["ci_low"], r["ci_high"], 0, pct=True)] for _, r in imp.iterrows()]
    ci = int(round(100 * confidence(meta)))
    return Table(id="improvement", title="Probability of improvement",
                 caption=(f"P(X > Y): the probability that a run of the picker scores above a run of the baseline "
                          f"(rliable, Mann-Whitney form), with a {ci}% bootstrap interval over runs."),
                 columns=["scenario", "picker", "baseline", "P(improvement)"], rows=rows, align="lllr")


def tests_table(stats: StatsBundle, meta: dict[str, Any]) -> Table | None:
    tests = stats["tests"]
    if tests.empty:
        return None
    rows = [[text_cell(r["scenario"]), text_cell(r["label"]), text_cell(r["baseline"]), text_cell(r["test"]),
             num_cell(r["statistic"], 2), num_cell(r["p_value"], 3), num_cell(r["p_holm"], 3),
             interval_cell(r["effect"], r["effect_ci_low"], r["effect_ci_high"]), num_cell(r["effect_size"], 2),
             Cell(f"{fmt_int(r['n_a'])}/{fmt_int(r['n_b'])}", {"n_a": _num(r["n_a"]), "n_b": _num(r["n_b"])})]
            for _, r in tests.iterrows()]
    return Table(id="tests", title="Hypothesis tests against the baseline",
                 caption=("Two-sample tests of picker runs against the baseline's runs (seeds as samples); p_holm is "
                          "Holm-corrected over the family shown; effect is the difference of means with its interval."),
                 columns=["scenario", "picker", "baseline", "test", "stat.", "p", "p (Holm)", "effect [CI]",
                          "effect size", "n"], rows=rows, align="llllrrrrrr")


VERDICT_CSS = {"supported": "ok", "not supported": "bad", "inconclusive": "warn"}


#: the columns that name one claims row's claim: its part rows share them (claims.csv)
CLAIM_KEY = ("claim_id", "env", "scenario", "variant", "level", "quantity")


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
    n = _num(r["n"])
    count = f"{round(n)} {r['unit']}" if not math.isnan(n) and n > 0 else f"no {r['unit']}"
    text = f"{r['level']} · {r['quantity']} · {count}"
    if r["part"]:
        text += f" · deciding part {r['part']}" + (f" (of {n_parts} parts)" if n_parts > 1 else "")
    return text


def _claim_scenario(r: pd.Series) -> Cell:
    return text_cell(r["scenario"] + (f" / {r['variant']}" if r.get("variant") else ""))


def _verdict_cell(r: pd.Series) -> Cell:
    return text_cell(r["verdict"], "verdict " + VERDICT_CSS.get(r["verdict"], ""))


def _needed_cell(r: pd.Series) -> Cell:
    """"What would decide it", and beside an inconclusive verdict what one more seed of the claim costs."""
    text = r["needed"] or "–"
    cost = _num(r.get("seed_cost_seconds", math.nan))
    if r["verdict"] == "inconclusive" and r["level"] == "across runs" and math.isfinite(cost):
        text += f" (one more seed: {cost / 60:.1f} CPU-min over {fmt_int(r['configurations'])} configurations)"
    return Cell(text, {"n_needed": _num(r["n_needed"]), "seed_cost_seconds": cost})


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


def _claims_with_cost(stats: StatsBundle) -> pd.DataFrame:
    """claims.csv with claim_cost.csv's seconds per added seed beside each row of its claim."""
    cost = stats["claim_cost"][["claim_id", "env", "scenario", "variant", "seed_cost_seconds"]]
    return stats["claims"].merge(cost, on=["claim_id", "env", "scenario", "variant"], how="left")


#: the headline claims table's longest question, in characters: three lines of its PDF column (0.3\linewidth)
CLAIMS_QUESTION_CHARS = 80


def claims_table(stats: StatsBundle, meta: dict[str, Any]) -> Table:
    """The headline verdict of every claim: one short row per (claim, scenario, variant), at the level it rests on;
    each row's id links to the claim's subsection of the per-claim section, which holds the long words."""
    claims = _claims_with_cost(stats)
    head = claims[claims["headline"]]
    rows, anchors = [], []
    for _, r in head.iterrows():
        anchors.append(claim_anchor(r) + "-row")
        rows.append([Cell(r["claim_id"], link=claim_anchor(r)), _claim_scenario(r),
                     text_cell(_shorten(str(r["question"]), CLAIMS_QUESTION_CHARS)),
                     interval_cell(r["measurement"], r["ci_low"], r["ci_high"], 3),
                     Cell(fmt(_num(r["mean"])), {"value": _num(r["mean"])}), _verdict_cell(r),
                     text_cell(decide_text(r))])
    return Table(id="claims", title="Claims audit",
                 caption=("The headline verdict of each claim of the paper: is the fraction of runs beyond the claim's "
                          "bound above one half? Its exact sign-test interval: above 0.5 supported, below not "
                          "supported. Mean: the estimate. Each claim in full (its evidence, method, what it assumes, "
                          "what would decide it): its id, in the per-claim section."),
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
    claims = _claims_with_cost(stats)
    head = claims[claims["headline"]]
    out = []
    for _, r in head.iterrows():
        evidence = _evidence_text(r, _part_count(claims, r)) + (f" ({ONE_RUN})" if r["level"] == "within run" else "")
        if (meta.get("audit") or {}).get("sequential"):
            evidence += f" · from wave {fmt_int(r['wave'])}"
        interval = interval_cell(r["measurement"], r["ci_low"], r["ci_high"], 3).text
        fields = [("claim", str(r["claim"])), ("question", str(r["question"])),
                  ("verdict", f"{r['verdict']}: fraction beyond {interval}; mean {fmt(_num(r['mean']))}"),
                  ("evidence", evidence), ("method", str(r["method"] or "–")),
                  ("how it was measured", str(r["detail"] or "–")),
                  ("what its method assumes", str(r["assumes"] or "–")),
                  ("what would decide it", _needed_cell(r).text)]
        out.append(ClaimDetail(claim_anchor(r), f"{claim_label(r, head)}: {r['claim']}", str(r["verdict"]), fields))
    return out


def claims_levels_table(stats: StatsBundle, meta: dict[str, Any]) -> Table | None:
    """Every row of claims.csv: each claim at every level of evidence and on every quantity measured, each part of a
    claim with several, and the C2/C3 typical-run rows; the headline rows marked."""
    claims = _claims_with_cost(stats)
    if claims.empty:
        return None
    rows, css = [], []
    for _, r in claims.iterrows():
        n = _num(r["n"])
        rows.append([text_cell(r["claim_id"]), _claim_scenario(r), text_cell(r["level"]), text_cell(r["quantity"]),
                     text_cell(r["role"]), text_cell(r["part"] or "–"),
                     Cell(f"{round(n)} {r['unit']}" if not math.isnan(n) else "–", {"n": n}),
                     interval_cell(r["measurement"], r["ci_low"], r["ci_high"], 3), text_cell(r["method"] or "–"),
                     _verdict_cell(r), _needed_cell(r)])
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


def runs_table(stats: StatsBundle, kinds: tuple[str, ...], id_: str, title: str) -> Table | None:
    """Final evaluation of every run of the given kinds (one row per run: no aggregation)."""
    runs = stats["runs"]
    runs = runs[runs["kind"].isin(kinds)]
    if runs.empty:
        return None
    rows = [[text_cell(r["label"]), text_cell(r["scenario"]), int_cell(r["seed"]),
             Cell(f"{fmt(r['final_mean'])} ± {fmt(r['final_std'])}",
                  {"value": _num(r["final_mean"]), "std": _num(r["final_std"])}),
             int_cell(r["final_episodes"]),
             Cell(f"{fmt(r.get('last_curve_mean'))} ± {fmt(r.get('last_curve_std'))}",
                  {"value": _num(r.get("last_curve_mean")), "std": _num(r.get("last_curve_std"))})]
            for _, r in runs.sort_values(["label", "seed"]).iterrows()]
    return Table(id=id_, title=title,
                 caption=("Each run: final deterministic evaluation, mean ± std (ddof 0) over its episodes, and the "
                          "last curve point likewise; – where the run has no such evaluation."),
                 columns=["run", "scenario", "seed", "final return", "episodes", "last curve point"], rows=rows,
                 align="llrrrr")


def _within(value: Any) -> bool | None:
    """imports.csv's within_tolerance as True / False / None (no expected return), numpy bools included."""
    return None if is_missing(value) else bool(value)


def _tolerance_text(row: pd.Series) -> str:
    """"measured X, expected Y ± tol": the numbers behind an import's verdict, as imports.csv gives them."""
    return f"measured {fmt(row['measured_mean'])}, expected {fmt(row['expected_return'])} ± {fmt(row['tolerance'])}"


def import_warnings(stats: StatsBundle) -> list[str]:
    """One sentence per imported sub-policy whose re-evaluation is outside its tolerance (within_tolerance False)."""
    imports = stats["imports"]
    return [f"{r['name']} ({r['algo']}, {r['env']}): {_tolerance_text(r)} over {fmt_int(r['episodes'])} episodes. "
            f"The imported policy does not perform as its source says; check the source, its observation "
            f"normalisation and time feature before trusting results built on it."
            for _, r in imports.iterrows() if _within(r["within_tolerance"]) is False]


def _import_keys(imports: pd.DataFrame, r: pd.Series) -> list[Cell]:
    """The cells naming an import: its env (only when several envs imported) and name."""
    several = imports["env"].nunique() > 1
    return ([text_cell(r["env"])] if several else []) + [text_cell(r["name"])]


def imports_table(stats: StatsBundle, meta: dict[str, Any]) -> Table | None:
    """Imported sub-policies: re-evaluated return against the expected return ± tolerance; None without imports."""
    imports = stats["imports"]
    if imports.empty:
        return None
    rows, css = [], []
    for _, r in imports.iterrows():
        within = _within(r["within_tolerance"])
        if within is None:
            check = Cell("not checked (no expected return)")
        elif within:
            check = Cell("within tolerance", {"within": 1.0}, "verdict ok")
        else:
            check = Cell("OUTSIDE tolerance", {"within": 0.0}, "verdict bad")  # the numbers: the row, and the box above
        expected = (Cell("–") if is_missing(r["expected_return"]) else
                    Cell(f"{fmt(r['expected_return'])} ± {fmt(r['tolerance'])}",
                         {"value": _num(r["expected_return"]), "tolerance": _num(r["tolerance"])}))
        rows.append([*_import_keys(imports, r), text_cell(r["algo"]),
                     Cell(f"{fmt(r['measured_mean'])} ± {fmt(r['measured_std'])}",
                          {"value": _num(r["measured_mean"]), "std": _num(r["measured_std"])}),
                     int_cell(r["episodes"]), expected, check])
        css.append("warn" if within is False else "")
    keys = ["env", "name"] if imports["env"].nunique() > 1 else ["name"]
    return Table(id="imports", title="Imported sub-policies: re-evaluation against the expected return",
                 caption=("Sub-policies trained elsewhere, converted and re-evaluated here: measured return = mean ± std "
                          "(ddof 0) over the deterministic re-evaluation episodes; expected = the configured return ± "
                          "its absolute tolerance. OUTSIDE tolerance (row in bold) marks an import whose measured mean "
                          "differs from the expected return by more than the tolerance."),
                 columns=[*keys, "algo", "measured return", "episodes", "expected", "check"], rows=rows,
                 align="l" * len(keys) + "lrrrl", row_css=css)


def imports_sources_table(stats: StatsBundle, meta: dict[str, Any]) -> Table | None:
    """Where each imported sub-policy came from: SB3 version, model-zip sha256 and source; None without imports."""
    imports = stats["imports"]
    if imports.empty:
        return None
    rows = [[*_import_keys(imports, r), text_cell(r["sb3_version"] or "unknown"),
             text_cell(str(r["source_sha256"])[:16]), text_cell(r["source"])] for _, r in imports.iterrows()]
    keys = ["env", "name"] if imports["env"].nunique() > 1 else ["name"]
    return Table(id="imports_sources", title="Imported sub-policies: sources",
                 caption=("SB3: the stable-baselines3 version that saved the source; sha256: the first 16 hex digits "
                          "of the model zip's (all 64 in results/stats/imports.csv); source: the zip or rl-zoo folder."),
                 columns=[*keys, "SB3", "sha256", "source"], rows=rows, align="l" * (len(keys) + 3))


def failed_warnings(stats: StatsBundle) -> list[str]:
    """One sentence per run that diverged (failed.csv): it is missing from every statistic of this report."""
    return [f"{r['message']}. This run is left out of every statistic below; delete its failed.json to retry it."
            for _, r in stats["failed"].iterrows()]


def failed_runs_table(stats: StatsBundle, meta: dict[str, Any]) -> Table | None:
    failed = stats["failed"]
    if failed.empty:
        return None
    rows = [[text_cell(r["kind"]), text_cell(r["run"]), text_cell(r["quantity"]), int_cell(r["step"]),
             text_cell(r["value"])] for _, r in failed.iterrows()]
    return Table(id="failed_runs", title="Runs that diverged",
                 caption=("Runs whose rewards, actions, observations, losses, parameters or returns became NaN or "
                          "infinite: the job stopped at that training step and recorded it in failed.json."),
                 columns=["kind", "run", "what diverged", "training step", "value"], rows=rows, align="llp{0.3\\linewidth}rl",
                 row_css=["warn"] * len(rows))


def condition_match_table(stats: StatsBundle, meta: dict[str, Any]) -> Table | None:
    """Beyond the paper: on switching envs, how often the pick was the member of the current condition."""
    match = stats["condition_match"]
    if match.empty:
        return None
    ci = int(round(100 * confidence(meta)))
    rows = [[text_cell(r["scenario"]), text_cell(r["label"]), interval_cell(r["mean"], r["ci_low"], r["ci_high"], pct=True),
             int_cell(r["n_seeds"])] for _, r in match.iterrows()]
    return Table(id="condition_match", title="Does the picker switch when the condition does?",
                 caption=(f"Share of final-evaluation environment steps run by the member of the condition they ran "
                          f"under (members[i] for condition i, as the scenario lists them): mean over seeds of each "
                          f"run's episode mean, with a {ci}% t interval over seeds. The oracle picks by the "
                          f"indicator (100%); a random picker matches about one step in M; a picker that learned to "
                          f"read the indicator lies near the oracle."),
                 columns=["scenario", "configuration", "steps on the condition's member", "seeds"], rows=rows)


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


def picker_cost_table(stats: StatsBundle, meta: dict[str, Any]) -> Table | None:
    """Provenance: where the picker jobs' time went, per term (picker_cost.csv); None when no job recorded it."""
    cost = stats["picker_cost"]
    if cost.empty:
        return None
    rows = [[text_cell(r["env"]), int_cell(r["term"]), int_cell(r["n_runs"]), num_cell(r["train_seconds"], 0),
             num_cell(r["curve_eval_seconds"], 0), num_cell(r["final_eval_seconds"], 0), pct_cell(r["curve_eval_share"])]
            for _, r in cost.iterrows()]
    return Table(id="picker_cost", title="Picker jobs: time by phase",
                 caption=(f"Wall seconds of the picker jobs (budget {meta.get('budget', '?')}), summed over runs, from "
                          "each job's summary.json: training (with its TD updates), the greedy curve evaluations "
                          "and the final evaluation. Curve share: the curve evaluations' part of the three, the "
                          "price of the learning curves (bench/bench_picker.py prints it for every budget)."),
                 columns=["env", "k", "runs", "training s", "curve evaluation s", "final evaluation s",
                          "curve share"], rows=rows)


def build_tables(stats: StatsBundle, scenarios: dict[str, str]) -> dict[str, Table]:
    """Every table of the report by id. ``scenarios`` maps role (differ, similar) to a configured scenario name."""
    meta = stats.metadata
    out: list[Table | None] = []
    if scenarios.get("differ"):
        out.append(selection_table(stats, scenarios["differ"], "4", meta))
    if scenarios.get("similar"):
        out.append(selection_table(stats, scenarios["similar"], "5", meta))
    for scenario in dict.fromkeys(stats["figure6"]["scenario"]):
        out += [figure6_table(stats, scenario, meta), figure6_sound_table(stats, scenario, meta)]
    out += [board_table(stats, meta), claims_table(stats, meta), claims_levels_table(stats, meta),
            aggregates_table(stats, meta), improvement_table(stats, meta),
            tests_table(stats, meta),
            runs_table(stats, ("subpolicy", "external"), "subpolicy_runs", "Sub-policies: final evaluation per run"),
            runs_table(stats, ("member", "random_picker", "random_actions", "oracle"), "baseline_runs",
                       "Baselines: members alone, random pickers, random actions"),
            imports_table(stats, meta), imports_sources_table(stats, meta), failed_runs_table(stats, meta),
            picker_cost_table(stats, meta), condition_match_table(stats, meta), waves_table(stats, meta)]
    return {t.id: t for t in out if t is not None}


# ---- the verdict board: the report's first lines ----
#: the mark the HTML board puts before each verdict's word (the word, not the colour or the mark, carries it)
VERDICT_MARKS = {"supported": "✓", "not supported": "✗", "inconclusive": "?"}

#: the board's longest question, in characters: three lines of its PDF column (0.27\linewidth, footnotesize)
BOARD_QUESTION_CHARS = 80
#: the board's longest "what would decide it", in characters: three lines of its PDF column
BOARD_DECIDE_CHARS = 48


def _shorten(text: str, limit: int) -> str:
    """``text`` cut at a word boundary to at most ``limit`` characters, "…" marking the cut."""
    if len(text) <= limit:
        return text
    return text[:limit - 1].rsplit(" ", 1)[0].rstrip(",;:") + "…"


def claim_anchor(r: pd.Series) -> str:
    """The HTML anchor of a headline claim's row in the claims table, which the verdict board links to."""
    raw = f"claim-{r['claim_id']}-{r['env']}-{r['scenario']}-{r['variant']}"
    return "".join(ch if ch.isalnum() or ch in "-_" else "-" for ch in raw)


def claim_label(r: pd.Series, head: pd.DataFrame) -> str:
    """"C1 similar": a headline claim named by its id, scenario and, only where the board holds several, env and
    variant."""
    label = f"{r['claim_id']} {r['scenario']}".strip()
    if head["variant"].nunique() > 1 and r["variant"]:
        label += f"/{r['variant']}"
    if head["env"].nunique() > 1:
        label += f" ({r['env']})"
    return label


def cpu_text(seconds: float) -> str:
    """"≈ 5 CPU-min" / "≈ 2.3 CPU-h": a planned cost, rounded as an estimate."""
    minutes = seconds / 60
    return f"≈\u00a0{minutes / 60:.1f} CPU-h" if minutes >= 120 else f"≈\u00a0{max(minutes, 1):.0f} CPU-min"


def decide_text(r: pd.Series) -> str:
    """The board's short "what would decide it": "–" when decided, else "+2 agreeing seeds (≈ 5 CPU-min)",
    "train longer", or why no affordable number of runs decides it. The stats stage's full words stay in the
    claims table (column needed); the counts here are its n_needed and n."""
    if r["verdict"] != "inconclusive":
        return "–"
    needed = str(r["needed"] or "")
    parts = []
    if needed.startswith("train longer") or "; train longer" in needed:
        parts.append("train longer")
    n_needed, n = _num(r["n_needed"]), _num(r["n"])
    if math.isfinite(n_needed) and math.isfinite(n):
        more = max(round(n_needed - n), 1)
        unit = str(r["unit"] or "runs")
        words = f"+{more} {unit} not beyond the bound" if "not beyond the bound" in needed else f"+{more} agreeing {unit}"
        cost = _num(r.get("seed_cost_seconds", math.nan))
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
    return _shorten("; ".join(parts) or "–", BOARD_DECIDE_CHARS)


def _estimate_cell(r: pd.Series) -> Cell:
    """The headline's estimate: the mean of the quantity (a share in %, a return ratio or difference as a number)."""
    mean = _num(r["mean"])
    if "share" in str(r["quantity"]):
        return Cell(fmt_pct(mean), {"value": mean})
    return Cell(fmt(mean, 2 if math.isfinite(mean) and abs(mean) < 10 else 0), {"value": mean})


def _beyond_cell(r: pd.Series) -> Cell:
    """"11 of 12 seeds": the runs strictly beyond the bound, the count behind the sign test's fraction."""
    fraction, n = _num(r["measurement"]), _num(r["n"])
    if not (math.isfinite(fraction) and math.isfinite(n)) or n <= 0:
        return Cell("–", {"value": fraction, "n": n})
    return Cell(f"{round(fraction * n)} of {round(n)} {r['unit']}", {"value": fraction, "n": n})


def board_table(stats: StatsBundle, meta: dict[str, Any]) -> Table | None:
    """The verdict board: one short line per headline claim (claims.csv headline rows), nothing over three lines.

    Each line: the claim and its question, the estimate (the mean), the runs beyond the bound, the sign test's
    interval of that fraction (drawn against 0.5 in the HTML), the verdict in words, and what would decide it."""
    claims = _claims_with_cost(stats)
    head = claims[claims["headline"]]
    if head.empty:
        return None
    rows, css = [], []
    for _, r in head.iterrows():
        label = Cell(claim_label(r, head), link=claim_anchor(r))
        interval = Cell(f"[{fmt(r['ci_low'], 2)}, {fmt(r['ci_high'], 2)}]",
                        {"value": _num(r["measurement"]), "low": _num(r["ci_low"]), "high": _num(r["ci_high"])},
                        "interval")
        verdict = _verdict_cell(r)
        rows.append([label, text_cell(_shorten(str(r["question"]), BOARD_QUESTION_CHARS)), _estimate_cell(r),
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


def board_summary(stats: StatsBundle) -> list[str]:
    """Two to four sentences above the board, from the headline rows: what is decided, and what the rest need."""
    claims = _claims_with_cost(stats)
    head = claims[claims["headline"]]
    if head.empty:
        return ["No headline claim could be computed from these statistics."]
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
        by_decide: dict[str, list[str]] = {}
        for i, r in open_.iterrows():
            by_decide.setdefault(decide_text(r), []).append(names[i])
        words = []
        for what, ids in by_decide.items():
            who = ", ".join(ids)
            if what.startswith(("+", "train")):
                words.append(f"{who} {'needs' if len(ids) == 1 else 'need'} {what}")
            elif "split evenly" in what:
                words.append(f"{who}: the runs so far split evenly, so no majority for more seeds to agree with")
            elif "split" in what:
                words.append(f"{who}: the runs so far split, and no affordable number of agreeing runs decides "
                             f"{'it' if len(ids) == 1 else 'them'}")
            else:
                words.append(f"{who}: {what}")
        out.append(f"{'The rest' if not decided.empty else 'What would decide them'}: {'; '.join(words)}.")
    out.append("Each verdict asks whether most runs (seeds) are beyond the claim's bound, by an exact sign test; "
               "the bar is that fraction's interval, against one half.")
    return out
