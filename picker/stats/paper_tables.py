"""The paper's own numbers (paper.csv) and its Figure 6 recomputed beside sound intervals (figure6.csv)."""

from __future__ import annotations

from typing import Any

import numpy as np
import pandas as pd

from picker.stats import paper
from picker.stats.collect import Collection
from picker.stats.ingest import Run
from picker.stats.references import final_mean, scenario_rewards
from picker.stats.settings import Settings, table_frame


# ---------------- figure 6 ----------------
def figure6_table(c: Collection, s: Settings) -> pd.DataFrame:
    rows = []
    groups: dict[tuple, list[Run]] = {}
    for run in c.runs:
        if run.kind == "picker":
            groups.setdefault((run.env, run.scenario, run.variant, run.term), []).append(run)
    for (env, scenario, variant, term), group in sorted(groups.items(), key=lambda kv: str(kv[0])):
        rewards = scenario_rewards(c, env, scenario)
        if not rewards:
            continue
        lo, avg, hi = paper.thresholds(list(rewards.values()))
        row: dict[str, Any] = {"env": env, "scenario": scenario, "variant": variant, "term": term,
                               "threshold_min": lo, "threshold_avg": avg, "threshold_max": hi}
        last = [r.curve[-1] for r in group if r.curve]
        if last:
            means = np.array([p.mean for p in last])
            # pooled over seeds' last-point episodes (equal counts): total variance, ddof=0
            pooled_std = float(np.sqrt(np.mean([p.std ** 2 for p in last]) + means.var()))
            row.update(paper.figure6_row(float(means.mean()), pooled_std, list(rewards.values())))
        finals = [r for r in group if r.final_returns is not None]
        if finals:
            episodes = np.concatenate([r.final_returns for r in finals])
            seed_means = [final_mean(r) for r in finals]
            t_lo, t_hi = paper.t_interval(episodes, s.confidence)
            b_lo, b_hi = paper.bootstrap_mean_interval(seed_means, s.confidence, s.bootstrap_reps, s.seed)
            row.update({"mean": float(episodes.mean()), "t_ci_low": t_lo, "t_ci_high": t_hi,
                        "p_mean_gt_min": paper.prob_mean_exceeds(episodes, lo),
                        "p_mean_gt_avg": paper.prob_mean_exceeds(episodes, avg),
                        "p_mean_gt_max": paper.prob_mean_exceeds(episodes, hi),
                        "seed_boot_low": b_lo, "seed_boot_high": b_hi, "n_episodes": int(episodes.size),
                        "n_seeds": len(finals)})
        rows.append(row)
    return table_frame("figure6", rows)


# ---------------- the paper's own numbers ----------------
def paper_table() -> pd.DataFrame:
    """Figures 4, 5 and 6 as printed (shares as fractions), with ``recomputed`` where we can recompute them."""
    rows = []
    for member, r in paper.PAPER_DIFFER_REWARDS.items():
        rows.append({"figure": "4", "scenario": "differ", "term": None, "member": member,
                     "quantity": "subpolicy_reward", "value": r})
    for term, counts in paper.PAPER_FIGURE4_COUNTS.items():
        shares = paper.selection_ratios(counts)
        for member, n in counts.items():
            rows.append({"figure": "4", "scenario": "differ", "term": term, "member": member, "quantity": "env_steps",
                         "value": float(n)})
            rows.append({"figure": "4", "scenario": "differ", "term": term, "member": member, "quantity": "share",
                         "value": paper.PAPER_FIGURE4_SHARES_PRINTED[term][member], "recomputed": shares[member]})
        rows.append({"figure": "4", "scenario": "differ", "term": term, "member": "", "quantity": "final_reward",
                     "value": paper.PAPER_FIGURE4_FINAL[term]})
    for member, share in paper.PAPER_FIGURE5_SHARES.items():
        rows.append({"figure": "5", "scenario": "similar", "term": 1, "member": member, "quantity": "share",
                     "value": share})
    for member, r in paper.PAPER_SIMILAR_REWARDS.items():
        rows.append({"figure": "6", "scenario": "similar", "term": None, "member": member,
                     "quantity": "subpolicy_reward", "value": r})
    for term, (mean, std, conf) in paper.PAPER_FIGURE6.items():
        row6 = paper.figure6_row(mean, std, list(paper.PAPER_SIMILAR_REWARDS.values()))
        rows.append({"figure": "6", "scenario": "similar", "term": term, "member": "", "quantity": "final_reward",
                     "value": mean})
        rows.append({"figure": "6", "scenario": "similar", "term": term, "member": "", "quantity": "std", "value": std})
        for which, printed in zip(("min", "avg", "max"), conf):
            rows.append({"figure": "6", "scenario": "similar", "term": term, "member": "",
                         "quantity": f"conf_{which}", "value": printed / 100, "recomputed": row6[f"conf_{which}"]})
    return table_frame("paper", rows)
