"""Coverage of the variance split's ICC interval (picker/stats/variance.py, :func:`icc_interval`) on a wide family of
shapes, at the sizes variance_split.csv meets: S = 2..5 member sets, 4..12 picker seeds a set (equal, and unequal
as an audit's waves can leave them), true ICC 0, 0.2, 0.5 and 0.8, the 95% interval the stats stage writes.

Data: ``y_ij = sqrt(icc) a_i + sqrt(1 - icc) e_ij`` with ``a`` (a member set's effect) and ``e`` (a picker seed's
deviation) each of mean 0 and variance 1, so that the true ICC (the variance ratio the ANOVA estimates) is ``icc``.
Each shape (``SHAPES``) is put on one level at a time, the other normal: on the picker seeds (``e``) or on the member
sets (``a``). The shapes are the coverage suite's (tests/stats/test_coverage.py), standardised: minority collapses of
5-30% (most runs at one value, a few far off), bimodal, t with 3 df (t with 2 has no variance, so no ICC), a
lognormal tail (sigma 1.2), ties (three values), and normal returns rounded to a grid of one standard deviation.

The interval is computed for 2,000 seeded datasets a cell by the same formulas vectorised
(:func:`batch_interval`), checked equal to the module's :func:`variance_split` and :func:`icc_interval` on every
design and shape; a dataset with no within-set variance has no interval (the module gives NaN) and is left out of
its cell's coverage (at most a few percent, on ties at 4 seeds a set).

What it checks: on normal data the interval covers at least 95% - 3 MCSE in every cell (unequal sets too); on
every other shape, its worst cell is the coverage the module quotes (``ICC_INTERVAL_COVERAGE``, in the table's
``assumes`` and ``note``, docs/claims-audit.md), and a shape the module does not name as under-covering covers. A
cluster bootstrap (sets, then seeds within a set, resampled) was measured as the alternative and covers worse, on
normal data too (0.56 at 2 sets of 12 seeds, ICC 0.8), so the interval is kept, with its coverage said.
``python tests/stats/test_variance_coverage.py`` prints the table.
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np
import pandas as pd
import pytest
from scipy import stats as sps

from picker.stats.variance import ICC_INTERVAL_COVERAGE, icc_interval, variance_split, variance_split_table

from test_coverage import bimodal, collapse, heavy, long_tail, ties

CONFIDENCE = 0.95
REPS = 2000
ICCS = (0.0, 0.2, 0.5, 0.8)
#: seeds a set of each design: S = 2..5 sets of 4, 8 or 12 seeds, and two unequal designs
DESIGNS = tuple((n,) * s for s in (2, 3, 4, 5) for n in (4, 8, 12)) + ((4, 12), (4, 6, 8, 10, 12))
#: the level a shape is put on: the picker seeds within a set (e) or the member sets (a)
LEVELS = ("picker seeds", "member sets")


def _normal(rng: np.random.Generator, size: tuple[int, ...]) -> np.ndarray:
    return rng.normal(0.0, 1.0, size)


def _discretised(rng: np.random.Generator, size: tuple[int, ...]) -> np.ndarray:
    """Normal returns rounded to a grid of one standard deviation (38% of runs tied at 0)."""
    return np.round(rng.normal(0.0, 1.0, size))


#: shape name (as ICC_INTERVAL_COVERAGE names it) -> draw(rng, size)
SHAPES = {"normal": _normal, **{f"collapse {round(100 * r)}%": collapse(r)[0] for r in (0.05, 0.10, 0.20, 0.30)},
          "bimodal": bimodal, "t3": heavy, "lognormal tail": long_tail, "ties": ties, "discretised": _discretised}


@lru_cache(maxsize=None)
def moments(name: str) -> tuple[float, float]:
    """(mean, standard deviation) of a shape, from a million seeded draws."""
    x = SHAPES[name](np.random.default_rng(0), (1_000_000,))
    return float(x.mean()), float(x.std())


def standard(name: str, rng: np.random.Generator, size: tuple[int, ...]) -> np.ndarray:
    mean, sd = moments(name)
    return (SHAPES[name](rng, size) - mean) / sd


def simulate(name: str, level: str, sizes: tuple[int, ...], icc: float, reps: int,
             rng: np.random.Generator) -> np.ndarray:
    """(reps, N) returns, set i's seeds in the columns of its block of ``sizes[i]``."""
    effects = standard(name if level == "member sets" else "normal", rng, (reps, len(sizes)))
    errors = standard(name if level == "picker seeds" else "normal", rng, (reps, sum(sizes)))
    return math.sqrt(icc) * np.repeat(effects, sizes, axis=1) + math.sqrt(1 - icc) * errors


def batch_interval(y: np.ndarray, sizes: tuple[int, ...], confidence: float = CONFIDENCE) -> np.ndarray:
    """(reps, 2) :func:`icc_interval` of :func:`variance_split` of each row of ``y`` (reps, N), vectorised; NaN where
    there is no within-set variance."""
    a, total = len(sizes), sum(sizes)
    n = np.asarray(sizes, dtype=float)
    cuts = np.cumsum((0,) + sizes)
    means = np.stack([y[:, cuts[i]:cuts[i + 1]].mean(axis=1) for i in range(a)], axis=1)
    grand = y.mean(axis=1)
    msb = (n * (means - grand[:, None]) ** 2).sum(axis=1) / (a - 1)
    msw = sum(((y[:, cuts[i]:cuts[i + 1]] - means[:, i:i + 1]) ** 2).sum(axis=1) for i in range(a)) / (total - a)
    n0 = (total - (n ** 2).sum() / total) / (a - 1)
    tail = (1 - confidence) / 2
    with np.errstate(divide="ignore", invalid="ignore"):
        f = np.where(msw > 0, msb / msw, np.nan)
        bounds = np.stack([f / sps.f.ppf(1 - tail, a - 1, total - a), f / sps.f.ppf(tail, a - 1, total - a)], axis=1)
        return np.clip((bounds - 1) / (bounds - 1 + n0), 0.0, 1.0)


def floor(sims: int, nominal: float = CONFIDENCE) -> float:
    """nominal - 3 Monte Carlo standard errors at ``sims`` datasets."""
    return nominal - 3 * math.sqrt(nominal * (1 - nominal) / sims)


def cases() -> list[tuple[str, str]]:
    """(shape, level): normal once, every other shape on each level."""
    return [("normal", "both")] + [(name, level) for name in SHAPES if name != "normal" for level in LEVELS]


@lru_cache(maxsize=None)
def coverage_table(reps: int = REPS, seed: int = 46) -> pd.DataFrame:
    """One row per (shape, level, design, icc): the interval's coverage over the datasets that have one."""
    rng = np.random.default_rng(seed)
    rows = []
    for name, level in cases():
        for sizes in DESIGNS:
            for icc in ICCS:
                bounds = batch_interval(simulate(name, level, sizes, icc, reps, rng), sizes)
                given = np.isfinite(bounds[:, 0])
                covered = (bounds[given, 0] <= icc) & (icc <= bounds[given, 1])
                rows.append({"shape": name, "level": level, "sizes": sizes, "icc": icc,
                             "datasets": int(given.sum()), "no_interval": float(1 - given.mean()),
                             "coverage": float(covered.mean())})
    return pd.DataFrame(rows)


def worst(table: pd.DataFrame) -> pd.DataFrame:
    """Per (shape, level): the worst cell's coverage, its design and ICC, and the largest share without interval."""
    idx = table.groupby(["shape", "level"], sort=False)["coverage"].idxmin()
    out = table.loc[idx, ["shape", "level", "coverage", "sizes", "icc", "datasets"]].reset_index(drop=True)
    out["no_interval"] = table.groupby(["shape", "level"], sort=False)["no_interval"].max().to_numpy()
    return out


def format_table(table: pd.DataFrame) -> str:
    lines = ["| shape | on | worst coverage (95% promised) | at (seeds a set; ICC) | most datasets without an "
             "interval |", "|---|---|---|---|---|"]
    for r in worst(table).itertuples():
        lines.append(f"| {r.shape} | {r.level} | {r.coverage:.3f} | {' '.join(map(str, r.sizes))}; {r.icc:g} | "
                     f"{r.no_interval:.3f} |")
    lines.append(f"\n{REPS} seeded datasets a cell; cells: {len(DESIGNS)} designs (S = 2-5 sets of 4, 8, 12 seeds; "
                 f"4+12; 4+6+8+10+12) x ICC {', '.join(map(str, ICCS))}; floor 95% - 3 MCSE = {floor(REPS):.3f}.")
    return "\n".join(lines)


@pytest.mark.parametrize("sizes", DESIGNS, ids=lambda s: "+".join(map(str, s)))
def test_the_batch_interval_is_the_modules(sizes: tuple[int, ...]) -> None:
    rng = np.random.default_rng(5)
    for name, level in cases():
        y = simulate(name, level, sizes, 0.5, 8, rng)
        cuts = np.cumsum((0,) + sizes)
        direct = [icc_interval(variance_split([row[cuts[i]:cuts[i + 1]] for i in range(len(sizes))]), CONFIDENCE)
                  for row in y]
        np.testing.assert_allclose(batch_interval(y, sizes), np.array(direct), rtol=1e-9, atol=1e-12,
                                   err_msg=f"{name} on {level}, sizes {sizes}")


def test_the_icc_interval_covers_on_normal_data_at_every_size() -> None:
    table = coverage_table()
    normal = table[table["shape"] == "normal"]
    short = normal[normal.coverage < normal.datasets.map(floor)]
    assert short.empty, f"normal data, below 95% - 3 MCSE:\n{short.to_string()}"


def test_the_icc_interval_covers_as_the_module_says_on_every_shape() -> None:
    # the worst cell of each shape is what the module quotes (2 decimals), and a shape is quoted below the floor
    # exactly when it under-covers somewhere: what the table's note and assumes say is what was measured
    measured = worst(coverage_table())
    for r in measured.itertuples():
        quoted = ICC_INTERVAL_COVERAGE[r.shape][0 if r.level in ("picker seeds", "both") else 1]
        assert abs(r.coverage - quoted) <= 0.006, f"{r.shape} on {r.level}: measured {r.coverage:.3f}, quoted {quoted}"
        assert (r.coverage < floor(r.datasets)) == (quoted < floor(REPS)), f"{r.shape} on {r.level}"
    assert set(ICC_INTERVAL_COVERAGE) == set(SHAPES)


def test_the_table_says_what_the_interval_assumes_and_how_it_covers() -> None:
    rows = [{"env": "E", "family": "similar", "member_set": s, "variant": "paper", "term": 6, "seed": d, "score": v}
            for s, values in ((0, [1, 3, 2]), (1, [4, 6, 8]), (2, [9, 7, 8])) for d, v in enumerate(values)]
    table = variance_split_table(pd.DataFrame(rows), set_costs={}, confidence=0.95)
    r = table.iloc[0]
    assert math.isfinite(r.icc_low)
    worst_quoted = min(min(v) for v in ICC_INTERVAL_COVERAGE.values())
    for text in (r.note, r.assumes):
        assert "assumes normal" in text and f"{worst_quoted:.2f}" in text
    # a row without an interval (one member set) carries no claim about one
    alone = variance_split_table(pd.DataFrame(rows[:3]), set_costs={}, confidence=0.95).iloc[0]
    assert math.isnan(alone.icc_low) and "ICC interval" not in alone.note


if __name__ == "__main__":
    print(format_table(coverage_table()))
