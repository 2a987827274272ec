"""The paper's claims, each judged from an interval (see ``picker/stats/__init__.py``, claims.csv).

Verdict rule, for every claim: the claim names a side of a bound. ``supported`` if the whole
interval lies on the claim's side, ``not supported`` if the whole interval lies on the other
side, else ``inconclusive`` (also when there is no interval: one seed, or the run is missing).
Intervals are across seeds (Student t), so with 2 seeds they are wide (t_{0.975,1} = 12.7).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pandas as pd

from picker.stats import paper, significance
from picker.stats.collect import Collection
from picker.stats.tables import Settings, best_member, final_mean, per_seed_shares, run_score, scenario_rewards

CLAIMS = {
    "C1": "The picker's return is within +-20% of its sub-policies' returns",
    "C2": "With picking term 1 the picker picks its sub-policies nearly evenly",
    "C3": "With picking term 6 the picker picks the best sub-policy more than 90% of the time when sub-policies differ",
    "C4": "With picking terms 3 to 9 the picker beats the best sub-policy when sub-policies are similar",
    "C5": "A picking term that is too long (> 10 steps) hurts the picker's return",
}


def side_verdict(low: float, high: float, bound: float, above: bool) -> str:
    """``supported`` if [low, high] is wholly above (``above``) / below the bound, ``not supported`` if wholly on the other side."""
    if not (np.isfinite(low) and np.isfinite(high)):
        return "inconclusive"
    if (above and low > bound) or (not above and high < bound):
        return "supported"
    if (above and high <= bound) or (not above and low >= bound):
        return "not supported"
    return "inconclusive"


def combine(verdicts: list[str]) -> str:
    """All parts supported -> supported; any part not supported -> not supported; else inconclusive."""
    if verdicts and all(v == "supported" for v in verdicts):
        return "supported"
    if any(v == "not supported" for v in verdicts):
        return "not supported"
    return "inconclusive"


def _row(cid: str, env: str, scenario: str, variant: str, measurement: float, lo: float, hi: float, verdict: str,
         detail: str) -> dict[str, Any]:
    return {"claim_id": cid, "claim": CLAIMS[cid], "scenario": scenario, "measurement": measurement, "ci_low": lo,
            "ci_high": hi, "verdict": verdict, "detail": detail, "env": env, "variant": variant}


def _rule(c: Collection, env: str, scenario: str, scenario_rules: dict[str, str]) -> str:
    record = c.scenarios.get(env, {}).get(scenario) or {}
    return str(record.get("rule") or scenario_rules.get(scenario) or scenario)


def claims_table(c: Collection, selections: pd.DataFrame, s: Settings, scenario_rules: dict[str, str]) -> pd.DataFrame:
    """One row per claim and (env, scenario, variant) it applies to."""
    rows: list[dict[str, Any]] = []
    pickers: dict[tuple[str, str, str], dict[int, list[float]]] = {}
    for run in c.runs:
        if run.kind == "picker" and np.isfinite(run_score(run)):
            pickers.setdefault((run.env, run.scenario, run.variant), {}).setdefault(run.term, []).append(run_score(run))
    shares = per_seed_shares(selections)
    shares = shares[shares.phase == "train"] if not shares.empty else shares
    for (env, scenario, variant), by_term in sorted(pickers.items()):
        rule = _rule(c, env, scenario, scenario_rules)
        rewards = scenario_rewards(c, env, scenario)
        # C1: ratio of the picker's mean to the sub-policies' average reward, t interval over seeds, every term
        if rewards:
            base = float(np.mean(list(rewards.values())))
            parts, worst, los, his = [], (np.nan, 0.0), [], []
            for term, values in sorted(by_term.items()):
                # relative to |base| so that negative returns (e.g. Pendulum) keep the claim's direction
                ratio = 1 + (np.asarray(values) - base) / abs(base)
                lo, hi = paper.t_interval(ratio, s.confidence)
                inside = [side_verdict(lo, hi, 1 - s.within, True), side_verdict(lo, hi, 1 + s.within, False)]
                parts.append(combine(inside))
                if abs(ratio.mean() - 1) >= abs(worst[1] - 1) or np.isnan(worst[0]):
                    worst = (term, float(ratio.mean()))
                los.append(lo)
                his.append(hi)
            # envelope over terms; NaN (not +-inf) when no term has an interval (e.g. one seed)
            lo_env = float(np.nanmin(los)) if np.isfinite(los).any() else np.nan
            hi_env = float(np.nanmax(his)) if np.isfinite(his).any() else np.nan
            rows.append(_row("C1", env, scenario, variant, worst[1], lo_env, hi_env, combine(parts),
                             f"1 + (picker - base) / |base|, base = sub-policies' average reward {base:.1f}, per term t interval over "
                             f"seeds; worst term k{worst[0]}; interval is the envelope over terms; bounds "
                             f"[{1 - s.within:g}, {1 + s.within:g}]; terms {sorted(by_term)}"))
        # C2: term 1 largest train share <= 1/M + tolerance
        sh = shares[(shares.env == env) & (shares.scenario == scenario) & (shares.variant == variant)
                    & (shares.term == 1)] if not shares.empty else shares
        if 1 in by_term:
            if sh.empty:
                rows.append(_row("C2", env, scenario, variant, np.nan, np.nan, np.nan, "inconclusive",
                                 "no selection counts for term 1"))
            else:
                n_members = sh.member.nunique()
                mean_share = sh.groupby("member")["share"].mean()
                top = str(mean_share.idxmax())
                lo, hi = paper.t_interval(sh[sh.member == top]["share"].to_numpy(), s.confidence)
                bound = 1 / n_members + s.even_tolerance
                rows.append(_row("C2", env, scenario, variant, float(mean_share.max()), lo, hi,
                                 side_verdict(lo, hi, bound, False),
                                 f"largest training share ({top}) over {len(sh[sh.member == top])} seeds, t interval; "
                                 f"nearly even means at most 1/{n_members} + {s.even_tolerance:g} = {bound:.3f}"))
        # C3: differ scenarios, term 6: share of the best member > greedy_share
        if rule == "differ" and 6 in by_term and rewards:
            best = max(rewards, key=rewards.get)
            sh6 = shares[(shares.env == env) & (shares.scenario == scenario) & (shares.variant == variant)
                         & (shares.term == 6) & (shares.member == best)] if not shares.empty else shares
            if sh6.empty:
                rows.append(_row("C3", env, scenario, variant, np.nan, np.nan, np.nan, "inconclusive",
                                 f"no selection counts of the best member {best} at term 6"))
            else:
                v = sh6["share"].to_numpy()
                lo, hi = paper.t_interval(v, s.confidence)
                rows.append(_row("C3", env, scenario, variant, float(v.mean()), lo, hi,
                                 side_verdict(lo, hi, s.greedy_share, True),
                                 f"training share of the best member {best} (scenario reward {rewards[best]:.1f}) over "
                                 f"{v.size} seeds, t interval; bound {s.greedy_share:g}"))
        # C4: similar scenarios, terms in range beat the best member (Welch interval of the difference)
        low_t, high_t = s.synergy_terms
        terms = [t for t in sorted(by_term) if low_t <= t <= high_t]
        if rule == "similar" and terms:
            name, b = best_member(c, env, scenario)
            parts, diffs, los, his = [], [], [], []
            for t in terms:
                a = by_term[t]
                if name:
                    res = significance.welch_test(a, b, s.confidence)
                    diff, (lo, hi) = res.effect, res.effect_ci
                elif rewards:
                    ref = max(rewards.values())
                    diff = float(np.mean(a)) - ref
                    lo, hi = (x - ref for x in paper.t_interval(a, s.confidence))
                else:
                    continue
                parts.append(side_verdict(lo, hi, 0.0, True))
                diffs.append(diff), los.append(lo), his.append(hi)
            if diffs:
                i = int(np.argmin(diffs))
                against = (f"best member baseline {name} ({len(b)} seeds), Welch interval" if name
                           else "best scenario member reward (constant), t interval of the picker")
                rows.append(_row("C4", env, scenario, variant, diffs[i], los[i], his[i], combine(parts),
                                 f"picker final mean minus {against}; terms {terms}; reported: the smallest "
                                 f"difference (k{terms[i]}); supported only if every term's interval is above 0"))
        # C5: long terms (> long_term) vs terms in the synergy range, per-seed averages, Welch interval
        long_terms = [t for t in by_term if t > s.long_term]
        if long_terms and terms:
            mid = [v for t in terms for v in by_term[t]]
            long = [v for t in long_terms for v in by_term[t]]
            res = significance.welch_test(long, mid, s.confidence)
            rows.append(_row("C5", env, scenario, variant, res.effect, res.effect_ci[0], res.effect_ci[1],
                             side_verdict(res.effect_ci[0], res.effect_ci[1], 0.0, False),
                             f"mean final return of runs with terms {sorted(long_terms)} minus runs with terms "
                             f"{terms} (each run = one seed of one term), Welch interval; supported if below 0"))
    return pd.DataFrame(rows, columns=["claim_id", "claim", "scenario", "measurement", "ci_low", "ci_high", "verdict",
                                       "detail", "env", "variant"])
