"""The mirrors of the paper's tables: Figs. 4 and 5 (who was selected, per picking term) and Fig. 6 (the final
reward's normal-distribution analysis, and its sound counterpart), each beside the paper's own numbers (paper.csv)
where the paper gives them.
"""

from __future__ import annotations

from typing import Any

import pandas as pd

from picker.report.data import StatsBundle, confidence_percent, family_of, is_missing
from picker.report.formatting import (Cell, Table, as_float, fmt, fmt_int, fmt_pct, int_cell, interval_cell, num_cell,
                                      pct_cell, term_text, text_cell)


def _scenario_rows(frame: pd.DataFrame, scenario: str) -> pd.DataFrame:
    """The rows of one scenario."""
    return frame[frame["scenario"] == scenario]


def _paper(stats: StatsBundle, figure: str, scenario: str) -> pd.DataFrame:
    """paper.csv's rows of one of the paper's figures and scenarios (empty where it has none)."""
    paper = stats["paper"]
    if paper.empty:
        return paper
    return paper[(paper["figure"].astype(str) == figure) & (paper["scenario"] == family_of(stats, scenario))]


def _paper_value(paper: pd.DataFrame, term: int, quantity: str, member: str = "") -> float | None:
    """The paper's value of ``quantity`` at ``term`` (for ``member``, or for the picker); None where it gives none."""
    rows = paper[(paper["term"] == term) & (paper["quantity"] == quantity) & (paper["member"] == member)]
    return None if rows.empty else float(rows["value"].iloc[0])


def _paper_value_any_term(paper: pd.DataFrame, quantity: str, member: str) -> float | None:
    """The paper's value of a quantity with no term (a member's own reward); None where it gives none."""
    rows = paper[(paper["quantity"] == quantity) & (paper["member"] == member)]
    return None if rows.empty else float(rows["value"].iloc[0])


#: the paper's members of both its scenarios (Figs. 4-6: differ PPO 2024, TRPO 1000, SAC 557; similar PPO 996,
#: TRPO 963, SAC 983), which a scenario drawn from fewer of the trained algos departs from
PAPER_MEMBERS = "PPO, TRPO and SAC"


def _drawn_from(record: dict[str, Any]) -> tuple[list[str], list[str]] | None:
    """(algos drawn from, trained algos left out) of a scenario record written with its own ``algos`` (the record's
    ``algos`` and ``subpolicy_algos``, picker/scenarios/build.py) that leaves some out; None otherwise."""
    drawn, trained = record.get("algos"), record.get("subpolicy_algos")
    if not isinstance(drawn, list) or not isinstance(trained, list):
        return None
    left_out = [str(a) for a in trained if a not in drawn]
    return ([str(a) for a in drawn], left_out) if left_out else None


def departure_sentences(stats: StatsBundle, scenario: str | None = None) -> list[str]:
    """One sentence per scenario whose members were drawn from some of the trained algos only (config
    ``scenarios.<name>.algos``), from its record: which, which were left out, and that the paper's members were
    all three. A family of member sets (``scenarios.per_seed``) is named once; ``scenario``: that scenario's (or
    its family's) sentence alone. [] when every scenario drew from every trained algo."""
    out: dict[str, str] = {}
    for (_, name), record in stats.scenarios.items():
        family = family_of(stats, name)
        drawn = _drawn_from(record)
        if drawn is None or family in out or scenario not in (None, name, family):
            continue
        sets = " (each of its member sets)" if family != name else ""
        out[family] = (f"{family}{sets}: drawn from {', '.join(drawn[0])} (subpolicies.algos also has "
                       f"{', '.join(drawn[1])}): a departure from the paper, whose {record.get('rule', family)} "
                       f"members were {PAPER_MEMBERS}.")
    return list(out.values())


def selection_phase(stats: StatsBundle) -> str:
    """Phase shown in selection tables: ``train`` (the paper counts selections over training) if present."""
    phases = list(dict.fromkeys(stats["selection_summary"]["phase"]))
    return "train" if "train" in phases else (phases[0] if phases else "train")


def _share_cell(group: pd.DataFrame, member: str) -> Cell:
    """A member's share of env steps in one (term, variant) group: mean [interval] · mean env-step count."""
    m = group[group["member"] == member]
    if m.empty:
        return Cell("–")
    r = m.iloc[0]
    cell = interval_cell(r["share_mean"], r["share_ci_low"], r["share_ci_high"], 0, pct=True)
    cell.text += f" · {fmt_int(r['env_steps_mean'])}"
    cell.values["env_steps"] = as_float(r["env_steps_mean"])
    return cell


def _selection_row(term: Any, variant: str, group: pd.DataFrame, members: list[str], f6: pd.DataFrame) -> list[Cell]:
    """This run's row of a (term, variant): each member's share, the final reward (Fig. 6's), the seed count."""
    row = [text_cell(term_text(term)), text_cell(variant), *(_share_cell(group, member) for member in members)]
    fr = f6[(f6["variant"] == variant) & (f6["term"] == term)]
    row.append(num_cell(fr["final_reward"].iloc[0]) if not fr.empty else Cell("–"))
    n = int(group["n_seeds"].iloc[0]) if not is_missing(group["n_seeds"].iloc[0]) else 0
    row.append(int_cell(n))
    return row


def _paper_selection_row(paper: pd.DataFrame, term: int, members: list[str], figure: str) -> list[Cell]:
    """The paper's row of a term (its Fig. 4 or 5): each member's share and env steps, and its final reward."""
    row = [text_cell(term_text(term)), text_cell(f"paper (Fig. {figure})", "paper")]
    for member in members:
        share = _paper_value(paper, term, "share", member)
        steps = _paper_value(paper, term, "env_steps", member)
        text = fmt_pct(share) + (f" · {fmt_int(steps)}" if steps is not None else "")
        row.append(Cell(text, {"value": as_float(share)}, "paper") if share is not None else Cell("–"))
    final = _paper_value(paper, term, "final_reward")
    row.append(num_cell(final, 0) if final is not None else Cell("–"))
    row.append(Cell(""))
    return row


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
        rows.append(_selection_row(term, variant, group, members, f6))
        css.append("")
        last_of_term = index + 1 == len(groups) or groups[index + 1][0][0] != term
        first_member = members[0] if members else ""
        if last_of_term and not paper.empty and _paper_value(paper, int(term), "share", first_member) is not None:
            rows.append(_paper_selection_row(paper, int(term), members, figure))
            css.append("paper")
    caption = (f"Share of environment steps each member controlled ({phase} phase), mean over seeds with a "
               f"{confidence_percent(meta)}% interval across seeds, then the mean env-step count; final reward is the "
               f"mean of the last evaluation point (Fig. 6 definition). Rows marked paper are the paper's Figure "
               f"{figure}.")
    caption = " ".join([caption, *departure_sentences(stats, scenario)])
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
    ci = confidence_percent(meta)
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
