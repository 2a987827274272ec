"""Small, deterministic statistics tables in the layout of ``results/stats/`` (no training).

The numbers are made up but shaped like real ones (returns near the paper's ~1000, shares that
sum to one, intervals around their estimates), so the report can be rendered and checked
against them. ``write_fixture`` lays out a whole project root: ``results/stats/*.csv``,
``results/stats/stats.json``, ``results/config.json``, the scenario records stats.json lists
(``results/{env}/scenarios/*.json``), ``benchmarks/<rule>/*.tsv`` and ``logs/<rule>/*.log``.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from picker import layout
from picker.config import Config
from picker.stats.intervals import BETTING, CLOPPER_PEARSON, NO_MEAN, SIGN, T, WELCH, Method

ENV = "AntBulletEnv-v0"
MEMBERS = ("ppo", "trpo", "sac")
ALGOS = ("ppo", "trpo", "sac")
ARCHS = ("mlp", "leaky")
SCENARIOS = ("similar", "differ")

#: imports.csv rows for ``make_tables(imports=IMPORTS)``, as the stats stage writes them from external summaries:
#: zoo-sac within its tolerance (2410 vs 2500 +- 150), old-ppo outside (1800.4 vs 2600 +- 200), plain-td3 unchecked.
IMPORTS_COLUMNS = layout.TABLES["imports"].columns
IMPORTS = (
    dict(env=ENV, name="old-ppo", algo="ppo", source="/models/old_ppo/ppo-AntBulletEnv-v0.zip",
         source_sha256="ab" * 32, sb3_version="1.8.0", measured_mean=1800.4, measured_std=95.5, episodes=10,
         expected_return=2600.0, tolerance=200.0, within_tolerance=False),
    dict(env=ENV, name="plain-td3", algo="td3", source="/models/td3.zip", source_sha256="cd" * 32,
         sb3_version="2.3.2", measured_mean=1500.0, measured_std=40.0, episodes=10, expected_return=None,
         tolerance=None, within_tolerance=None),
    dict(env=ENV, name="zoo-sac", algo="sac", source="/zoo/sac/AntBulletEnv-v0_1", source_sha256="ef" * 32,
         sb3_version="2.3.2", measured_mean=2410.0, measured_std=120.75, episodes=10, expected_return=2500.0,
         tolerance=150.0, within_tolerance=True),
)


#: the random-actions baseline's final return at seed 0 (seed s: + 20 s)
RANDOM_ACTIONS = 120.0
#: the checkpoints each scenario record of the fixture chooses, (algo, arch, step), all of seed 0; each member's mean
#: is that checkpoint's evaluation (evaluations.csv), as the scenarios stage takes it
CHOSEN = {"differ": (("ppo", "mlp", 20000), ("trpo", "leaky", 10000), ("sac", "mlp", 5000)),
          "similar": (("ppo", "leaky", 15000), ("trpo", "mlp", 15000), ("sac", "leaky", 20000))}


def scenario_record(name: str, evaluations: pd.DataFrame) -> dict[str, Any]:
    """results/{env}/scenarios/{name}.json as the scenarios stage writes it (the fields the report reads, and the
    rule's), its members' means the fixture's seed-0 evaluations of :data:`CHOSEN`."""
    members = []
    for algo, arch, step in CHOSEN[name]:
        row = evaluations[(evaluations["algo"] == algo) & (evaluations["arch"] == arch) & (evaluations["seed"] == 0)
                          & (evaluations["step"] == step)].iloc[0]
        members.append({"name": algo, "source": "trained", "algo": algo, "arch": arch, "seed": 0, "step": step,
                        "mean": float(row["mean"]), "std": float(row["std"])})
    target = members[0]["mean"] if name == "differ" else float(np.mean([m["mean"] for m in members]))
    return {"name": name, "rule": name, "target": target, "fractions": [0.5, 0.275] if name == "differ" else None,
            "members": [dict(m, target=target) for m in members]}


#: the claims of the fixture, as claims.csv words them (the texts need not be the paper's)
CLAIM_TEXT = {"C1": "Picker reward within +-20% of its sub-policies", "C2": "k=1 picks nearly evenly",
              "C3": "k=6 picks the best sub-policy > 90% when they differ",
              "C4": "k in 3..9 beats the best sub-policy when similar", "C5": "k too long hurts"}
#: C2's bound with three members: the largest share at most 1/3 + 0.2
EVEN = 1 / 3 + 0.2


def claims_row(cid: str, scenario: str, level: str, quantity: str, measurement: float, lo: float, hi: float, n: int,
               verdict: str, headline: bool = False, role: str = "claim", part: str = "",
               methods: tuple[Method, ...] = (), bound: tuple[str, float, float] = ("", np.nan, np.nan),
               n_needed: float = np.nan, needed: str = "", question: str = "", mean: float = np.nan) -> dict[str, Any]:
    """One claims.csv row, with the method columns worded as the stats stage words them."""
    kind, low, high = bound
    return dict(claim_id=cid, claim=CLAIM_TEXT[cid], scenario=scenario, variant="paper", measurement=measurement,
                ci_low=lo, ci_high=hi, verdict=verdict, detail=f"{cid} measured {quantity} {level}", env=ENV,
                level=level, quantity=quantity, n=n, unit="seeds" if level == "across runs" else "episodes",
                headline=headline, n_needed=n_needed, needed=needed, role=role, part=part,
                method="; ".join(m.name for m in methods), assumes="; ".join(f"{m.name}: {m.assumes}" for m in methods),
                bound_kind=kind, bound_low=low, bound_high=high, question=question or CLAIM_TEXT[cid],
                mean=measurement if np.isnan(mean) else mean)


def make_claims() -> pd.DataFrame:
    """claims.csv: a headline row per claim (its typical-run row: the sign test on the fraction of runs beyond the
    bound), C1 and C4 with a row per part, every claim with its mean row (shares: betting; returns: no interval).

    12 seeds across runs; C5 within run has 5 episodes."""
    within = ("within", 0.8, 1.2)
    above0 = ("above", 0.0, np.nan)
    most = ("above", 0.5, np.nan)  # typical run: most runs beyond the bound
    across, inside = "across runs", "within run"
    typical = "final return, typical run"
    no_mean = "no valid interval for the mean at n = 12 (returns are unbounded); the typical-run row decides"
    q1, q4 = "most runs within +-20% of the sub-policies' average reward, at every term", "most runs beat ppo-mlp"
    return pd.DataFrame([
        claims_row("C1", "similar", across, typical, 11 / 12, 0.61, 0.99, 12, "supported", True, role="typical",
                   part="k6", methods=(SIGN,), bound=most, question=q1, mean=1.03),
        claims_row("C1", "similar", across, typical, 1.0, 0.78, 1.0, 12, "supported", role="part", part="k1",
                   methods=(SIGN,), bound=most, question=q1, mean=1.01),
        claims_row("C1", "similar", across, typical, 11 / 12, 0.61, 0.99, 12, "supported", role="part", part="k6",
                   methods=(SIGN,), bound=most, question=q1, mean=1.03),
        claims_row("C1", "similar", across, "final return", 1.03, np.nan, np.nan, 12, "inconclusive", part="k6",
                   methods=(NO_MEAN,), bound=within, needed=no_mean),
        claims_row("C1", "similar", inside, typical, 0.95, 0.88, 0.99, 60, "supported", role="typical", part="k6",
                   methods=(SIGN,), bound=most, question=q1, mean=1.03),
        claims_row("C2", "differ", across, "greedy share", 0.36, 0.30, 0.45, 12, "supported", part="k1",
                   methods=(BETTING,), bound=("below", np.nan, EVEN)),
        claims_row("C2", "differ", across, "greedy share, typical run", 11 / 12, 0.615, 0.998, 12, "supported", True,
                   role="typical", part="k1", methods=(SIGN,), bound=most, mean=0.36,
                   question="most runs pick their most-picked member at most 53% of the time at term 1"),
        claims_row("C2", "differ", inside, "training share", 0.36, np.nan, np.nan, 0, "inconclusive",
                   needed="no honest within-run interval from training counts"),
        claims_row("C3", "differ", across, "greedy share", 0.92, 0.85, 0.97, 12, "inconclusive", part="k6",
                   methods=(BETTING,), bound=("above", 0.9, np.nan), n_needed=40.0,
                   needed="40 seeds would decide it (supported) at the observed spread"),
        claims_row("C3", "differ", across, "greedy share, typical run", 0.75, 0.428, 0.945, 12, "inconclusive", True,
                   role="typical", part="k6", methods=(SIGN,), bound=most, n_needed=16.0, mean=0.92,
                   needed="+4 agreeing seeds (beyond the bound) would decide it: supported at 16",
                   question="most runs pick ppo more than 90% of the time at term 6"),
        claims_row("C4", "similar", across, typical, 0.5, 0.2, 0.8, 12, "inconclusive", True, role="typical",
                   part="k3", methods=(SIGN,), bound=most, question=q4, mean=12.0,
                   needed="the seeds so far split (k3: 50% of 12 beyond): no affordable number of agreeing seeds "
                          "decides it"),
        claims_row("C4", "similar", across, typical, 0.5, 0.2, 0.8, 12, "inconclusive", role="part",
                   part="k3", methods=(SIGN,), bound=most, question=q4, mean=12.0),
        claims_row("C4", "similar", across, typical, 0.75, 0.43, 0.94, 12, "inconclusive", role="part",
                   part="k6", methods=(SIGN,), bound=most, n_needed=16.0, question=q4, mean=30.0,
                   needed="+4 agreeing seeds (beyond the bound) would decide it: supported at 16"),
        claims_row("C4", "similar", across, "final return", 12.0, np.nan, np.nan, 12, "inconclusive", part="k3",
                   methods=(NO_MEAN,), bound=above0, needed=no_mean),
        claims_row("C5", "similar", across, typical, 1 / 12, 0.004, 0.34, 12, "not supported", True, role="typical",
                   part="long - mid", methods=(SIGN,), bound=most, mean=5.0,
                   question="in most seeds the terms [12, 15] do worse than the terms [3, 6, 9]"),
        claims_row("C5", "similar", inside, typical, 0.4, 0.05, 0.85, 5, "inconclusive", role="typical",
                   part="long - mid", methods=(SIGN,), bound=most, mean=4.0,
                   needed="the episodes so far split (long - mid: 40% of 5 beyond): no affordable number of agreeing "
                          "episodes decides it"),
    ])


def make_claim_cost(claims: pd.DataFrame) -> pd.DataFrame:
    """claim_cost.csv: per headline claim, its configurations and what one more seed of them costs (75 s each:
    C3's +4 agreeing seeds over 2 configurations cost 4 * 150 s = 10 CPU-min)."""
    keys = ["claim_id", "env", "scenario", "variant"]
    head = claims[claims["headline"]][keys].drop_duplicates()
    configurations = {"C1": 6, "C2": 1, "C3": 2, "C4": 4, "C5": 5}
    return head.assign(configurations=[configurations[c] for c in head["claim_id"]],
                       seed_cost_seconds=[75.0 * configurations[c] for c in head["claim_id"]])


def _too_few(method: Method, n: int) -> str:
    """claims.csv's words for a method not valid at n seeds; empty where it is."""
    if method.valid_at(n):
        return ""
    return (f"inconclusive: {n} seeds is too few for a valid interval of this quantity ({method.name} is valid from "
            f"{method.valid_from}); needs >= {method.valid_from} seeds")


def make_claim_sequence() -> pd.DataFrame:
    """claim_sequence.csv: the across-runs claim and typical rows on the first n = 2..4 seeds.

    Five panels: C1 (t, invalid below 10 seeds: inconclusive throughout), C2 and its typical run, C3, and C5, whose
    interval at n = 2 is missing (drawn as a point without a bar)."""
    rows = []

    def add(cid: str, scenario: str, quantity: str, role: str, part: str, method: Method,
            bound: tuple[str, float, float], points: list[tuple[float, float, float, str]]) -> None:
        kind, low, high = bound
        for n, (measurement, lo, hi, verdict) in enumerate(points, start=2):
            rows.append(dict(claim_id=cid, env=ENV, scenario=scenario, variant="paper", level="across runs",
                             quantity=quantity, role=role, part=part, n_seeds=n,
                             seeds=" ".join(str(s) for s in range(n)), n=n, measurement=measurement, ci_low=lo,
                             ci_high=hi, verdict=verdict, method=method.name, bound_kind=kind, bound_low=low,
                             bound_high=high, needed=_too_few(method, n)))

    add("C1", "similar", "final return", "claim", "k6", T, ("within", 0.8, 1.2),
        [(1.05, 0.70, 1.40, "inconclusive"), (1.02, 0.85, 1.19, "inconclusive"), (1.03, 0.90, 1.15, "inconclusive")])
    add("C2", "differ", "greedy share", "claim", "k1", BETTING, ("below", np.nan, EVEN),
        [(0.35, 0.0, 1.0, "inconclusive"), (0.36, 0.05, 0.80, "inconclusive"), (0.36, 0.12, 0.52, "supported")])
    add("C2", "differ", "greedy share, typical run", "typical", "k1", CLOPPER_PEARSON, ("above", 0.5, np.nan),
        [(1.0, 0.158, 1.0, "inconclusive"), (1.0, 0.292, 1.0, "inconclusive"), (1.0, 0.398, 1.0, "inconclusive")])
    add("C3", "differ", "greedy share", "claim", "k6", BETTING, ("above", 0.9, np.nan),
        [(0.93, 0.0, 1.0, "inconclusive"), (0.92, 0.31, 1.0, "inconclusive"), (0.80, 0.55, 0.88, "not supported")])
    add("C5", "similar", "final return", "claim", "long - mid", WELCH, ("below", np.nan, 0.0),
        [(8.0, np.nan, np.nan, "inconclusive"), (6.0, -20.0, 32.0, "inconclusive"), (5.0, -9.0, 19.0, "inconclusive")])
    return pd.DataFrame(rows)


def _band(rng: np.random.Generator, centre: float, spread: float) -> tuple[float, float]:
    half = abs(rng.normal(spread, spread / 4)) + 1e-3
    return centre - half, centre + half


def make_tables(
    terms: tuple[int, ...] = (1, 6),
    variants: tuple[str, ...] = ("paper",),
    seeds: tuple[int, ...] = (0, 1),
    budget: str = "quick",
    seed: int = 0,
    imports: tuple[dict[str, Any], ...] = (),
) -> dict[str, pd.DataFrame]:
    """Every stats table as a DataFrame, keyed by file stem (``figure6`` -> figure6.csv).

    ``imports``: rows of imports.csv (e.g. :data:`IMPORTS`); by default header only (nothing imported).
    """
    rng = np.random.default_rng(seed)
    steps = [5000 * (i + 1) for i in range(4)]
    member_means = {"similar": {"ppo": 996.0, "trpo": 963.0, "sac": 983.0},
                    "differ": {"ppo": 2024.0, "trpo": 1000.0, "sac": 557.0}}

    episodes, evaluations, runs, curves = [], [], [], []
    for algo in ALGOS:
        for arch in ARCHS:
            label = f"{algo}-{arch}"
            for s in seeds:
                for i, step in enumerate(steps):
                    rets = rng.normal(200 * (i + 1), 30, size=3)
                    for e, r in enumerate(rets):
                        episodes.append(dict(source="trained", env=ENV, kind="subpolicy", scenario="", variant="",
                                             term="", member="", algo=algo, arch=arch, seed=s, phase="curve",
                                             step=step, eval_index=i, episode=e, **{"return": r}, length=1000))
                    evaluations.append(dict(source="trained", env=ENV, kind="subpolicy", scenario="", variant="",
                                            term="", member="", algo=algo, arch=arch, seed=s, phase="curve",
                                            step=step, eval_index=i, mean=rets.mean(), std=rets.std(), n_episodes=3))
                runs.append(dict(env=ENV, kind="subpolicy", label=label, scenario="", variant="", term="", algo=algo,
                                 arch=arch, member="", seed=s, final_mean=rng.normal(800, 50), final_std=40.0,
                                 final_episodes=5, last_curve_mean=rng.normal(800, 50), last_curve_std=45.0))
            for i, step in enumerate(steps):
                m = 200 * (i + 1) + rng.normal(0, 10)
                lo, hi = _band(rng, m, 40)
                curves.append(dict(env=ENV, kind="subpolicy", label=label, scenario="", variant="", term="",
                                   algo=algo, arch=arch, step=step, n_seeds=len(seeds), mean=m, ci_low=lo, ci_high=hi,
                                   mean_ma=m - 5, ci_low_ma=lo - 5, ci_high_ma=hi - 5))

    for s in seeds:  # the random-actions baseline: its level is the mean of these finals (RANDOM_ACTIONS + 20 * mean seed)
        runs.append(dict(env=ENV, kind="random_actions", label="random-actions", scenario="", variant="", term="",
                         algo="", arch="", member="", seed=s, final_mean=RANDOM_ACTIONS + 20.0 * s, final_std=30.0,
                         final_episodes=5, last_curve_mean=np.nan, last_curve_std=np.nan))

    selection_summary, selections, figure6 = [], [], []
    aggregates, improvement, profiles, efficiency, tests = [], [], [], [], []
    for scen in SCENARIOS:
        means = member_means[scen]
        tmin, tavg, tmax = min(means.values()), float(np.mean(list(means.values()))), max(means.values())
        for member, mu in means.items():
            for s in seeds:
                runs.append(dict(env=ENV, kind="member", label=f"{scen}/member-{member}", scenario=scen, variant="",
                                 term="", algo=member, arch="mlp", member=member, seed=s,
                                 final_mean=mu + rng.normal(0, 10), final_std=60.0, final_episodes=5,
                                 last_curve_mean=np.nan, last_curve_std=np.nan))
        for variant in variants:
            for k in terms:
                label = f"{scen}/{variant}/k{k}"
                base = tmax * (1.0 + 0.02 * np.log(k)) if scen == "similar" else tmax * 0.98
                for i, step in enumerate(steps):
                    m = base * (0.8 + 0.05 * i) + rng.normal(0, 10)
                    lo, hi = _band(rng, m, 60)
                    curves.append(dict(env=ENV, kind="picker", label=label, scenario=scen, variant=variant, term=k,
                                       algo="", arch="", step=step, n_seeds=len(seeds), mean=m, ci_low=lo, ci_high=hi,
                                       mean_ma=m - 3, ci_low_ma=lo - 3, ci_high_ma=hi - 3))
                    lo, hi = _band(rng, m / tmax, 0.05)
                    efficiency.append(dict(env=ENV, scenario=scen, label=label, variant=variant, term=k, step=step,
                                           iqm=m / tmax, ci_low=lo, ci_high=hi))
                best = 0.34 if k == 1 else (0.92 if scen == "differ" else 0.5)
                raw = np.array([best, (1 - best) * 0.4, (1 - best) * 0.6])
                for phase in ("train", "final"):
                    total = 20000 if phase == "train" else 5000
                    for member, share in zip(MEMBERS, raw):
                        lo, hi = _band(rng, share, 0.04)
                        selection_summary.append(dict(env=ENV, scenario=scen, variant=variant, term=k, phase=phase,
                                                      member=member, env_steps_mean=share * total, share_mean=share,
                                                      share_ci_low=max(0.0, lo), share_ci_high=min(1.0, hi),
                                                      n_seeds=len(seeds)))
                for s in seeds:
                    for step in steps:
                        jitter = rng.dirichlet(raw * 50)
                        for member, share in zip(MEMBERS, jitter):
                            selections.append(dict(env=ENV, scenario=scen, seed=s, variant=variant, term=k,
                                                   phase="train", step=step, member=member,
                                                   decisions=int(share * step / k), env_steps=int(share * step),
                                                   share=share))
                    runs.append(dict(env=ENV, kind="picker", label=label, scenario=scen, variant=variant, term=k,
                                     algo="", arch="", member="", seed=s, final_mean=base + rng.normal(0, 20),
                                     final_std=80.0, final_episodes=5, last_curve_mean=base, last_curve_std=90.0))
                fr, sd = base + rng.normal(0, 10), 80.0 + 10 * k
                t_lo, t_hi = _band(rng, fr, 50)
                b_lo, b_hi = _band(rng, fr, 40)
                figure6.append(dict(env=ENV, scenario=scen, variant=variant, term=k, final_reward=fr, std=sd,
                                    threshold_min=tmin, threshold_avg=tavg, threshold_max=tmax,
                                    conf_min=0.6, conf_avg=0.55, conf_max=0.5, mean=fr, t_ci_low=t_lo, t_ci_high=t_hi,
                                    p_mean_gt_min=0.9, p_mean_gt_avg=0.8, p_mean_gt_max=0.6,
                                    seed_boot_low=b_lo, seed_boot_high=b_hi, n_episodes=5 * len(seeds),
                                    n_seeds=len(seeds)))
                for metric, est in [("iqm", 1.01), ("median", 1.0), ("mean", 0.99), ("optimality_gap", 0.05)]:
                    lo, hi = _band(rng, est, 0.03)
                    aggregates.append(dict(env=ENV, scenario=scen, label=label, kind="picker", variant=variant,
                                           term=k, metric=metric, estimate=est + rng.normal(0, 0.01), ci_low=lo,
                                           ci_high=hi, n_runs=len(seeds), normalization="best_member"))
                p = float(rng.uniform(0.3, 0.8))
                lo, hi = _band(rng, p, 0.1)
                improvement.append(dict(env=ENV, scenario=scen, label=label, variant=variant, term=k,
                                        baseline=f"{scen}/member-ppo", probability=p, ci_low=lo, ci_high=hi))
                for tau in np.linspace(0.5, 1.5, 5):
                    frac = float(np.clip(1.5 - tau, 0, 1))
                    profiles.append(dict(env=ENV, scenario=scen, label=label, tau=tau, fraction=frac,
                                         ci_low=max(0.0, frac - 0.1), ci_high=min(1.0, frac + 0.1)))
                tests.append(dict(env=ENV, scenario=scen, label=label, variant=variant, term=k,
                                  baseline=f"{scen}/member-ppo", test="welch_t", statistic=float(rng.normal(0, 1)),
                                  p_value=0.2, p_holm=0.4, effect=fr - tmax, effect_size=0.3,
                                  effect_ci_low=t_lo - tmax, effect_ci_high=t_hi - tmax, n_a=len(seeds),
                                  n_b=len(seeds)))
        for member, mu in means.items():
            aggregates.append(dict(env=ENV, scenario=scen, label=f"{scen}/member-{member}", kind="member",
                                   variant="", term="", metric="iqm", estimate=mu / tmax, ci_low=mu / tmax - 0.02,
                                   ci_high=mu / tmax + 0.02, n_runs=len(seeds), normalization="best_member"))

    claims = make_claims()
    claim_cost = make_claim_cost(claims)
    claims["configurations"] = claims["claim_id"].map(dict(zip(claim_cost["claim_id"], claim_cost["configurations"])))
    paper = []
    for member, reward in [("ppo", 2024), ("trpo", 1000), ("sac", 557)]:
        paper.append(dict(figure="4", scenario="differ", term=np.nan, member=member, quantity="subpolicy_reward",
                          value=reward))
    for member, env_steps, share in [("ppo", 223000, 0.45), ("trpo", 60000, 0.12), ("sac", 210641, 0.43)]:
        paper += [dict(figure="4", scenario="differ", term=1, member=member, quantity="env_steps", value=env_steps),
                  dict(figure="4", scenario="differ", term=1, member=member, quantity="share", value=share)]
    for member, env_steps, share in [("ppo", 480000, 0.96), ("trpo", 15000, 0.03), ("sac", 4257, 0.01)]:
        paper += [dict(figure="4", scenario="differ", term=6, member=member, quantity="env_steps", value=env_steps),
                  dict(figure="4", scenario="differ", term=6, member=member, quantity="share", value=share)]
    paper += [dict(figure="4", scenario="differ", term=1, member="", quantity="final_reward", value=2006),
              dict(figure="4", scenario="differ", term=6, member="", quantity="final_reward", value=2031)]
    for member, share in [("ppo", 0.39), ("trpo", 0.25), ("sac", 0.35)]:
        paper.append(dict(figure="5", scenario="similar", term=1, member=member, quantity="share", value=share))
    for member, reward in [("ppo", 996), ("trpo", 963), ("sac", 983)]:
        paper.append(dict(figure="6", scenario="similar", term=np.nan, member=member, quantity="subpolicy_reward",
                          value=reward))
    for k, fr, sd, cmin, cavg, cmax in [(1, 962.8, 82.1, .50, .41, .34), (3, 1024.3, 164.8, .64, .60, .57),
                                        (6, 1026.0, 151.9, .66, .62, .58), (9, 1016.2, 148.6, .64, .59, .55),
                                        (12, 923.4, 67.8, .28, .20, .14), (15, 1015.5, 147.5, .64, .59, .55)]:
        for q, v in [("final_reward", fr), ("std", sd), ("conf_min", cmin), ("conf_avg", cavg), ("conf_max", cmax)]:
            paper.append(dict(figure="6", scenario="similar", term=k, member="", quantity=q, value=v))

    return {
        "episodes": pd.DataFrame(episodes), "evaluations": pd.DataFrame(evaluations), "runs": pd.DataFrame(runs),
        "curves": pd.DataFrame(curves), "selection_summary": pd.DataFrame(selection_summary),
        "selections": pd.DataFrame(selections), "figure6": pd.DataFrame(figure6),
        "aggregates": pd.DataFrame(aggregates), "improvement": pd.DataFrame(improvement),
        "profiles": pd.DataFrame(profiles), "efficiency": pd.DataFrame(efficiency), "tests": pd.DataFrame(tests),
        "claims": claims, "claim_cost": claim_cost, "claim_sequence": make_claim_sequence(), "paper": pd.DataFrame(paper),
        "imports": pd.DataFrame(list(imports), columns=list(IMPORTS_COLUMNS)),
        "condition_match": pd.DataFrame([dict(env=ENV, scenario="similar", kind="oracle", label="similar/oracle",
                                              variant="", term=None, mean=1.0, ci_low=1.0, ci_high=1.0, n_seeds=2,
                                              n_episodes=20)]),
        "picker_cost": pd.DataFrame([dict(env=ENV, term=k, n_runs=len(seeds) * len(variants), train_seconds=120.0 / k,
                                          curve_eval_seconds=40.0, final_eval_seconds=10.0,
                                          curve_eval_share=40.0 / (120.0 / k + 50.0)) for k in terms]),
        **traced_tables(terms, variants, seeds, rng),
    }


def traced_tables(terms: tuple[int, ...], variants: tuple[str, ...], seeds: tuple[int, ...],
                  rng: np.random.Generator) -> dict[str, pd.DataFrame]:
    """timeline.csv and timeline_q.csv as the stats stage computes them (picker.stats.tables) from traced pickers:
    two 1,000-step episodes per run, the first member for 40 decisions, then a hand-over to the second; on
    "similar" the env reports a condition (0 for the first 500 steps, then 1), as a switching env does, and an
    oracle plays the condition's member."""
    from picker.stats.ingest import Run
    from picker.stats.tables import timeline_q_table, timeline_table

    runs = []
    for scenario in ("similar", "differ"):
        for variant in variants:
            for k in terms:
                for seed in seeds:
                    decisions = -(-1000 // k)
                    chosen = np.where(np.arange(decisions) < 40, 0, 1 + (np.arange(decisions) % 7 == 0))
                    member = np.repeat(chosen, k)[:1000]
                    q = rng.normal(size=(decisions, 3)) + np.eye(3)[chosen] * 3
                    trace = {"members": np.array(["ppo", "trpo", "sac"]),
                             "step_episode": np.repeat([0, 1], 1000), "step_member": np.tile(member, 2),
                             "step_reward": np.ones(2000),
                             "step_condition": np.tile(np.arange(1000) >= 500, 2).astype(int) if scenario == "similar"
                             else np.full(2000, -1),
                             "step_decision": np.tile(np.arange(1000) % k == 0, 2),
                             "decision_episode": np.repeat([0, 1], decisions),
                             "decision_step": np.tile(np.arange(decisions) * k, 2), "decision_q": np.vstack([q, q])}
                    runs.append(Run("pipeline", ENV, "picker", f"{scenario}/{variant}/k{k}", scenario=scenario,
                                    variant=variant, term=k, seed=seed, trace=trace))
    # the oracle of the conditioned scenario: the member of the current condition at every step, no Q-values
    condition = np.tile(np.arange(1000) >= 500, 2).astype(int)
    oracle = {"members": np.array(["ppo", "trpo"]), "step_episode": np.repeat([0, 1], 1000), "step_member": condition,
              "step_reward": np.ones(2000), "step_condition": condition, "step_decision": np.ones(2000, bool),
              "decision_episode": np.repeat([0, 1], 1000), "decision_step": np.tile(np.arange(1000), 2),
              "decision_q": np.full((2000, 2), np.nan)}
    runs.append(Run("pipeline", ENV, "oracle", "similar/oracle", scenario="similar", seed=seeds[0], trace=oracle))
    return {"timeline": timeline_table(runs), "timeline_q": timeline_q_table(runs)}


def make_config(budget: str, terms: tuple[int, ...], variants: tuple[str, ...], seeds: tuple[int, ...]) -> dict[str, Any]:
    """A resolved config in the shape of config/config.yaml."""
    return {
        "envs": [ENV], "budget": budget, "seeds": list(seeds), "threads": 1,
        "subpolicies": {"algos": list(ALGOS), "archs": list(ARCHS), "preset": "paper"},
        "evaluation": {"episodes": 3, "final_episodes": 5, "seed": 1000000, "final_seed": 2000000},
        "scenarios": {"similar": {"rule": "similar"}, "differ": {"rule": "differ", "fractions": [0.5, 0.275]}},
        "picker": {"terms": list(terms), "variants": {v: {"update": v, "observe": "current"} for v in variants}},
        "stats": {"confidence": 0.95, "bootstrap_reps": 200, "seed": 12345, "moving_average": 5},
    }


def write_fixture(
    root: Path,
    terms: tuple[int, ...] = (1, 6),
    variants: tuple[str, ...] = ("paper",),
    seeds: tuple[int, ...] = (0, 1),
    budget: str = "quick",
    imports: tuple[dict[str, Any], ...] = (),
    headlines: int = 5,
) -> dict[str, Any]:
    """Write stats tables, stats.json, config.json, benchmark TSVs and the jobs' logs under ``root``; return paths
    and tables.

    ``headlines``: 5 (one per claim), or up to 8 (the default run's count: C1, C2 and C5 also on the other
    scenario, copies of their rows)."""
    root = Path(root)
    stats_dir = root / "results" / "stats"
    stats_dir.mkdir(parents=True, exist_ok=True)
    tables = make_tables(terms, variants, seeds, budget, imports=imports)
    if headlines > 5:
        claims, cost = tables["claims"], tables["claim_cost"]
        other = {"similar": "differ", "differ": "similar"}
        extra = [cid for cid in ("C1", "C2", "C5")][:headlines - 5]
        copies = claims[claims["claim_id"].isin(extra)].assign(scenario=lambda f: f["scenario"].map(other))
        tables["claims"] = pd.concat([claims, copies], ignore_index=True).sort_values(
            ["claim_id", "scenario"], kind="stable", ignore_index=True)
        tables["claim_cost"] = pd.concat([cost, cost[cost["claim_id"].isin(extra)].assign(
            scenario=lambda f: f["scenario"].map(other))], ignore_index=True)
    for name, frame in tables.items():
        # every registered column (picker/layout.py), as the stats stage writes them; those a fixture leaves out are empty
        frame = frame.reindex(columns=list(frame.columns) + [c for c in layout.TABLES[name].columns if c not in frame.columns])
        frame.to_csv(stats_dir / f"{name}.csv", index=False)
    config = make_config(budget, terms, variants, seeds)
    records = []  # the scenario records the stats stage read, listed in stats.json's files as it lists them
    for name in SCENARIOS:
        record = root / layout.SCENARIO_JSON.format(env=ENV, scenario=name)
        record.parent.mkdir(parents=True, exist_ok=True)
        record.write_text(json.dumps(scenario_record(name, tables["evaluations"])))
        records.append(record)
    meta = {"seeds": list(seeds), "confidence": 0.95, "bootstrap_reps": 200, "stats_seed": 12345,
            "moving_average": 5, "budget": budget, "files": [str(r.relative_to(root)) for r in records]}
    stats_json = stats_dir / "stats.json"
    stats_json.write_text(json.dumps({"metadata": meta,
                                      "tables": {k: json.loads(v.to_json(orient="records")) for k, v in tables.items()
                                                 if k != "episodes"}}))
    config_json = root / "results" / "config.json"
    config_json.write_text(json.dumps({"config": config, "sha256": "0" * 64,
                                       "resolved": Config.from_dict(config).resolved(),
                                       "versions": {"stable-baselines3": "2.9.0", "rliable": "1.2.0"}}))
    header = "s\th:m:s\tmax_rss\tmax_vms\tmax_uss\tmax_pss\tio_in\tio_out\tmean_load\tcpu_time\n"
    benches = []
    for rule, name, s, cpu in [("subpolicies", "AntBulletEnv-v0/ppo-mlp/seed0", 120.5, 118.0),
                               ("subpolicies", "AntBulletEnv-v0/sac-mlp/seed0", 600.0, 590.0),
                               ("pickers", "AntBulletEnv-v0/similar/paper/k1/seed0", 60.0, 58.5),
                               ("stats", "stats", 10.0, 9.0)]:
        path = root / "benchmarks" / rule / f"{name}.tsv"
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(header + f"{s}\t0:00:{int(s) % 60:02d}\t100.0\t200.0\t90.0\t95.0\t1.0\t2.0\t50.0\t{cpu}\n")
        benches.append(path)
    # each job's log beside its benchmark (picker/layout.benchmark_log), ending with its own CPU line
    # (picker/jobcpu.py): user + system 119.5, 640.0 and 9.8 CPU-s beyond their benchmarks' samples; the picker
    # job's log is an older run's, without the line, so its benchmark's cpu_time stands in
    logs = []
    for rule, name, own, startup in [("subpolicies", "AntBulletEnv-v0/ppo-mlp/seed0", (117.0, 2.5), (1.75, 0.25)),
                                     ("subpolicies", "AntBulletEnv-v0/sac-mlp/seed0", (630.0, 10.0), (2.0, 0.5)),
                                     ("pickers", "AntBulletEnv-v0/similar/paper/k1/seed0", None, None),
                                     ("stats", "stats", (9.0, 0.8), (1.25, 0.25))]:
        path = root / "logs" / rule / f"{name}.log"
        path.parent.mkdir(parents=True, exist_ok=True)
        line = ("" if own is None else f"picker cpu: command={rule} user_s={own[0]:.3f} system_s={own[1]:.3f} "
                f"wall_s=1.000 startup_user_s={startup[0]:.3f} startup_system_s={startup[1]:.3f}\n")
        path.write_text(f"{rule}: working\n{line}")
        logs.append(path)
    return {"root": root, "stats_dir": stats_dir, "stats_json": stats_json, "config_json": config_json,
            "benchmarks": benches, "logs": logs, "tables": tables, "config": config, "scenario_records": records}


def write_videos(root: Path) -> list[Path]:
    """What the videos stage writes for one picker and one oracle (python -m picker watch): a 3-frame mp4 each, its
    poster and its stills strip, at the layout's paths under ``root``."""
    import imageio.v2 as imageio
    from PIL import Image

    from picker import layout

    paths = [root / layout.PICKER_VIDEO.format(env=ENV, scenario="similar", variant="paper", term=1, seed=0),
             root / layout.ORACLE_VIDEO.format(env=ENV, scenario="similar", seed=0)]
    for i, path in enumerate(paths):
        path.parent.mkdir(parents=True, exist_ok=True)
        frames = [np.full((32, 48, 3), 40 * (i + j), np.uint8) for j in range(3)]
        with imageio.get_writer(path, fps=30, codec="libx264", macro_block_size=2, ffmpeg_log_level="error") as writer:
            for frame in frames:
                writer.append_data(frame)
        Image.fromarray(frames[1]).save(path.with_suffix(".poster.png"))
        Image.fromarray(np.concatenate(frames, axis=1)).save(path.with_suffix(".stills.png"))
    return paths
