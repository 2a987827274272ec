"""Fixtures shared by the report's tests."""

from __future__ import annotations

from collections.abc import Iterator

import pytest

from picker.report import render as render_mod


def _skip_figures(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(render_mod, "build_figures", lambda stats, out, roles, jobs=1: {})


@pytest.fixture
def no_figures(monkeypatch: pytest.MonkeyPatch) -> None:
    """Skip drawing the figures (most of a render's time) where a test looks only at text, tables or page 1."""
    _skip_figures(monkeypatch)


@pytest.fixture(scope="module")
def no_figures_in_module() -> Iterator[None]:
    """:func:`no_figures` for a module whose tests share one render and none looks at a figure."""
    with pytest.MonkeyPatch.context() as monkeypatch:
        _skip_figures(monkeypatch)
        yield
