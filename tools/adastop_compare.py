"""The claims' group-sequential sign test beside AdaStop, on simulated picker-versus-member comparisons.

    .venv/bin/pip install adastop==0.1.3   # not a dependency of picker-bench: this comparison only
    .venv/bin/python tools/adastop_compare.py [--sims 300]

AdaStop (Mathieu et al., TMLR 2024) compares two groups of runs with a group-sequential permutation test of the
difference of their means: boundaries from the permutation distribution at each interim, alpha spent linearly
over K interims, family-wise over comparisons. The claims ask another question of *paired* runs, "do most seeds
beat the member on the same episodes?", and answer it with the exact sign test over the same kind of looks
(picker/stats/signtest.py). This prints, per simulated shape, how often each says "the picker is better" (and
AdaStop "smaller"), at looks of 2, 4, ..., 12 seeds (AdaStop: n = 2 fits per interim, K = 6), alpha = 0.05:

- ``null``: picker and member runs from one distribution (a 20% collapse): both must err <= alpha;
- ``most_beat``: 70% of picker seeds beat the member by 20, 30% collapse to 150: most seeds beat it (the sign
  test should say so), while the mean is lower (AdaStop should say "smaller"): two questions, two answers;
- ``every_seed``: every seed beats the member by 20 +- 10: both should decide, and this shows when.

A tool, not a test: AdaStop is not installed by install.sh, and each AdaStop run enumerates permutations.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
from picker.stats.signtest import boundary  # noqa: E402

LOOKS = (2, 4, 6, 8, 10, 12)
ALPHA = 0.05


def shape(name: str, rng: np.random.Generator, n: int) -> tuple[np.ndarray, np.ndarray]:
    """(picker, member) final returns of n seeds; seed s of both shares its episodes (a common offset)."""
    episodes = rng.normal(0, 10, n)  # what seed s's episodes add to both sides
    member = 880 + episodes + rng.normal(0, 5, n)
    if name == "null":
        draw = lambda: np.where(rng.random(n) < 0.2, rng.normal(150, 50, n), rng.normal(880, 30, n))  # noqa: E731
        return draw() + episodes, draw() + episodes
    if name == "most_beat":
        collapsed = rng.random(n) < 0.3
        return np.where(collapsed, 150 + rng.normal(0, 50, n), member + 20), member
    return member + rng.normal(20, 10, n), member


def sign_decision(diff: np.ndarray) -> tuple[str, int]:
    """The claims' rule on paired differences (one part): supported / not supported at the first look that decides."""
    bound = boundary(LOOKS, ALPHA)
    for n in LOOKS:
        k = int((diff[:n] > 0).sum())
        if bound[n] is not None and k >= bound[n]:
            return "larger", n
        if bound[n] is not None and n - k >= bound[n]:
            return "smaller", n
    return "continue", LOOKS[-1]


def adastop_decision(picker: np.ndarray, member: np.ndarray, seed: int) -> tuple[str, int]:
    from adastop import MultipleAgentsComparator

    comparator = MultipleAgentsComparator(n=2, K=len(LOOKS), B=10_000, alpha=ALPHA, seed=seed)
    for k, n in enumerate(LOOKS):
        comparator.partial_compare({"picker": np.asarray(picker[:n]), "member": np.asarray(member[:n])}, verbose=False)
        decision = list(comparator.decisions.values())[0]
        if comparator.is_finished:
            # adastop words the decision for the comparison (picker, member): 'larger' = picker's mean larger
            return str(decision), n
    return "continue", LOOKS[-1]


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--sims", type=int, default=300)
    args = parser.parse_args(argv)
    try:
        import adastop  # noqa: F401
    except ImportError:
        print("adastop is not installed: .venv/bin/pip install adastop==0.1.3")
        return 2
    print(f"{'shape':<12}{'method':<22}{'larger':>8}{'smaller':>9}{'equal/open':>11}{'mean seeds':>11}")
    for name in ("null", "most_beat", "every_seed"):
        rows = {"sign test (paired)": [], "AdaStop (means)": []}
        for i in range(args.sims):
            rng = np.random.default_rng([7, i, len(name)])
            picker, member = shape(name, rng, LOOKS[-1])
            rows["sign test (paired)"].append(sign_decision(picker - member))
            rows["AdaStop (means)"].append(adastop_decision(picker, member, seed=i))
        for method, decisions in rows.items():
            said = [d for d, _ in decisions]
            larger, smaller = said.count("larger") / len(said), said.count("smaller") / len(said)
            seeds = np.mean([n for _, n in decisions])
            print(f"{name:<12}{method:<22}{larger:>8.3f}{smaller:>9.3f}{1 - larger - smaller:>11.3f}{seeds:>11.1f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
