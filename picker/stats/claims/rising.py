"""Whether a return claim's picker curves still rise at the end of training: then training longer, not more
seeds, is what would decide it."""

from __future__ import annotations

import numpy as np
from scipy import stats as sps

from picker.stats.ingest import Run


#: the share of training at the end whose curve slope says whether the picker is still learning
LATE_SHARE = 0.2


def late_slope(runs: list[Run], confidence: float) -> tuple[float, float, float, int] | None:
    """(slope, low, high, points) per 10k env steps of the curve over the last 20% of training, or None.

    Least squares of each curve point's mean return on its step, over every point at or past 80% of the last
    step of every run with a curve (the curve seeds), with the usual OLS interval (t, points - 2 df). Points of
    one run are correlated in time, so this interval is descriptive: it says "still rising", not a verdict."""
    points = [(p.step, p.mean) for r in runs if r.curve for p in r.curve]
    if not points:
        return None
    last = max(step for step, _ in points)
    late = np.array([(step, mean) for step, mean in points if step >= (1 - LATE_SHARE) * last], dtype=np.float64)
    if len(late) < 3 or np.ptp(late[:, 0]) == 0:
        return None
    fit = sps.linregress(late[:, 0] / 10_000, late[:, 1])
    half = sps.t.ppf(0.5 + confidence / 2, len(late) - 2) * fit.stderr
    return float(fit.slope), float(fit.slope - half), float(fit.slope + half), int(len(late))


def rising_note(by_term: dict[int, list[Run]], terms: list[int], confidence: float) -> str:
    """"train longer (...)" when the curve of some term in ``terms`` still rises over the last 20% of training."""
    rising = []
    for t in terms:
        slope = late_slope(by_term.get(t, []), confidence)
        if slope is not None and slope[1] > 0:
            rising.append(f"k{t} slope {slope[0]:.3g} [{slope[1]:.3g}, {slope[2]:.3g}] per 10k steps over the last "
                          f"{LATE_SHARE:.0%} ({slope[3]} curve points)")
    if not rising:
        return ""
    return "train longer (the curve still rises: " + "; ".join(rising) + ")"
