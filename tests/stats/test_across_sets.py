"""Error rates of the claims across member sets (``scenarios.per_seed``; picker/stats/claims/across.py,
:func:`across_sets_table`) at S = 5 member sets, at the default audit's looks 4-12.

A member set is a stratum as a task is, and the verdicts across sets are computed by the same code
(:func:`picker.stats.claims.across.across` over each stratum's headline), so tests/stats/test_across_tasks.py's
table at T = 2..4 is that of S = 2..4 member sets. This file adds S = 5, with the same seeded simulations on the
coverage suite's shapes (every set at the null's boundary), for the two designs a sequential audit runs: each set
frozen at its first decision at alpha, and each kept open to alpha / S. Each rate within 3 Monte Carlo standard
errors of its bound. ``python tests/stats/test_across_sets.py`` prints the table for S = 2..5.
"""

from __future__ import annotations

import pytest

from test_across_tasks import ALPHA, TO_ALPHA_T, error_rate_table, format_table, mcse_ceiling

#: the audit's designs: looks 4-12, frozen at alpha or kept open to alpha / S
DESIGNS = ("looks 4-12", TO_ALPHA_T)
SETS = (5,)


def rows(sets: tuple[int, ...] = SETS) -> tuple[dict, ...]:
    return error_rate_table(sims=2000, seed=46, tasks=sets, designs=DESIGNS)


@pytest.mark.parametrize("design", DESIGNS)
def test_across_set_verdicts_hold_alpha_at_five_sets(design: str) -> None:
    r = next(r for r in rows() if r["design"] == design)
    s, ceiling = r["T"], mcse_ceiling(ALPHA, r["sims"])
    assert r["every_supported"] <= ceiling, f"{design}, S={s}: 'on every set' supported {r['every_supported']:.4f}"
    assert r["any_supported"] <= ceiling, f"{design}, S={s}: 'on at least one set' supported {r['any_supported']:.4f}"
    assert r["mean_wrong"] <= s * ALPHA + 3 * r["mean_wrong_se"], f"{design}, S={s}: {r['mean_wrong']:.4f} wrong"
    assert r["every_supported_one_false"] <= ceiling, f"{design}, S={s}: {r['every_supported_one_false']:.4f}"
    if r["sims_at_half"] >= 200:
        assert r["every_not_supported_at_half"] <= mcse_ceiling(ALPHA, r["sims_at_half"])


def test_the_correction_is_needed_and_the_audit_to_alpha_over_s_pays() -> None:
    # at 5 sets, "some set supported at alpha" uncorrected errs more than alpha; kept open to alpha / 5, a true
    # claim is found on at least one set far more often than when each set stops at its first decision
    frozen, kept = (next(r for r in rows() if r["design"] == d) for d in DESIGNS)
    assert frozen["any_uncorrected"] > mcse_ceiling(ALPHA, frozen["sims"])
    assert kept["any_supported_power"] > frozen["any_supported_power"] + 0.3 and kept["any_supported_power"] > 0.5


if __name__ == "__main__":
    print(format_table(rows((2, 3, 4, 5))).replace("| T |", "| S |"))
