"""claims.csv and claim_sequence.csv: every registered claim (:data:`.registry.REGISTRY`) evaluated on every
picker configuration by one loop, and each verdict's headline row chosen."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import replace

import numpy as np
import pandas as pd

from picker.stats.claims.cost import cost_per_seed
from picker.stats.claims.registry import REGISTRY, Claim, Configuration, paper_rule
from picker.stats.claims.rows import GREEDY, ONE_RUN, Rows
from picker.stats.collect import Collection
from picker.stats.evidence import ACROSS, WITHIN
from picker.stats.ingest import Run
from picker.stats.references import run_score
from picker.stats.scenario_checks import not_built
from picker.stats.settings import COLUMNS, Settings
from picker.stats.summaries import per_seed_shares


def claims_table(c: Collection, selections: pd.DataFrame, s: Settings, scenario_rules: dict[str, str],
                 variants: dict[str, dict[str, str]] | None = None,
                 uses_out: dict[tuple[str, str, str, str], list[Run]] | None = None,
                 registry: Mapping[str, Claim] = REGISTRY) -> pd.DataFrame:
    """One row per claim, (env, scenario, variant), level and quantity; ``headline`` marks the row each verdict rests on.
    A scenario that is not built (:mod:`picker.stats.scenario_checks`) has no rows.

    ``variants``: config ``picker.variants`` ({name: {update, observe}}), for C7's pairs of variants.
    ``uses_out``: if given, filled with (claim, env, scenario, variant) -> the runs the claim is computed from
    (what the sequential audit runs more seeds of). ``registry``: the claims to evaluate, in order."""
    rows = Rows([], s, {cid: entry.words for cid, entry in registry.items()})
    pickers: dict[tuple[str, str, str], dict[int, list[Run]]] = {}
    for run in c.runs:
        if run.kind == "picker" and np.isfinite(run_score(run)):
            pickers.setdefault((run.env, run.scenario, run.variant), {}).setdefault(int(run.term), []).append(run)
    shares = per_seed_shares(selections)
    timed = [r.phase_seconds["final_eval"] for runs in pickers.values() for rs in runs.values() for r in rs
             if r.phase_seconds is not None]
    final_eval_estimate = float(np.mean(timed)) if timed else math.nan
    unbuilt = not_built(c, *s.checks)  # scenarios whose members the rule could not split: no claim is decided on them
    for key, by_term in sorted(pickers.items()):
        env, scenario, variant = key
        if (env, scenario) in unbuilt:
            continue
        x = Configuration(c, s, key, by_term, paper_rule(c, env, scenario, scenario_rules), shares, pickers, variants)
        first = len(rows.rows)
        uses: dict[str, list[Run]] = {}  # claim -> the runs (configurations) it is computed from
        for cid, entry in registry.items():
            for ask in entry.ask(x):
                uses[cid] = ask.uses
                ask.add_rows(rows, cid, x)
        mine = rows.rows[first:]
        for r in mine:  # what one more seed of this claim's configurations costs
            r["configurations"], r["seed_cost_seconds"] = cost_per_seed(uses.get(r["claim_id"], []), final_eval_estimate)
        if uses_out is not None:
            uses_out.update({(cid, env, scenario, variant): runs for cid, runs in uses.items()})
        mark_headlines(mine, ACROSS if min(len(v) for v in by_term.values()) >= 2 else WITHIN)
    # seed_cost_seconds, a timing, rides along for run.py to split into claim_cost.csv: claims.csv stays a pure result
    frame = pd.DataFrame(rows.rows, columns=COLUMNS["claims"] + ["seed_cost_seconds"])
    frame["headline"] = frame["headline"].astype(bool)
    return frame


def mark_headlines(rows: list[dict], level: str) -> None:
    """Mark each claim's headline among one configuration's ``rows``: its typical-run row at ``level`` (across
    runs where every configuration it uses has >= 2 seeds, else within run), else its mean row there; of a share
    claim the greedy share's where the source has one."""
    for cid in dict.fromkeys(r["claim_id"] for r in rows):
        candidates = [r for r in rows if r["claim_id"] == cid and r["level"] == level and r["role"] == "typical"]
        candidates = candidates or [r for r in rows if r["claim_id"] == cid and r["level"] == level
                                    and r["role"] == "claim"]
        greedy = [r for r in candidates if r["quantity"].startswith(GREEDY) and r["n"] > 0]
        chosen = greedy or [r for r in candidates if not r["quantity"].startswith(GREEDY)] or candidates
        chosen[0]["headline"] = True
        if level == WITHIN:
            chosen[0]["detail"] += f"; headline at the within-run level: {ONE_RUN}"


#: run kinds whose seeds are the picker seeds (the runs of every claim across runs); sub-policy seeds are not
SEEDED_KINDS = ("picker", "member", "random_picker", "random_actions", "oracle")


def claims_sequence(c: Collection, selections: pd.DataFrame, s: Settings, scenario_rules: dict[str, str],
                    variants: dict[str, dict[str, str]] | None = None,
                    registry: Mapping[str, Claim] = REGISTRY) -> pd.DataFrame:
    """The across-runs claim and typical rows recomputed on the first n picker seeds, n = 2 .. all (claim_sequence.csv).

    Seeds are taken in order (0, 1, 2, ...), never chosen: row n uses exactly the n smallest seeds. It shows how
    each verdict was reached as seeds were added; each row's interval is the fixed-n interval of its method."""
    seeds = sorted({int(r.seed) for r in c.runs if r.kind in SEEDED_KINDS and r.seed is not None})
    frames = []
    for n in range(2, len(seeds) + 1):
        keep = set(seeds[:n])
        sub = Collection(runs=[r for r in c.runs if r.kind not in SEEDED_KINDS or r.seed in keep],
                         scenarios=c.scenarios, files=c.files, imports=c.imports, failed=c.failed)
        chosen = selections[selections.seed.isin(keep)] if not selections.empty else selections
        table = claims_table(sub, chosen, replace(s, n_seeds=n) if s.looks else s, scenario_rules, variants,
                             registry=registry)
        table = table[(table.level == ACROSS) & table.role.isin(["claim", "typical"])].copy()
        table["n_seeds"] = n
        table["seeds"] = " ".join(str(x) for x in seeds[:n])
        frames.append(table)
    columns = list(COLUMNS["claim_sequence"])
    if not frames:
        return pd.DataFrame(columns=columns)
    return pd.concat(frames, ignore_index=True)[columns]
