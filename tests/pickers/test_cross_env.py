"""Members trained on one env, pickers on another: their runs, their spaces, the DAG (issue 12, item 2)."""

from __future__ import annotations

import re
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import pytest
import yaml

from picker.scenarios.build import ScenarioError
from picker.scenarios.checks import check_envs
from picker.config import Config
from picker.workflow import Stages
from picker.envspec import load_spec

ROOT = Path(__file__).resolve().parents[2]
SNAKEMAKE = Path(sys.executable).parent / "snakemake"


class _Wildcards:
    def __init__(self, **values: str) -> None:
        self.__dict__.update(values)


def _stage(members: list[str]) -> Stages:
    config = {"envs": ["Front-v0", "Hind-v0", "Switch-v0"], "budget": "smoke", "seeds": [0],
              "subpolicies": {"algos": ["ppo"], "archs": ["mlp"], "envs": ["Front-v0", "Hind-v0"]},
              "evaluation": {"episodes": 1, "final_episodes": 1}, "picker": {"terms": [1]},
              "scenarios": {"switch": {"rule": "fixed", "members": members, "envs": ["Switch-v0"]}}}
    return Stages(Config.from_dict(config), failed=lambda folder: False)


def _scenarios(raw: dict) -> dict:
    """Config ``scenarios`` as the typed config holds them (the spaces check reads those)."""
    config = {"envs": ["AntBulletEnv-v0"], "budget": "smoke", "seeds": [0], "subpolicies": {"algos": [], "archs": []},
              "evaluation": {"episodes": 1, "final_episodes": 1}, "picker": {"terms": [1]}, "scenarios": raw}
    return Config.from_dict(config).scenarios


def test_members_come_from_their_own_envs_runs() -> None:
    stage = _stage(["Front-v0:ppo-mlp/seed0", "Hind-v0:ppo-mlp/seed0"])
    assert stage.scenario_summaries(_Wildcards(env="Switch-v0", scenario="switch")) == [
        "results/Front-v0/subpolicies/ppo-mlp/seed0/summary.json",
        "results/Hind-v0/subpolicies/ppo-mlp/seed0/summary.json"]


def test_member_observation_own_reaches_the_scenario_command_and_env_leaves_it_as_it_was() -> None:
    members = ["Front-v0:ppo-mlp/seed0", "Hind-v0:ppo-mlp/seed0"]
    wildcards = _Wildcards(env="Switch-v0", scenario="switch")
    assert "member-observation" not in _stage(members).scenario_args(wildcards)  # the default: commands unchanged
    own = _stage(members)
    own.config.scenarios["switch"] = replace(own.config.scenarios["switch"], member_observation="own")
    assert own.scenario_args(wildcards).endswith(" --member-observation own")


def test_a_member_whose_spaces_differ_from_the_pickers_env_is_refused() -> None:
    specs = {name: load_spec(name) for name in ("AntBulletEnv-v0", "AntFrontLame-v0", "AntSwitchingLame-v0")}
    scenarios = {"bad": {"rule": "fixed", "envs": ["AntBulletEnv-v0"], "members": ["AntFrontLame-v0:ppo-mlp/seed0"]},
                 "good": {"rule": "fixed", "envs": ["AntSwitchingLame-v0"], "members": ["AntFrontLame-v0:ppo-mlp/seed0"]}}
    check_envs(_scenarios({"good": scenarios["good"]}), specs, ["AntFrontLame-v0"], ["ppo"])
    with pytest.raises(ScenarioError, match=r"config scenarios.bad.members\[0\]: 'AntFrontLame-v0:ppo-mlp/seed0' was "
                                            r"trained on AntFrontLame-v0, whose observation space Box\(shape=\(30,\), "
                                            r"dtype=float32\) differs from AntBulletEnv-v0's Box\(shape=\(28,\), "
                                            r"dtype=float32\), where the scenario's pickers run"):
        check_envs(_scenarios(scenarios), specs, ["AntFrontLame-v0"], ["ppo"])


@pytest.mark.parametrize("change, match", [
    (lambda c: c["scenarios"]["switching"]["members"].__setitem__(0, "AntSwitchingLame-v0:ppo-mlp/seed0"),
     r"names env 'AntSwitchingLame-v0', which trains no sub-policies here"),
    (lambda c: c["scenarios"]["switching"].update(envs=["Nowhere-v0"]), r"scenarios.switching.envs: \['Nowhere-v0'\]"),
    (lambda c: c["scenarios"].update(sim={"rule": "similar"}), r"rule 'similar' picks among sub-policies trained on "
                                                                 r"its env, but \['AntSwitchingLame-v0', 'AntIndicated-v0'\]"),
    (lambda c: c["subpolicies"].update(envs=["AntFrontLame-v0", "Lame-v9"]), r"subpolicies.envs: \['Lame-v9'\]"),
])
def test_bad_env_settings_fail_the_dag_before_any_job(tmp_path, change, match) -> None:
    config = yaml.safe_load((ROOT / "config" / "beyond-smoke.yaml").read_text())
    change(config)
    (tmp_path / "c.yaml").write_text(yaml.safe_dump(config))
    out = subprocess.run([str(SNAKEMAKE), "-s", str(ROOT / "Snakefile"), "-d", str(tmp_path), "--configfile",
                          str(tmp_path / "c.yaml"), "-n", "--quiet"], capture_output=True, text=True, cwd=ROOT,
                         timeout=120)
    assert out.returncode != 0 and re.search(match, out.stderr + out.stdout), out.stderr[-2000:]


def test_the_beyond_dag(tmp_path) -> None:
    (tmp_path / "report").symlink_to(ROOT / "report")
    out = subprocess.run([str(SNAKEMAKE), "-s", str(ROOT / "Snakefile"), "-d", str(tmp_path), "--configfile",
                          str(ROOT / "config" / "beyond-smoke.yaml"), "-n", "--quiet", "rules"],
                         capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert out.returncode == 0, out.stderr + out.stdout
    counts = dict(re.findall(r"^(\w+)\s+(\d+)$", out.stdout, re.M))
    # skills on the two lame ants only; 2 scenarios, each on its one env, x 2 variants x 2 terms x 2 picker seeds
    assert counts["subpolicies"] == "2" and counts["scenarios"] == "2"
    assert counts["pickers"] == "16" and counts["baselines_oracle"] == "2"  # the switching scenario only
    # each scenario and seed's 2 members and 2 random pickers in one batch job; random actions: picker envs x seeds
    assert counts["baselines_batch"] == "4" and "baselines_member" not in counts
    assert counts["baselines_random_actions"] == "4"
