"""The pairing: one part's values per seed and per episode, a picker of seed s minus what it is compared with of
seed s on the same final-evaluation episodes."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from picker.stats.ingest import Run
from picker.stats.references import run_score


@dataclass(frozen=True)
class Values:
    """One part's values: ``seeds`` {seed: value} (across runs), ``episodes`` the per-episode values of the same
    runs pooled, paired by episode where two sides are compared, from ``runs`` runs (None where some run has
    none), and ``moments`` [(mean, std ddof 0, n)] for runs known only by a curve point's moments."""

    seeds: dict[int, float]
    episodes: np.ndarray | None
    runs: int
    moments: list[tuple[float, float, int]]

    def across(self) -> np.ndarray:
        return np.array([self.seeds[k] for k in sorted(self.seeds)], dtype=np.float64)


#: a difference within this fraction of its two sides' magnitudes is a tie, exactly 0: a picker that played one member
#: on every step scores that member's returns summed in another order, off by ~1e-16 x the return per step (about
#: 1e-13 on a 1000-step episode), and a count of runs "beyond 0" must not count that rounding as a win or a loss.
#: Any difference a return can show (a thousandth of a reward on one step is ~1e-6 of an 800 return) lies far above it.
TIE_RELATIVE = 1e-9


def tie_to_zero(first: Any, second: Any) -> Any:
    """``first - second``, with a difference within TIE_RELATIVE of (|first| + |second|) set to exactly 0 (a tie),
    for floats and arrays alike."""
    diff = np.subtract(first, second, dtype=np.float64)
    tied = np.abs(diff) <= TIE_RELATIVE * (np.abs(first) + np.abs(second))
    return np.where(tied, 0.0, diff) if np.ndim(diff) else (0.0 if tied else float(diff))


def _seeded(runs: list[Run]) -> dict[int, Run]:
    return {int(r.seed) if r.seed is not None else -1: r for r in runs}


def paired_values(a: list[list[Run]], b: list[list[Run]] | None = None, ref: float = 0.0, b_scale: float = 1.0,
                  shift: float = 0.0, scale: float = 1.0) -> Values:
    """shift + scale * (mean over the groups ``a`` - b_scale * (mean over the groups ``b``, or ``ref``)), per seed
    that every group has (a picker seed s and its baselines of seed s share their final-evaluation episodes),
    and per episode of those seeds, episode i with episode i. A difference of rounding size is a tie, exactly 0
    (:func:`tie_to_zero`), so it lies at a bound of 0, not beyond it."""
    groups = [_seeded(g) for g in a] + [_seeded(g) for g in (b or [])]
    na = len(a)
    common = sorted(set.intersection(*(set(g) for g in groups))) if groups else []

    def value(parts: list) -> Any:
        first = sum(parts[:na]) / na
        second = sum(parts[na:]) / (len(parts) - na) if b else ref
        return shift + scale * tie_to_zero(first, b_scale * second)

    seeds: dict[int, float] = {}
    episodes: list[np.ndarray] = []
    moments: list[tuple[float, float, int]] = []
    complete = True
    for seed in common:
        runs = [g[seed] for g in groups]
        scores = [run_score(r) for r in runs]
        if not all(np.isfinite(scores)):
            continue
        seeds[seed] = float(value(scores))
        finals = [r.final_returns for r in runs]
        if all(f is not None for f in finals) and len({f.size for f in finals}) == 1:
            episodes.append(np.asarray(value([np.asarray(f, dtype=np.float64) for f in finals])))
        elif not b and na == 1 and runs[0].final_returns is None and runs[0].curve and runs[0].curve[-1].n_episodes:
            point = runs[0].curve[-1]
            if point.returns is not None:
                episodes.append(np.asarray(value([np.asarray(point.returns, dtype=np.float64)])))
            else:
                moments.append((float(value([point.mean])), abs(scale) * float(point.std), int(point.n_episodes)))
        else:
            complete = False
    pooled = np.concatenate(episodes) if episodes and complete and not moments else None
    return Values(seeds, pooled, len(episodes), moments)


def parts_have_moments(parts: list[tuple[str, Values]]) -> bool:
    """Whether some part's runs are known only by curve points' moments (no final episodes)."""
    return any(v.moments or (v.episodes is None and v.seeds) for _, v in parts)
