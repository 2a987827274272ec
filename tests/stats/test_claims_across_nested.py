"""Claims across tasks and member sets, nested (picker/stats/claims/across.py, :func:`across_tasks_sets_table`): a
config with T >= 2 tasks and ``scenarios.per_seed`` asks each scenario family's questions over the (task, member
set) pairs, member sets within a task; and its error rates under the null at T = 2, S = 2..3.

The claims frames are those of tests/stats/test_claims_across.py (a toy claim "the picker's return is above 100"):
every seed at 150 (supported), at 50 (not supported). One-look sign test at alpha = 0.05, 7 seeds: 7 of 7 beyond
has p = 1/128 = 0.0078, below alpha / 6 = 0.0083, so with N <= 6 pairs each supported pair is supported at the
Bonferroni level too (and 0 of 7 not supported there).

The error rates: each of the N = T x S pairs is a stratum at the null's boundary on the coverage suite's shapes,
pair (t, s) of sim i with shape ``SHAPES[(i + t S + s) % 10]`` (tests/stats/test_across_tasks.py's simulation, its
helpers reused: :func:`test_across_tasks.task_headline` gives each pair's headline as claims.csv carries it), the
nested verdicts computed by :func:`picker.stats.claims.across.nested`, the code the table comes from. Designs: one
look at n = 4, 8, 12 seeds; the default audit's looks 4-12 as the audit of tasks with member sets runs them (a
pair's claim decided at alpha kept open while agreeing seeds could take it to alpha / T, alpha / S or alpha / N:
picker/stats/audit.py); and, for the comparison, kept open to alpha / T or alpha / S only (the audit's rule before
the nested question: it never reaches alpha / N, so "on at least one pair" could not be supported). 2,000 sims a design; each error rate within 3
Monte Carlo standard errors of its bound, and "on at least one pair" also exactly, over every pattern of beyond /
not beyond at P(beyond) = 1/2. ``python tests/stats/test_claims_across_nested.py`` prints the table
(docs/claims-audit.md quotes it).
"""

from __future__ import annotations

import math
from functools import lru_cache
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from picker import layout
from picker.stats.claims import Bound
from picker.stats.claims.across import across_sets_table, across_tasks_sets_table, across_tasks_table, nested
from picker.stats.settings import COLUMNS
from picker.stats.tables import Settings
from test_across_tasks import ALPHA, DESIGNS, NAMES, POWER_THETA, SHAPES, bounds, mcse_ceiling, task_headline
from test_claims_across import AGAINST, SUPPORTED, claims_of, collection

FAMILIES = {"similar": ["similar-s0", "similar-s1", "similar-s2"]}
COLUMNS_NESTED = COLUMNS["claims_across_tasks_sets"]


def every_pair(kinds: dict[str, list[str]]) -> dict[tuple[str, str], str]:
    """(env, member set) -> verdict kind, of env -> the kinds of its sets s0, s1, ... (None: no runs)."""
    return {(env, f"similar-s{i}"): kind for env, row in kinds.items() for i, kind in enumerate(row) if kind}


def nested_table(kinds: dict[str, list[str]], envs: tuple[str, ...] = ("A", "B"), families: dict = FAMILIES,
                 unbuilt: dict | None = None) -> pd.DataFrame:
    frame = across_tasks_sets_table(claims_of(collection(every_pair(kinds))), Settings(), envs, families, unbuilt)
    assert list(frame.columns) == COLUMNS_NESTED
    return frame


def test_supported_on_every_pair_is_supported_at_every_level() -> None:
    frame = nested_table({"A": [SUPPORTED] * 3, "B": [SUPPORTED] * 3})
    assert len(frame) == 1
    r = frame.iloc[0]
    assert (r.scenario, r.n_tasks, r.n_task_sets, r.supported, r.absent, r.absent_tasks) == ("similar", 2, 6, 6, 0, 0)
    assert (r.every_task_set, r.at_least_one_task_set, r.supported_corrected) == ("supported", "supported", 6)
    assert r.every_set_tasks == 2 and r.every_set_tasks_bound == pytest.approx(2 * 0.05)
    assert r.false_supports_bound == pytest.approx(6 * 0.05)  # N alpha
    assert r.headline == ("T1 similar/paper: supported on 6 of 6 (task, member set) pairs; every member set "
                          "supported on 2 of 2 tasks")
    assert r.task_sets.startswith("A/similar-s0: supported; A/similar-s1: supported")
    assert r.per_task == ("A (3 member sets): every supported, at least one supported; "
                          "B (3 member sets): every supported, at least one supported")
    assert "on every (task, member set) pair: intersection-union" in r.method and "k of T tasks" in r.method
    assert "alpha / N = 0.008333" in r.assumes and "at most T alpha = 0.1 tasks" in r.assumes
    assert r.detail.startswith("N = 6 (task, member set) pair(s)") and "T = 2 tasks" in r.detail


def test_one_pair_not_supported() -> None:
    # B's s1: 0 of 7 beyond, not supported at alpha / 6: "on every pair" is not supported, "on at least one" is
    frame = nested_table({"A": [SUPPORTED] * 3, "B": [SUPPORTED, AGAINST, SUPPORTED]})
    r = frame.iloc[0]
    assert (r.supported, r.not_supported, r.supported_corrected) == (5, 1, 5)
    assert (r.every_task_set, r.at_least_one_task_set, r.every_set_tasks) == ("not supported", "supported", 1)
    assert "B/similar-s1: not supported" in r.task_sets
    assert "B (3 member sets): every not supported, at least one supported" in r.per_task
    assert r.headline.endswith("not supported on 1; every member set supported on 1 of 2 tasks")


def test_per_task_verdicts_are_the_across_set_ones() -> None:
    kinds = {"A": [SUPPORTED, SUPPORTED, AGAINST], "B": [SUPPORTED] * 3}
    claims = claims_of(collection(every_pair(kinds)))
    sets = across_sets_table(claims, Settings(), FAMILIES).set_index("env")
    r = across_tasks_sets_table(claims, Settings(), ("A", "B"), FAMILIES).iloc[0]
    for env in ("A", "B"):
        assert (f"{env} (3 member sets): every {sets.loc[env, 'every_set']}, at least one "
                f"{sets.loc[env, 'at_least_one_set']}") in r.per_task
    assert r.every_set_tasks == int((sets.every_set == "supported").sum()) == 1


def test_a_set_not_built_is_absent_and_named_and_so_is_a_task_without_any() -> None:
    unbuilt = {("B", "similar-s2"): "members not similar", **{("C", f"similar-s{i}"): "members not similar"
                                                             for i in range(3)}}
    frame = nested_table({"A": [SUPPORTED] * 3, "B": [SUPPORTED, SUPPORTED, None]}, ("A", "B", "C"),
                         unbuilt=unbuilt)
    r = frame.iloc[0]
    assert (r.n_tasks, r.n_task_sets, r.absent, r.absent_tasks) == (2, 5, 4, 1)
    assert "B/similar-s2: not built (members not similar)" in r.task_sets
    assert "C/similar-s0: not built (members not similar)" in r.task_sets
    assert (r.every_task_set, r.at_least_one_task_set, r.every_set_tasks) == ("supported", "supported", 2)
    assert r.per_task.endswith("C: absent (no similar set with a headline)")
    assert r.headline == ("T1 similar/paper: supported on 5 of 5 (task, member set) pairs; not built on 4 (the rule "
                          "could not split its members there); every member set supported on 2 of 2 tasks; absent "
                          "tasks: C")
    assert r.detail.endswith("T = 2 tasks with a headline on a similar set, of 3 configured; absent: C")


def test_one_env_or_no_member_sets_header_only_and_the_other_tables_unchanged() -> None:
    kinds = {"A": [SUPPORTED, AGAINST, SUPPORTED], "B": [SUPPORTED] * 3}
    claims = claims_of(collection(every_pair(kinds)))
    one = claims[claims.env == "A"]
    for frame in (across_tasks_sets_table(one, Settings(), ("A",), FAMILIES),  # one env only
                  across_tasks_sets_table(claims, Settings(), ("A", "B"), {})):  # per_seed off
        assert frame.empty and list(frame.columns) == COLUMNS_NESTED
    # per_seed off (families {}) or one env: claims_across_tasks exactly as without the nesting
    plain = across_tasks_table(claims, Settings(), ("A", "B"))
    assert across_tasks_table(claims, Settings(), ("A", "B"), None, {}).to_csv() == plain.to_csv()
    alone = across_tasks_table(one, Settings(), ("A",), None, FAMILIES)
    assert alone.empty and alone.to_csv() == across_tasks_table(one, Settings(), ("A",)).to_csv()
    # and only a config with both writes the nested table
    assert "claims_across_tasks_sets" in layout.stats_tables(2, True)
    assert "claims_across_tasks_sets" not in layout.stats_tables(2) + layout.stats_tables(1, True)


def test_with_both_the_set_rows_across_tasks_are_labelled_not_dropped() -> None:
    # each member set's row across tasks keeps its verdicts (the audit's "open at alpha / T across tasks" names it)
    # but says it pairs the tasks' sets by training seed only
    kinds = {"A": [SUPPORTED, AGAINST, SUPPORTED], "B": [SUPPORTED] * 3}
    claims = claims_of(collection(every_pair(kinds)))
    plain = across_tasks_table(claims, Settings(), ("A", "B"))
    labelled = across_tasks_table(claims, Settings(), ("A", "B"), None, FAMILIES)
    same = [c for c in plain.columns if c not in ("headline", "detail")]
    assert labelled[same].to_csv() == plain[same].to_csv() and len(labelled) == 3
    for (_, p), (_, r) in zip(plain.iterrows(), labelled.iterrows()):
        assert r.headline == (f"{p.headline}; member set {p.scenario} of each task, paired by training seed only: "
                              f"not one stratum (the similar family across tasks and sets: claims_across_tasks_sets)")
        assert r.detail.startswith(p.detail) and "makes no stratum" in r.detail


def test_the_board_shows_a_line_per_nested_row() -> None:
    from picker.report.across_tables import TASK_SET_VIEW, across_board_table
    from picker.report.data import StatsBundle

    frame = nested_table({"A": [SUPPORTED] * 3, "B": [SUPPORTED, AGAINST, SUPPORTED]})
    meta = {"confidence": 0.95}
    board = across_board_table(StatsBundle(Path("."), {"claims_across_tasks_sets": frame}, meta), meta, TASK_SET_VIEW)
    assert board.id == "board_tasks_sets" and len(board.rows) == 1
    line = board.rows[0]
    assert (line[0].text, line[0].link, line[1].text) == (frame.headline[0], "across_sets",
                                                          "6 (task, member set) pairs")
    assert [c.text for c in line[2:]] == ["not supported", "supported"]
    assert "Method: on every (task, member set) pair" in board.caption
    empty = StatsBundle(Path("."), {"claims_across_tasks_sets": frame.iloc[:0]}, meta)
    assert across_board_table(empty, meta, TASK_SET_VIEW) is None


def test_the_stats_stage_writes_the_nested_table_with_tasks_and_member_sets(tmp_path: Path, monkeypatch) -> None:
    # the stats fixture's results on two envs, each with two member sets (similar-s0, similar-s1) of 3 picker seeds
    import json

    import stats_fixtures
    from picker.stats import cli

    envs = (stats_fixtures.ENV, "HopperBulletEnv-v0")
    files = []
    for env in envs:
        monkeypatch.setattr(stats_fixtures, "ENV", env)
        for name in ("similar-s0", "similar-s1"):
            files += stats_fixtures.make_results(tmp_path, seeds=(0, 1, 2), scenario=name)
    path = tmp_path / "results/config.json"
    record = json.loads(path.read_text())
    record["config"].update(envs=list(envs), seeds=[0, 1])
    record["config"]["picker"]["seeds"] = [0, 1, 2]
    record["config"]["stats"]["bootstrap_reps"] = 10  # rliable's bootstrap is most of the stage's time; not tested here
    record["config"]["scenarios"] = {"per_seed": True, "similar": {"rule": "similar"}}
    path.write_text(json.dumps(record))
    assert cli.main(["--config", str(path), "--results", str(tmp_path / "results"), "--out", str(tmp_path / "stats"),
                     *sorted({str(f) for f in files})]) == 0
    nested_rows = pd.read_csv(tmp_path / "stats/claims_across_tasks_sets.csv")
    assert list(nested_rows.columns) == COLUMNS_NESTED and len(nested_rows)
    assert set(nested_rows.scenario) == {"similar"} and set(nested_rows.n_tasks) == {2}
    assert set(nested_rows.n_task_sets) == {4} and set(nested_rows.absent_tasks) == {0}
    tasks = pd.read_csv(tmp_path / "stats/claims_across_tasks.csv")
    assert len(tasks) and tasks.headline.str.contains("paired by training seed only: not one stratum").all()
    stats = json.loads((tmp_path / "stats/stats.json").read_text())
    assert "claims_across_tasks_sets" in stats["tables"]


# ---- error rates under the null: T = 2 tasks, S = 2..3 member sets a task, n = 4..12 seeds ----
TASKS_N = 2
SETS = (2, 3)
AUDIT = "looks 4-12, as the audit runs it (open to alpha/T, alpha/S or alpha/N)"
T_OR_S = "looks 4-12, open to alpha/T or alpha/S only"
#: design -> (its looks, the strata numbers a pair's decision at alpha is kept open for, given (T, S))
NESTED_DESIGNS = {"n=4": (DESIGNS["n=4"], lambda t, s: 1), "n=8": (DESIGNS["n=8"], lambda t, s: 1),
                  "n=12": (DESIGNS["n=12"], lambda t, s: 1), AUDIT: (DESIGNS["looks 4-12"], lambda t, s: (t, s, t * s)),
                  T_OR_S: (DESIGNS["looks 4-12"], lambda t, s: (t, s))}
SIMS, SEED = 2000, 47
#: pair headlines by (beyond pattern, looks, kept open for): shared by the simulation and the exact rates
MEMO: dict = {}
#: the shapes on which theta is exactly 1/2 (not ties, not discrete shares): the "not supported" rows' limit
CONTINUOUS = [name for name in NAMES if name not in ("ties", "discrete_shares")]


@lru_cache(maxsize=None)
def nested_error_table(sims: int = SIMS, seed: int = SEED) -> tuple[dict, ...]:
    """One row per (design, S) at T = 2: the rates of the nested verdicts under the nulls (every pair at the
    boundary; one pair at it and the others true; every pair at theta = 1/2 on a continuous shape) and a power
    (every pair's runs beyond with probability 0.9)."""
    rng = np.random.default_rng(seed)
    b = bounds()
    n_max = TASKS_N * max(SETS)
    draws = {name: SHAPES[name](rng, (sims, n_max, 12)) for name in NAMES}
    true_draws = (rng.random((sims, n_max, 12)) < POWER_THETA).astype(float)

    def shape(names: list[str], i: int, c: int) -> str:
        return names[(i + c) % len(names)]

    memo = MEMO
    rows = []
    for design, (looks, keep) in NESTED_DESIGNS.items():
        for s in SETS:
            t, n = TASKS_N, TASKS_N * s
            kept = keep(t, s)

            def pair(values: np.ndarray, name: str) -> object:
                return task_headline(values, Bound("above", low=b[name][0]), looks, memo, kept)

            def grouped(heads: list) -> object:
                return nested({task: heads[task * s:(task + 1) * s] for task in range(t)}, ALPHA)

            heads = [[pair(draws[shape(NAMES, i, c)][i, c], shape(NAMES, i, c)) for c in range(n)] for i in range(sims)]
            half = [grouped([pair(draws[shape(CONTINUOUS, i, c)][i, c], shape(CONTINUOUS, i, c)) for c in range(n)])
                    for i in range(sims)]
            true_pair = task_headline(np.ones(12), Bound("above", low=0.0), looks, tasks=kept)  # every run beyond
            power = [grouped([task_headline(true_draws[i, c], Bound("above", low=0.5), looks, memo, kept)
                              for c in range(n)]) for i in range(sims)]
            results = [grouped(h) for h in heads]
            one_false = [grouped([h[0]] + [true_pair] * (n - 1)) for h in heads]
            wrong = np.array([sum(head.verdict == "supported" for head in h) for h in heads], dtype=float)
            tasks_wrong = np.array([r.every_set_tasks for r in results], dtype=float)
            rows.append({
                "design": design, "T": t, "S": s, "N": n, "sims": sims,
                "every_supported": float(np.mean([r.pairs.every == "supported" for r in results])),
                "any_supported": float(np.mean([r.pairs.any == "supported" for r in results])),
                "any_uncorrected": float(np.mean(wrong > 0)),
                "mean_wrong": float(wrong.mean()), "mean_wrong_se": float(wrong.std() / math.sqrt(sims)),
                "mean_tasks_wrong": float(tasks_wrong.mean()),
                "mean_tasks_wrong_se": float(tasks_wrong.std() / math.sqrt(sims)),
                "every_supported_one_false": float(np.mean([r.pairs.every == "supported" for r in one_false])),
                "every_not_supported_at_half": float(np.mean([r.pairs.every == "not supported" for r in half])),
                "any_not_supported_at_half": float(np.mean([r.pairs.any == "not supported" for r in half])),
                "any_supported_power": float(np.mean([r.pairs.any == "supported" for r in power])),
                "every_supported_power": float(np.mean([r.pairs.every == "supported" for r in power])),
            })
    return tuple(rows)


def format_nested_table(rows: tuple[dict, ...]) -> str:
    """The table as markdown, one line per (design, S)."""
    head = ("| per-pair design | T | S | every pair: supported | >= 1 pair: supported (alpha/N) | >= 1 uncorrected | "
            "mean wrong pairs (<= N alpha) | mean tasks wrongly 'every set' (<= T alpha) | every: supported, 1 pair "
            "false | every: not supported, theta -> 1/2 | >= 1: not supported, theta -> 1/2 | "
            f">= 1: supported, every pair true (P(beyond) = {POWER_THETA:g}) | every: supported, every pair true |")
    lines = [head, "|" + "---|" * 13]
    for r in rows:
        lines.append(f"| {r['design']} | {r['T']} | {r['S']} | {r['every_supported']:.4f} | {r['any_supported']:.4f} | "
                     f"{r['any_uncorrected']:.4f} | {r['mean_wrong']:.3f} ({r['N'] * ALPHA:.2f}) | "
                     f"{r['mean_tasks_wrong']:.3f} ({r['T'] * ALPHA:.2f}) | {r['every_supported_one_false']:.4f} | "
                     f"{r['every_not_supported_at_half']:.4f} | {r['any_not_supported_at_half']:.4f} | "
                     f"{r['any_supported_power']:.4f} | {r['every_supported_power']:.4f} |")
    sims = rows[0]["sims"] if rows else 0
    lines.append(f"\n{sims} seeded sims per design and S (shapes: {', '.join(NAMES)}; pair (t, s) of sim i has shape "
                 f"(i + t S + s) mod {len(NAMES)}; the theta -> 1/2 columns on the continuous shapes only, mod "
                 f"{len(CONTINUOUS)}); alpha = {ALPHA:.2f}; ceiling alpha + 3 MCSE = {mcse_ceiling(ALPHA, sims):.4f}. "
                 f"'{AUDIT}': a pair decided at alpha kept open while agreeing seeds could take it to alpha / T, "
                 f"alpha / S or alpha / N, as the audit of tasks with member sets runs it; '{T_OR_S}': not to "
                 f"alpha / N, for the comparison. The last two columns are powers, not errors.")
    return "\n".join(lines)


@lru_cache(maxsize=None)
def exact_any_supported(design: str, s: int) -> float:
    """P("on at least one pair: supported") exactly, every pair's runs independent with P(beyond) = 1/2 (a continuous
    shape at its median): each pair supported at alpha / N with probability p, summed over the 2^12 patterns of
    beyond / not beyond, so 1 - (1 - p)^N over the N independent pairs."""
    looks, keep = NESTED_DESIGNS[design]
    n = TASKS_N * s
    p = 0.0
    for code in range(2 ** looks[-1]):
        values = np.array([(code >> j) & 1 for j in range(looks[-1])], dtype=float)
        head = task_headline(values, Bound("above", low=0.5), looks, MEMO, keep(TASKS_N, s))
        p += (head.at(ALPHA / n) == "supported") * 2.0 ** -looks[-1]
    return 1 - (1 - p) ** n


CASES = [(design, s) for design in NESTED_DESIGNS for s in SETS]


def _row(design: str, s: int) -> dict:
    return next(r for r in nested_error_table() if r["design"] == design and r["S"] == s)


@pytest.mark.parametrize("design,s", CASES)
def test_nested_verdicts_hold_alpha(design: str, s: int) -> None:
    r = _row(design, s)
    ceiling = mcse_ceiling(ALPHA, r["sims"])
    where = f"{design}, T=2, S={s}"
    assert r["every_supported"] <= ceiling, f"{where}: 'on every pair' supported {r['every_supported']:.4f}"
    assert r["any_supported"] <= ceiling, f"{where}: 'on at least one pair' supported {r['any_supported']:.4f}"
    assert r["mean_wrong"] <= r["N"] * ALPHA + 3 * r["mean_wrong_se"], f"{where}: {r['mean_wrong']:.4f} wrong pairs"
    assert r["mean_tasks_wrong"] <= r["T"] * ALPHA + 3 * r["mean_tasks_wrong_se"], (
        f"{where}: {r['mean_tasks_wrong']:.4f} tasks wrongly supported on every set")
    assert r["every_supported_one_false"] <= ceiling, (
        f"{where}: one false pair, every: {r['every_supported_one_false']:.4f}")
    assert r["every_not_supported_at_half"] <= ceiling, f"{where}: {r['every_not_supported_at_half']:.4f}"
    assert r["any_not_supported_at_half"] <= ceiling, f"{where}: {r['any_not_supported_at_half']:.4f}"


@pytest.mark.parametrize("design,s", CASES)
def test_at_least_one_pair_holds_alpha_exactly_at_one_half(design: str, s: int) -> None:
    assert exact_any_supported(design, s) <= ALPHA, f"{design}, S={s}: {exact_any_supported(design, s):.4f}"


def test_at_least_one_pair_needs_the_correction_and_a_true_claim_is_found() -> None:
    # "some pair supported at alpha", uncorrected, errs more than alpha over the audit's looks; the audit keeps a
    # pair open to alpha / N, so a true claim is found on at least one pair; "on every pair" (each at alpha) is found
    # in ~half the sims
    for s in SETS:
        audit, t_or_s = _row(AUDIT, s), _row(T_OR_S, s)
        assert audit["any_uncorrected"] > mcse_ceiling(ALPHA, audit["sims"])
        assert audit["any_supported_power"] > 0.5
        assert audit["every_supported_power"] > 0.4
        # kept open to alpha / T or alpha / S only, a pair stops short of what "on at least one pair" needs, so a
        # true claim is (almost) never found there: why the audit pursues alpha / N too
        assert t_or_s["any_supported_power"] < 0.05


if __name__ == "__main__":
    print(format_nested_table(nested_error_table()))
    print("\nExact P('on at least one pair: supported'), every pair at P(beyond) = 1/2: " + "; ".join(
        f"{design}, S={s}: {exact_any_supported(design, s):.4f}" for design, s in CASES))
