"""Shared test settings: one torch thread (tests run beside other jobs on 2 cores), and the test tiers.

The tiers (docs/tests.md, tests/tiers.py): a test marked with any of ``SLOW_TIERS`` is in the slow tier, every other test in the
fast tier. ``pytest`` over the whole suite runs the fast tier (the README's command, a contributor's loop);
``pytest --tier slow`` runs the slow one, ``pytest --tier all`` both (CI runs both). Naming files or tests
(``pytest tests/report/test_report_browser.py``) runs what is named, whatever its tier, unless ``--tier`` is given.
"""

import pytest
import torch
from tiers import SLOW_TIERS, TIERS

torch.set_num_threads(1)


def pytest_addoption(parser: pytest.Parser) -> None:
    parser.addoption("--tier", choices=TIERS, default=None,
                     help="fast: tests with none of the markers " + ", ".join(SLOW_TIERS) + "; slow: tests with any of "
                          "them; all: both (default: fast over the whole suite, all when files or tests are named)")


def tier(config: pytest.Config) -> str:
    """The tier this session runs: ``--tier``, else fast over the suite's testpaths and all over named files."""
    chosen = config.getoption("--tier")
    if chosen:
        return chosen
    return "fast" if config.args_source == pytest.Config.ArgsSource.TESTPATHS else "all"


def in_slow_tier(item: pytest.Item) -> bool:
    return any(item.get_closest_marker(name) is not None for name in SLOW_TIERS)


def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    chosen = tier(config)
    if chosen == "all":
        return
    keep = [item for item in items if in_slow_tier(item) == (chosen == "slow")]
    if len(keep) < len(items):
        kept = {id(item) for item in keep}
        config.hook.pytest_deselected(items=[item for item in items if id(item) not in kept])
        items[:] = keep


def pytest_report_header(config: pytest.Config) -> str:
    return (f"tier: {tier(config)} (slow tier: tests marked {', '.join(SLOW_TIERS)}; "
            "pytest --tier slow | all runs the others)")
