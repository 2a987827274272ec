"""Error rates of the claims across member sets (``scenarios.per_seed``; picker/stats/claims/across.py,
:func:`across_sets_table`) at S = 2..5 member sets, at the default audit's looks 4-12.

A member set is a stratum as a task is, and the verdicts across sets are computed by the same code
(:func:`picker.stats.claims.across.across` over each stratum's headline), so tests/stats/test_across_tasks.py's
simulation is that of member sets too. This file runs it again on its own seed for the sizes member sets come in,
S = 2..5, with the same seeded simulations on the coverage suite's shapes (every set at the null's boundary), for
the two designs a sequential audit can run: each set kept open to alpha / S while agreeing seeds at a later look
could take it there, as the audit of member sets runs it (:func:`picker.stats.claims.across.open_across`,
:func:`picker.stats.audit.audit` with ``sets``), at S = 2..5; and, for the comparison, each set frozen at its
first decision at alpha, at S = 5. Each error rate within 3 Monte Carlo standard errors of its bound; the power
column (every set's runs beyond in 90% of seeds: a true claim) is a power, not an error.
``python tests/stats/test_across_sets.py`` prints the table for both designs at S = 2..5 (docs/claims-audit.md
quotes it).
"""

from __future__ import annotations

import pytest

from test_across_tasks import ALPHA, TO_ALPHA_T, error_rate_table, format_table, mcse_ceiling

FROZEN = "looks 4-12"
#: the audit's designs: looks 4-12, kept open to alpha / S (as the audit runs it) or frozen at alpha
DESIGNS = (FROZEN, TO_ALPHA_T)
#: the member sets a family has in the tests: the kept-open design at every S, the frozen one at the largest
SETS = (2, 3, 4, 5)
SIMS, SEED = 2000, 46


def rows(design: str, sets: tuple[int, ...] = SETS) -> tuple[dict, ...]:
    """The table's rows of ``design`` at each S of ``sets`` (the draws depend on max(sets) alone, so S = 5's
    row is the same whichever sizes are asked with it)."""
    return error_rate_table(sims=SIMS, seed=SEED, tasks=sets, designs=(design,))


def _row(design: str, s: int) -> dict:
    return next(r for r in rows(design, SETS if design == TO_ALPHA_T else (5,)) if r["T"] == s)


CASES = [(TO_ALPHA_T, s) for s in SETS] + [(FROZEN, 5)]


@pytest.mark.parametrize("design,s", CASES)
def test_across_set_verdicts_hold_alpha(design: str, s: int) -> None:
    r = _row(design, s)
    ceiling = mcse_ceiling(ALPHA, r["sims"])
    assert r["every_supported"] <= ceiling, f"{design}, S={s}: 'on every set' supported {r['every_supported']:.4f}"
    assert r["any_supported"] <= ceiling, f"{design}, S={s}: 'on at least one set' supported {r['any_supported']:.4f}"
    assert r["mean_wrong"] <= s * ALPHA + 3 * r["mean_wrong_se"], f"{design}, S={s}: {r['mean_wrong']:.4f} wrong"
    assert r["every_supported_one_false"] <= ceiling, f"{design}, S={s}: {r['every_supported_one_false']:.4f}"
    assert r["sims_at_half"] >= 200, f"{design}, S={s}: only {r['sims_at_half']} sims with every set at theta = 1/2"
    assert r["every_not_supported_at_half"] <= mcse_ceiling(ALPHA, r["sims_at_half"]), (
        f"{design}, S={s}: 'on every set' not supported at theta = 1/2: {r['every_not_supported_at_half']:.4f}")


@pytest.mark.parametrize("s", SETS)
def test_kept_open_to_alpha_over_s_at_least_one_set_is_answered(s: int) -> None:
    # kept open to alpha / S, a true claim (P(beyond) = 0.9 on every set) is found on at least one set in most
    # sims at every S; frozen at alpha it never is (5 of 5 at 1/32 is short of alpha / S for S >= 2)
    kept = _row(TO_ALPHA_T, s)["any_supported_power"]
    assert kept > 0.8, f"S={s}: 'on at least one set' supported on a true claim in {kept:.4f} of sims"


def test_the_correction_is_needed_and_the_audit_to_alpha_over_s_pays() -> None:
    # at 5 sets, "some set supported at alpha" uncorrected errs more than alpha; kept open to alpha / 5, a true
    # claim is found on at least one set far more often than when each set stops at its first decision
    frozen, kept = _row(FROZEN, 5), _row(TO_ALPHA_T, 5)
    assert frozen["any_uncorrected"] > mcse_ceiling(ALPHA, frozen["sims"])
    assert kept["any_supported_power"] > frozen["any_supported_power"] + 0.3 and kept["any_supported_power"] > 0.5


if __name__ == "__main__":
    print(format_table(rows(FROZEN) + rows(TO_ALPHA_T)).replace("| T |", "| S |"))
