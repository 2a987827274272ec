"""Fixtures of the stats tests; the results-tree writers live in stats_fixtures.py (importable by name)."""

from pathlib import Path

import pytest

from stats_fixtures import make_results


@pytest.fixture
def results_tree(tmp_path: Path) -> tuple[Path, list[Path]]:
    return tmp_path, make_results(tmp_path)
