"""The rows of claims.csv: a return claim's and a share claim's rows at both levels, and what each row says."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd

from picker.stats.claims.parts import (affordable, bounded_part, mean_parts, moments_parts, pooled_sign_parts,
                                       sign_parts)
from picker.stats.claims.values import Values, parts_have_moments
from picker.stats.claims.verdicts import Bound, Part, combine, deciding, what_decides
from picker.stats.evidence import ACROSS, WITHIN
from picker.stats.ingest import Run
from picker.stats.intervals import NO_MEAN, Method
from picker.stats.settings import Settings


GREEDY, TRAINING = "greedy share", "training share"
ONE_RUN = "one run: says nothing about seed-to-seed variation"
NO_TRAIN_INTERVAL = ("no honest within-run interval from training counts: consecutive decisions share state and "
                     "Q-network, so they are not independent samples")


def score_quantity(runs: list[Run]) -> str:
    return "final return" if all(r.final_returns is not None for r in runs) else "last curve point return"


def random_decision_fraction(decisions: float) -> float:
    """Expected fraction of ``decisions`` training decisions drawn at random by the learner's epsilon schedule."""
    from picker.pickers.learner import PickerArgs, epsilon

    d = int(decisions)
    if d <= 0:
        return math.nan
    args = PickerArgs()
    return float(np.mean([epsilon(i, args) for i in range(d)]))


def training_decisions(run: Run) -> float:
    """All training decisions of a picker run (its last cumulative training block); NaN if not recorded."""
    if run.selections is None:
        return math.nan
    train = run.selections[run.selections.phase == "train"]
    if train.empty:
        return math.nan
    steps = train["step"].fillna(-1)
    return float(train[steps == steps.max()]["decisions"].sum(min_count=1))


def _mean_of(part: Part | None, measurement: float) -> float:
    """The estimate a row reports as ``mean``: a typical-run part's mean of its values, else the measurement."""
    return part.value_mean if part is not None and math.isfinite(part.value_mean) else measurement


@dataclass
class Rows:
    """The rows of claims.csv as they are added, with the settings they are judged at and each claim's words."""

    rows: list[dict[str, Any]]
    s: Settings
    #: claim id -> the paper's claim in words (claims.csv ``claim``)
    words: Mapping[str, str]

    def add(self, cid: str, key: tuple[str, str, str], level: str, quantity: str, parts: list[Part],
            measurement: float, lo: float, hi: float, detail: str, note: str = "", runs_unit: str = "seeds",
            role: str = "claim", rising: str = "", question: str = "") -> None:
        """One ``role`` row (claim | typical) from ``parts``, showing the deciding part's interval, and with
        several parts one ``part`` row each. ``measurement``/``lo``/``hi`` are used only when there are no parts."""
        env, scenario, variant = key
        unit = runs_unit if level == ACROSS else "episodes"
        shown = deciding(parts)
        if shown is not None:
            measurement, lo, hi = shown.estimate, shown.lo, shown.hi
            if len(parts) > 1:
                detail += f"; the interval shown is {shown.label}'s, the part that decided the verdict"
        methods = list(dict.fromkeys(p.method for p in parts)) or ([shown.method] if shown else [])
        self._append(cid, key, level, quantity, parts, measurement, lo, hi, detail, note, unit, role,
                     shown.label if shown else "", methods, shown.bound if shown else None, rising, question,
                     _mean_of(shown, measurement))
        if len(parts) > 1:
            for p in parts:
                self._append(cid, key, level, quantity, [p], p.estimate, p.lo, p.hi,
                             f"part {p.label} of {cid} ({level}, {quantity})", "", unit, "part", p.label, [p.method],
                             p.bound, question=question, mean=_mean_of(p, p.estimate))

    def _append(self, cid: str, key: tuple[str, str, str], level: str, quantity: str, parts: list[Part],
                measurement: float, lo: float, hi: float, detail: str, note: str, unit: str, role: str, part: str,
                methods: list[Method], bound: Bound | None, rising: str = "", question: str = "",
                mean: float = math.nan) -> None:
        env, scenario, variant = key
        needed_n, needed = what_decides(parts, unit, affordable(self.s, level))
        if rising and parts and all(p.method is NO_MEAN for p in parts):
            rising = ""  # said on the typical row, which is the one that can be decided
        if rising and combine([p.verdict for p in parts]) == "inconclusive":
            needed = f"{rising}; {needed}" if needed else rising
        if note and not parts:
            needed = note
        elif note:
            needed = f"{note}; {needed}" if needed else note
        self.rows.append({"claim_id": cid, "claim": self.words[cid], "scenario": scenario, "measurement": measurement,
                          "ci_low": lo, "ci_high": hi, "verdict": combine([p.verdict for p in parts]),
                          "detail": detail, "env": env, "variant": variant, "level": level, "quantity": quantity,
                          "n": min((p.n for p in parts), default=0), "unit": unit, "headline": False,
                          "n_needed": needed_n, "needed": needed, "role": role, "part": part,
                          "method": "; ".join(m.name for m in methods),
                          "assumes": "; ".join(f"{m.name}: {m.assumes}" for m in methods),
                          "bound_kind": bound.kind if bound else "", "bound_low": bound.low if bound else math.nan,
                          "bound_high": bound.high if bound else math.nan, "wave": 0,
                          "question": question or self.words[cid], "mean": mean})


def return_rows(rows: Rows, cid: str, key: tuple[str, str, str], quantity: str, parts: list[tuple[str, Values]],
                bound: Bound, question: str, detail: str, rising: str = "", runs_unit: str = "seeds",
                missing: str = "") -> None:
    """A return claim's rows at both levels: the mean (an estimate, no interval: :data:`picker.stats.intervals.NO_MEAN`) and
    the typical run (``question``: the sign test over seeds, or over one run's episodes), the headline's.
    No ``parts`` (a baseline the claim needs was not run): one empty row per level, saying ``missing``."""
    if not parts:
        for level in (ACROSS, WITHIN):
            rows.add(cid, key, level, quantity, [], math.nan, math.nan, math.nan, missing, note=missing)
        return
    m = len(parts)
    for level in (ACROSS, WITHIN):
        means, typical = [], []
        for label, v in parts:
            if level == ACROSS:
                means += mean_parts(label, v.across(), bound)
                typical += sign_parts(label, v.across(), bound, rows.s, m)
            elif v.episodes is not None:
                means += mean_parts(label, v.episodes, bound)
                typical += pooled_sign_parts(label, v.episodes, v.runs, bound, rows.s, m)
            elif v.moments:
                mean, _, n = v.moments[0]
                means += mean_parts(label, np.full(n, mean), bound)
                typical += moments_parts(label, v.moments, bound, rows.s, m)
        over = "seeds" if level == ACROSS else "episodes"
        rows.add(cid, key, level, quantity, means, math.nan, math.nan, math.nan, rising=rising, runs_unit=runs_unit,
                 detail=f"mean of {detail}, over {over}; an estimate only: {NO_MEAN.assumes}")
        who = "seeds" if level == ACROSS else "episodes (of one run: the sign test; of several pooled: Hoeffding)"
        note = "" if typical or level == ACROSS else (
            "no per-episode values to pair (the source gives only each run's mean, std and n)" if parts_have_moments(parts)
            else "no per-episode values recorded")
        rows.add(cid, key, level, f"{quantity}, typical run", typical, math.nan, math.nan, math.nan, rising=rising,
                 note=note,
                 role="typical", question=question if level == ACROSS else question.replace("runs", "episodes"),
                 detail=f"fraction of {who} whose {detail} is beyond the bound; supported if most are (exact sign test"
                 f"{', group-sequential over the audit looks' if rows.s.looks and level == ACROSS else ''}); "
                 f"{m} part(s): supported only if every part is, not supported if any part is at alpha / {m}")


def share_rows(rows: Rows, cid: str, key: tuple[str, str, str], term: int, runs: list[Run],
                 shares: pd.DataFrame, member: str | None, bound: Bound, what: str) -> None:
    """C2 / C3 rows: the share of ``member`` at ``term`` (None: of each run's most-picked member, whichever it
    is), on the greedy final evaluation and on training, across runs (one share per seed) and within run
    (one share per final-evaluation episode)."""
    env, scenario, variant = key
    s = rows.s
    mine = shares[(shares.env == env) & (shares.scenario == scenario) & (shares.variant == variant)
                  & (shares.term == term)] if not shares.empty else shares
    decisions = [d for d in (training_decisions(r) for r in runs) if np.isfinite(d) and d > 0]
    exploring = float(np.mean([random_decision_fraction(d) for d in decisions])) if decisions else math.nan
    phases = [(q, p) for q, p in ((GREEDY, "final"), (TRAINING, "train"))
              if not mine.empty and (mine.phase == p).any()]
    if not phases:
        for level in (ACROSS, WITHIN):
            rows.add(cid, key, level, TRAINING, [], math.nan, math.nan, math.nan,
                     f"no selection counts at term {term}", note="no selection counts in this source")
        return
    for quantity, phase in phases:
        sh = mine[mine.phase == phase].dropna(subset=["share"])
        # each run's share of the named member, or (C2) of the member that run picked most: evenness is per run
        if member is not None:
            tops = {seed: member for seed in sh.seed.unique()}
        else:
            tops = {seed: str(g.loc[g["share"].idxmax(), "member"]) for seed, g in sh.groupby("seed")}
        values = np.array([float(g[g.member == tops[seed]]["share"].sum()) for seed, g in sh.groupby("seed")])
        named = sorted(set(tops.values()))
        top = member if member is not None else (
            "each run's most-picked member (" + ", ".join(f"{m} in {list(tops.values()).count(m)}" for m in named) + ")")
        why = (f"the greedy evaluation's share is what the trained picker chooses; the training share mixes in "
               f"epsilon-greedy exploration ({exploring:.0%} of these runs' training decisions were drawn at random)"
               if np.isfinite(exploring) else "the greedy evaluation's share is what the trained picker chooses")
        base = (f"{'share of the final greedy evaluation' if phase == 'final' else 'share of all training'} env "
                f"steps of {top}{what} at term {term}; bound {bound.kind} "
                f"{bound.low if bound.kind == 'above' else bound.high:.3f}")
        if phase == "final":
            base += f"; {why}"
        # across runs: one share per seed, seeds in order (the betting interval reads them in sequence)
        parts = bounded_part(f"k{term}", values, bound, s, ACROSS)
        rows.add(cid, key, ACROSS, quantity, parts, float(values.mean()) if values.size else math.nan,
                 math.nan, math.nan, f"{base}; betting interval over {values.size} seeds (shares lie in [0, 1])")
        # the typical run, the headline's question: is the share beyond the bound in most runs?
        edge = bound.low if bound.kind == "above" else bound.high
        question = (f"most runs pick {member if member else 'their most-picked member'} "
                    f"{'more than' if bound.kind == 'above' else 'at most'} {edge:.0%} of the time at term {term}"
                    f"{'' if phase == 'final' else ' (over all training)'}")
        typical = sign_parts(f"k{term}", values, bound, s, 1)
        rows.add(cid, key, ACROSS, f"{quantity}, typical run", typical, math.nan, math.nan, math.nan,
                 f"fraction of seeds whose {base.split(';')[0]} is beyond the bound; supported if most runs are "
                 f"(exact sign test{', group-sequential over the audit looks' if s.looks else ''})",
                 role="typical", question=question)
        # within run: greedy per-episode shares; none for training counts
        if phase == "train":
            rows.add(cid, key, WITHIN, quantity, [], float(values.mean()) if values.size else math.nan, math.nan,
                     math.nan, f"{base}; no interval", note=NO_TRAIN_INTERVAL)
            continue
        episodes = [(r.final_episode_selections, tops[r.seed]) for r in runs if r.final_episode_selections is not None
                    and r.seed in tops and tops[r.seed] in r.final_episode_selections.columns]
        if episodes:
            per_episode = np.concatenate([
                (frame[who].to_numpy(np.float64) / frame.sum(axis=1).to_numpy(np.float64))[frame.sum(axis=1) > 0]
                for frame, who in episodes])
            parts = bounded_part(f"k{term}", per_episode, bound, s, WITHIN, runs=len(episodes))
            how = "Hoeffding interval" if len(episodes) > 1 else "betting interval"
            rows.add(cid, key, WITHIN, quantity, parts, parts[0].estimate, parts[0].lo, parts[0].hi,
                     f"{base}; {how} over {per_episode.size} final-evaluation episodes of {len(episodes)} "
                     f"run(s) pooled (each episode's share is one sample)")
            typical = pooled_sign_parts(f"k{term}", per_episode, len(episodes), bound, s, 1)
            rows.add(cid, key, WITHIN, f"{quantity}, typical run", typical, math.nan, math.nan, math.nan,
                     f"fraction of final-evaluation episodes whose share is beyond the bound ({len(episodes)} run(s); "
                     f"one run: exact sign test, several pooled: Hoeffding on the fraction)", role="typical",
                     question=question.replace("most runs", "most episodes"))
        else:
            rows.add(cid, key, WITHIN, quantity, [], float(values.mean()) if values.size else math.nan, math.nan,
                     math.nan, f"{base}; no per-episode selections recorded",
                     note="no per-episode selections in this source")
