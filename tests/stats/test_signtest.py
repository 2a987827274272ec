"""The exact sign test's boundaries (picker/stats/signtest.py), by hand: P(Bin(n, 1/2) >= k) on paper."""

from __future__ import annotations

import pytest

from picker.stats.signtest import boundary, crossing_probability, tail


def test_one_look_is_the_exact_one_sided_sign_test() -> None:
    # 5 of 5: p = 1/32 = 0.031 <= 0.05; 4 of 5: p = 6/32 = 0.19
    assert tail(5, 5) == pytest.approx(1 / 32) and tail(5, 4) == pytest.approx(6 / 32)
    assert boundary((5,), 0.05) == {5: 5}
    assert boundary((4,), 0.05) == {4: None}  # 4 of 4: p = 1/16 = 0.0625 > 0.05


def test_the_worked_example_of_a_group_sequential_boundary() -> None:
    # the docstring's example: none at 4, then 5 of 5, 6 of 6, 7 of 7, 8 of 8, 8 of 9, ...
    looks = tuple(range(4, 13))
    b = boundary(looks, 0.05)
    assert [b[n] for n in range(4, 10)] == [None, 5, 6, 7, 8, 8]
    assert crossing_probability(looks, tuple(b[n] for n in looks)) <= 0.05
