"""Config ``scenarios.per_seed`` (picker/scenarios/checks.py): one member set per sub-policy training seed, each a
scenario of its own (``similar-s0``, ...), chosen from that seed's checkpoints alone; off, nothing changes."""

from __future__ import annotations

import copy
import re
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from picker.config import Config, ConfigError, check_config
from picker.scenarios.build import ScenarioError
from picker.scenarios.checks import check_per_seed, member_set_name
from picker.workflow import Stages

ROOT = Path(__file__).resolve().parents[2]
SNAKEMAKE = Path(sys.executable).parent / "snakemake"


def _config(per_seed: bool | None, **scenarios: dict) -> dict:
    """Two training seeds of ppo and sac; the similar and differ scenarios (or ``scenarios``), with ``per_seed``
    set as given (None: the key absent)."""
    spec = scenarios or {"similar": {"rule": "similar"}, "differ": {"rule": "differ", "fractions": [0.5]}}
    if per_seed is not None:
        spec = {"per_seed": per_seed, **spec}
    smoke = yaml.safe_load((ROOT / "config" / "smoke.yaml").read_text())
    return {"envs": ["Pendulum-v1"], "budget": "smoke", "seeds": [0, 1], "evaluation": smoke["evaluation"],
            "subpolicies": {"algos": ["ppo", "sac"], "archs": ["mlp"]},
            "picker": {"seeds": [0, 1, 2], "terms": [1, 6]}, "scenarios": spec}


class _Wildcards:
    def __init__(self, **values: str) -> None:
        self.__dict__.update(values)


def _stages(raw: dict) -> Stages:
    return Stages(Config.from_dict(check_config(copy.deepcopy(raw))), failed=lambda folder: False)


def test_per_seed_makes_one_member_set_per_training_seed() -> None:
    stages = _stages(_config(True))
    scenarios = stages.config.scenarios
    assert list(scenarios) == ["similar-s0", "similar-s1", "differ-s0", "differ-s1"]
    assert (scenarios["differ-s1"].rule, scenarios["differ-s1"].fractions) == ("differ", (0.5,))
    assert (scenarios["differ-s1"].family, scenarios["differ-s1"].member_seed) == ("differ", 1)
    assert scenarios["similar-s0"].paper_role == "similar"
    assert stages.wildcard_values()["scenario"] == list(scenarios)
    assert member_set_name("similar", 3) == "similar-s3"


def test_a_member_set_chooses_from_its_own_seeds_checkpoints_alone() -> None:
    stages = _stages(_config(True))
    one = stages.scenario_summaries(_Wildcards(env="Pendulum-v1", scenario="similar-s1"))
    assert one == ["results/Pendulum-v1/subpolicies/ppo-mlp/seed1/summary.json",
                   "results/Pendulum-v1/subpolicies/sac-mlp/seed1/summary.json"]
    assert stages.scenario_args(_Wildcards(env="Pendulum-v1", scenario="differ-s0")) == "--algos ppo sac --fractions 0.5"


def test_each_member_set_gets_every_picker_and_baseline() -> None:
    # per picker seed: 2 variants x 2 terms pickers, 2 members and 2 random pickers a scenario; 2 scenarios -> 4 sets
    off, on = _stages(_config(None)), _stages(_config(True))
    count = lambda stages, kind: sum(1 for k, _ in stages.seeded_runs([0, 1, 2]) if k == kind)  # noqa: E731
    for kind in ("picker", "member", "random_picker"):
        assert count(on, kind) == 2 * count(off, kind) > 0
    assert count(on, "random_actions") == count(off, "random_actions")
    assert on.baseline_batches() == [("baselines_batch", ["similar-s0", "similar-s1", "differ-s0", "differ-s1"],
                                      ["ppo", "sac"])]


@pytest.mark.parametrize("per_seed", [None, False])
def test_off_is_the_config_of_today(per_seed: bool | None) -> None:
    stages, today = _stages(_config(per_seed)), _stages(_config(None))
    assert stages.config.scenarios == today.config.scenarios
    assert list(stages.config.scenarios) == ["similar", "differ"]
    assert all(s.family is None and s.member_seed is None for s in stages.config.scenarios.values())
    assert stages.scenario_summaries(_Wildcards(env="Pendulum-v1", scenario="similar")) == [
        f"results/Pendulum-v1/subpolicies/{a}-mlp/seed{s}/summary.json" for a in ("ppo", "sac") for s in (0, 1)]
    # the checked config records no per_seed it was not given (results/config.json's bytes)
    assert "per_seed" not in check_config(_config(None))["scenarios"]


@pytest.mark.parametrize("value", ["yes", 1, None, {"rule": "similar"}])
def test_a_per_seed_that_is_not_a_boolean_is_named(value: object) -> None:
    raw = _config(True)
    raw["scenarios"]["per_seed"] = value
    with pytest.raises(ConfigError, match=re.escape(f"scenarios.per_seed: {value!r} is not of type 'boolean'")):
        check_config(raw, "config/x.yaml")
    with pytest.raises(ScenarioError, match=r"scenarios.per_seed is .*; accepted: true .* or false"):
        check_per_seed({"per_seed": value}, [0])  # the module's own check, for a config the schema did not see


def test_per_seed_refuses_fixed_scenarios_and_names_them() -> None:
    raw = _config(True, similar={"rule": "similar"}, pair={"rule": "fixed", "members": ["ppo-mlp/seed0", "sac-mlp/seed1"]})
    with pytest.raises(ConfigError, match=r"config/x.yaml: config scenarios.per_seed is true, but scenario\(s\) "
                                          r"\['pair'\] have rule 'fixed'.*set scenarios.per_seed to false"):
        check_config(raw, "config/x.yaml")
    check_config(_config(False, pair={"rule": "fixed", "members": ["ppo-mlp/seed0"]}))  # off: fixed is fine


def test_per_seed_refuses_a_member_set_name_already_taken() -> None:
    raw = _config(True, similar={"rule": "similar"}, **{"similar-s1": {"rule": "similar"}})
    with pytest.raises(ConfigError, match=r"scenario 'similar' at seed 1 makes member set 'similar-s1', which is also"):
        check_config(raw)


@pytest.mark.slow
def test_the_smoke_dag_with_per_seed_runs_every_member_set(tmp_path: Path) -> None:
    (tmp_path / "report").symlink_to(ROOT / "report")  # the report rule's templates, relative to the workdir
    extra = tmp_path / "per-seed.yaml"
    extra.write_text(yaml.safe_dump({"scenarios": {"per_seed": True}}))
    out = subprocess.run([str(SNAKEMAKE), "-s", str(ROOT / "Snakefile"), "-d", str(tmp_path), "--configfile",
                          str(ROOT / "config" / "smoke.yaml"), str(extra), "-n", "-p"],
                         capture_output=True, text=True, cwd=ROOT, timeout=180)
    assert out.returncode == 0, out.stderr + out.stdout
    counts = dict(re.findall(r"^(\w+)\s+(\d+)$", out.stdout, re.M))
    # smoke trains seeds 0 and 1: 2 scenarios x 2 member sets, each 2 variants x 2 terms x 2 picker seeds pickers
    assert (counts["scenarios"], counts["pickers"], counts["baselines_batch"]) == ("4", "32", "8")
    commands = [line for line in out.stdout.splitlines() if "python -m picker scenarios" in line]
    assert len(commands) == 4
    for line in commands:
        seed = re.search(r"--name \w+-s(\d)", line)[1]
        assert re.findall(r"/seed(\d+)/summary.json", line) == [seed] * 6  # 3 algos x 2 archs, that seed's only
