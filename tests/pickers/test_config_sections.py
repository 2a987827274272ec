"""The schema's scenarios / picker / baselines sections reject bad values with the key in the message."""

from __future__ import annotations

import copy
import re
from pathlib import Path

import pytest
import yaml

from picker.config import ConfigError, check_config

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture
def config() -> dict:
    raw = yaml.safe_load((ROOT / "config" / "smoke.yaml").read_text())
    return {k: v for k, v in raw.items() if k in ("envs", "budget", "seeds", "threads", "subpolicies", "evaluation",
                                                   "scenarios", "picker")}


# each message in full: the key's dotted path, the bad value and what was expected (picker.terms = [0, 6]
# is tests/workflow/test_config.py's "term" case)
@pytest.mark.parametrize("path,value,match", [
    (("picker", "variants", "x"), {"update": "sarsa"},
     "picker.variants.x.update: 'sarsa' is not one of ['paper', 'smdp']"),
    (("picker", "variants", "x"), {"observe": "first"},
     "picker.variants.x.observe: 'first' is not one of ['current', 'reset']"),
    (("scenarios", "d"), {"rule": "differ"}, "scenarios.d: 'fractions' is a required property"),
    (("scenarios", "f"), {"rule": "fixed"}, "scenarios.f: 'members' is a required property"),
    (("scenarios", "s"), {"rule": "best"}, "scenarios.s.rule: 'best' is not one of ['similar', 'differ', 'fixed']"),
    (("scenarios", "bad/name"), {"rule": "similar"}, "scenarios: 'bad/name' does not match '^[A-Za-z0-9_-]+$'"),
])
def test_bad_values_are_named(config, path, value, match):
    bad = copy.deepcopy(config)
    node = bad
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value
    with pytest.raises(ConfigError, match=re.escape(match)):
        check_config(bad)


def _stage(scenarios: dict, algos: list[str], external: list[str] | None = None) -> None:
    """What check_config runs on config ``scenarios`` when the DAG is built, before any job."""
    from picker.scenarios.checks import check_scenarios

    check_scenarios(scenarios, algos, external or [])


def test_dag_time_checks_of_scenarios():
    from picker.scenarios.build import ScenarioError

    _stage({"d": {"rule": "differ", "fractions": [0.5, 0.25]}}, ["ppo", "trpo", "sac"])
    with pytest.raises(ScenarioError, match=r"scenarios.d: fractions \[0.5\] must have .* = 2 entries"):
        _stage({"d": {"rule": "differ", "fractions": [0.5]}}, ["ppo", "trpo", "sac"])
    with pytest.raises(ScenarioError, match=r"members \['zoo-sac'\] are not configured .* \['zoo-ppo'\]"):
        _stage({"f": {"rule": "fixed", "members": ["zoo-ppo", "zoo-sac"]}}, [], ["zoo-ppo"])
    with pytest.raises(ScenarioError, match="subpolicies.algos is empty"):
        _stage({"s": {"rule": "similar"}}, [])
