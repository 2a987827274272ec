"""The report's member sets, for a config with ``scenarios.per_seed`` (one member set of each scenario per
sub-policy training seed: ``similar-s0``, ``similar-s1``, ...): the verdict board's lines across member sets, the
section's table of each set's members beside its verdicts, the claims across sets, rliable across sets, and the
variance split.

Each reads what the stats stage wrote and computes nothing: the board lines, the claims across sets and rliable's
aggregates, profiles and probability of improvement across sets are the across-task builders of
:mod:`picker.report.across_tables` and :mod:`picker.report.across_figures` over the across-set tables
(:data:`SET_VIEW`); a set's
members are its scenario record's (algorithm, network, checkpoint step, evaluation mean: what the scenarios stage
chose it by), its verdicts its claims.csv headline rows, its split check its scenario_checks.csv row; the variance
split is variance_split.csv (:mod:`picker.stats.variance`), with its own ``method`` and ``assumes``. Without member
sets every builder returns None and nothing of them shows.
"""

from __future__ import annotations

from typing import Any

import pandas as pd

from picker.report.across_tables import SET_VIEW, across_board_table, claims_across_table, unique_text
from picker.report.data import StatsBundle, confidence_percent, is_missing
from picker.report.formatting import Cell, Table, as_float, fmt, fmt_int, fmt_sig, int_cell, text_cell

#: the id of the member-set section (its HTML anchor, its LaTeX label ``sec:<id>``)
SECTION_ID = SET_VIEW.section
#: the ids of the section's tables and figures, in order
SET_ITEMS = ("member_sets", "claims_across_sets", SET_VIEW.aggregates, SET_VIEW.profiles, SET_VIEW.improvement,
             "variance_split")


def board_sets_table(stats: StatsBundle, meta: dict[str, Any]) -> Table | None:
    """The verdict board's lines across member sets: the across-task board lines over claims_across_sets.csv."""
    return across_board_table(stats, meta, SET_VIEW)


def claims_across_sets_table(stats: StatsBundle, meta: dict[str, Any]) -> Table | None:
    """claims_across_sets.csv as it is, as the claims across tasks are shown."""
    return claims_across_table(stats, meta, SET_VIEW)


def members_text(record: dict[str, Any] | None) -> str:
    """A scenario record's members: "ppo mlp @ 20,000: 812.3; ..." (algorithm, network, checkpoint step, the
    checkpoint's evaluation mean return); "no scenario record" without one."""
    if record is None:
        return "no scenario record"
    parts = []
    for m in record.get("members") or []:
        name = " ".join(str(m[k]) for k in ("algo", "arch") if not is_missing(m.get(k))) or str(m.get("name", ""))
        step = "" if is_missing(m.get("step")) else f" @ {fmt_int(m['step'])}"
        parts.append(f"{name}{step}: {fmt(m.get('mean'), 1)}")
    return "; ".join(parts)


def _training_seed(record: dict[str, Any] | None) -> str:
    """The sub-policy training seed a set's members share (its record's), "–" without a record."""
    seeds = list(dict.fromkeys(str(m.get("seed")) for m in (record or {}).get("members") or []
                               if not is_missing(m.get("seed"))))
    return ", ".join(seeds) if seeds else "–"


def _built_text(checks: pd.DataFrame, env: str, name: str) -> str:
    """"built", or "not built: <reason>", from the set's scenario_checks.csv row; "" without a row."""
    row = checks[(checks["env"] == env) & (checks["scenario"] == name)] if not checks.empty else checks
    if row.empty:
        return ""
    r = row.iloc[0]
    built = str(r["built"]).strip().lower() in ("true", "1", "1.0")
    return "built" if built else f"not built: {'' if is_missing(r['reason']) else r['reason']}".rstrip(": ")


def _verdicts_text(claims: pd.DataFrame, env: str, name: str) -> str:
    """A set's headline verdicts: "C1 paper: supported; C3 paper: inconclusive", in claims.csv order."""
    head = claims[claims["headline"].astype(bool) & (claims["env"] == env) & (claims["scenario"] == name)]
    return "; ".join(f"{r['claim_id']}{' ' + str(r['variant']) if not is_missing(r['variant']) else ''}: "
                     f"{r['verdict']}" for _, r in head.iterrows()) or "no headline claim"


def member_sets_table(stats: StatsBundle, meta: dict[str, Any]) -> Table | None:
    """One row per (env, member set), families in config order and sets in training-seed order: the set's
    training seed, its members (scenario record), its split check and its headline verdicts; None without member
    sets."""
    if not stats.member_sets:
        return None
    checks = stats["scenario_checks"] if "scenario_checks" in stats.tables else pd.DataFrame()
    claims = stats["claims"]
    envs = list(dict.fromkeys(env for env, name in stats.scenarios if name in stats.member_sets))
    envs += [e for e in dict.fromkeys(claims["env"]) if e not in envs and
             claims["scenario"].isin(list(stats.member_sets)).any()]
    rows = []
    for env in envs:
        for name, family in stats.member_sets.items():
            record = stats.scenarios.get((env, name))
            rows.append([text_cell(env), text_cell(family), text_cell(name), text_cell(_training_seed(record)),
                         text_cell(members_text(record)), text_cell(_built_text(checks, env, name)),
                         text_cell(_verdicts_text(claims, env, name))])
    if not rows:
        return None
    return Table(id="member_sets", title="Member sets: their members and verdicts",
                 caption=("One row per member set (scenarios.per_seed: one per sub-policy training seed, each chosen "
                          "by its scenario's rule from that seed's checkpoints alone). Members: algorithm, network, "
                          "checkpoint step and that checkpoint's evaluation mean return, as the scenarios stage "
                          "chose it (the scenario record). Split check: scenario_checks.csv. Verdicts: the set's "
                          "own headline claims (claims.csv), each an exact sign test over that set's picker seeds "
                          "alone; a set not built has none. Whether a verdict holds for one set, some or all: the "
                          "claims across member sets below."),
                 columns=["env", "scenario", "member set", "training seed", "members (step: return)",
                          "split check", "headline verdicts"],
                 rows=rows, align="lllrp{0.3\\linewidth}p{0.14\\linewidth}p{0.22\\linewidth}")


def variance_split_table(stats: StatsBundle, meta: dict[str, Any]) -> Table | None:
    """variance_split.csv as it is: per (env, family, variant, term) the between-set and within-set variance of
    the picker's final return, the ICC with its interval, the F test and where more compute should go; None
    without rows."""
    split = stats["variance_split"] if "variance_split" in stats.tables else pd.DataFrame()
    if split.empty:
        return None
    rows = []
    for _, r in split.iterrows():
        icc = fmt(r["icc"], 2) if is_missing(r["icc_low"]) else (
            f"{fmt(r['icc'], 2)} [{fmt(r['icc_low'], 2)}, {fmt(r['icc_high'], 2)}]")
        note = "" if is_missing(r["note"]) else str(r["note"])
        rows.append([text_cell(r["env"]), text_cell(f"{r['family']} / {r['variant']}"), int_cell(r["term"]),
                     Cell(f"{fmt_int(r['n_sets'])} × {fmt(r['seeds_per_set'], 1)}",
                          {"n_sets": as_float(r["n_sets"]), "seeds_per_set": as_float(r["seeds_per_set"]),
                           "n_runs": as_float(r["n_runs"])}),
                     Cell(fmt_sig(r["between"]), {"value": as_float(r["between"]),
                                                  "raw": as_float(r["between_raw"])}),
                     Cell(fmt_sig(r["within"]), {"value": as_float(r["within"])}),
                     Cell(icc, {"value": as_float(r["icc"]), "low": as_float(r["icc_low"]),
                                "high": as_float(r["icc_high"])}),
                     Cell(fmt(r["f_p_value"], 3), {"value": as_float(r["f_p_value"])}),
                     Cell(fmt_sig(r["set_cost"]), {"value": as_float(r["set_cost"])}),
                     text_cell(r["advice"]), text_cell(note)])
    methods = " | ".join(unique_text(split, "method"))
    assumes = " | ".join(unique_text(split, "assumes"))
    caption = (f"The picker's final return (each run's final-evaluation mean return, one value per picker seed) "
               f"split, per env, scenario, variant and term, over the member sets of the scenario (sets × picker "
               f"seeds a set, mean): between, the variance of a set's true mean across member sets (moment "
               f"estimate (MSB − MSW) / n0, truncated at 0, the note says when); within, the variance between "
               f"picker seeds of one set (MSW); ICC, the share of the two that is between sets, with its "
               f"{confidence_percent(meta)}% interval; F test p: of no between-set variance. Set cost: what a new "
               f"member set costs beyond its picker seeds, in picker seeds (the job-cost model); advice: Cochran's "
               f"cost-optimal picker seeds a set, sqrt(set cost × within / between), against this design's. With "
               f"few member sets the between-set estimate is itself uncertain: the interval says how much, for normal returns (on other shapes it under-covers: each row's note gives the worst measured coverage). "
               f"Method: {methods}. Assumes: {assumes}.")
    return Table(id="variance_split", title="Where the variance is: between member sets and within a set",
                 caption=caption,
                 columns=["env", "scenario / variant", "k", "sets × seeds", "between", "within", "ICC [interval]",
                          "F test p", "set cost", "advice", "note"],
                 rows=rows, align="llrrrrrrrp{0.22\\linewidth}p{0.14\\linewidth}")
