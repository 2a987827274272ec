"""The picker stage's rules in the smoke DAG (a dry run: seconds, nothing is trained)."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

from picker.scenarios.build import ScenarioError
from picker.config import Config
from picker.workflow import Stages

ROOT = Path(__file__).resolve().parents[2]
SNAKEMAKE = Path(sys.executable).parent / "snakemake"


def test_smoke_dag_has_every_picker_stage_job(tmp_path):
    (tmp_path / "report").symlink_to(ROOT / "report")  # the report rule's templates, relative to the workdir
    out = subprocess.run([str(SNAKEMAKE), "-s", str(ROOT / "Snakefile"), "-d", str(tmp_path), "--configfile",
                          str(ROOT / "config" / "smoke.yaml"), "-n", "--quiet", "rules"],
                         capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert out.returncode == 0, out.stderr + out.stdout
    counts = dict(re.findall(r"^(\w+)\s+(\d+)$", out.stdout, re.M))
    # smoke: 2 scenarios x 2 variants x 2 terms x 2 seeds pickers; the 3 members and 2 random pickers of each
    # scenario and seed in one batch job (2 x 2), instead of 12 + 8 jobs; random actions per seed
    assert counts["scenarios"] == "2"
    assert counts["pickers"] == "16"
    assert counts["baselines_batch"] == "4"
    assert "baselines_member" not in counts and "baselines_random_picker" not in counts
    assert counts["baselines_random_actions"] == "2"


def test_batches_take_the_first_wave_and_later_waves_run_alone():
    """A later audit wave asks for some baselines only: its seeds run one job a baseline; the first wave's in
    batches, one rule per member list (a rule's outputs name its members)."""
    config = {"envs": ["Pendulum-v1"], "budget": "smoke", "seeds": [0],
              "subpolicies": {"algos": ["ppo", "sac"], "archs": ["mlp"]},
              "picker": {"seeds": [0, 1, 2, 3], "terms": [1, 6]},
              "audit": {"sequential": True, "max_seeds": 7},
              "scenarios": {"similar": {"rule": "similar"}, "differ": {"rule": "differ", "fractions": [0.5]},
                            "pair": {"rule": "fixed", "members": ["ppo-mlp/seed0", "sac-mlp/seed0"]}}}
    stages = Stages(Config.from_dict(config), failed=lambda folder: False)
    assert stages.baseline_seed_values() == ([0, 1, 2, 3], [4, 5, 6])
    assert stages.baseline_batches() == [("baselines_batch", ["similar", "differ"], ["ppo", "sac"]),
                                         ("baselines_batch_2", ["pair"], ["ppo-mlp-seed0", "sac-mlp-seed0"])]
    wildcards = _Wildcards(env="Pendulum-v1", scenario="similar", seed="0")
    assert stages.batch_seconds(wildcards) == 4 * stages.baseline_seconds(wildcards)


# ---- fixed scenarios mixing trained runs and external sub-policies ----
class _Wildcards:
    def __init__(self, **values: str) -> None:
        self.__dict__.update(values)


def _mixed_stage(members: list[str]) -> Stages:
    """The glue of a config training ppo and sac (mlp, seeds 0 and 1) with one external sub-policy, sac-zoo."""
    config = {"envs": ["Pendulum-v1"], "budget": "smoke", "seeds": [0, 1],
              "subpolicies": {"algos": ["ppo", "sac"], "archs": ["mlp"]},
              "evaluation": {"episodes": 1, "final_episodes": 1}, "picker": {"terms": [1]},
              "external": {"subpolicies": [{"name": "sac-zoo", "algo": "sac", "zip": "sac.zip"}]},
              "scenarios": {"mix": {"rule": "fixed", "members": members}}}
    return Stages(Config.from_dict(config), failed=lambda folder: False)


def test_fixed_scenario_inputs_are_exactly_its_members_summaries():
    stage = _mixed_stage(["sac-zoo", "ppo-mlp/seed1@final", "ppo-mlp/seed1@2000", "sac-mlp/seed0"])
    wildcards = _Wildcards(env="Pendulum-v1", scenario="mix")
    assert stage.scenario_summaries(wildcards) == [
        "results/Pendulum-v1/external/sac-zoo/summary.json",
        "results/Pendulum-v1/subpolicies/ppo-mlp/seed1/summary.json",
        "results/Pendulum-v1/subpolicies/sac-mlp/seed0/summary.json",
    ]
    assert stage.scenario_args(wildcards) == ("--env Pendulum-v1 --members sac-zoo ppo-mlp/seed1@final ppo-mlp/seed1@2000 "
                                              "sac-mlp/seed0")


def test_fixed_scenario_member_missing_on_this_env_is_named():
    stage = _mixed_stage(["sac-zoo", "ppo-mlp/seed0"])
    stage.external_summaries = lambda env: []  # sac-zoo configured for another env only
    with pytest.raises(ScenarioError, match=r"member 'sac-zoo' has no summary for env 'Pendulum-v1'; available there: "
                                            r"\['ppo-mlp/seed0', 'ppo-mlp/seed1', 'sac-mlp/seed0', 'sac-mlp/seed1'\]"):
        stage.scenario_summaries(_Wildcards(env="Pendulum-v1", scenario="mix"))


def test_mixed_fixed_scenario_in_the_dag_uses_safe_member_names(tmp_path):
    import yaml

    config = yaml.safe_load((ROOT / "config" / "smoke.yaml").read_text())
    config["scenarios"] = {"mix": {"rule": "fixed", "members": ["ppo-mlp/seed0", "trpo-leaky/seed1@final"]}}
    (tmp_path / "mix.yaml").write_text(yaml.safe_dump(config))
    (tmp_path / "report").symlink_to(ROOT / "report")
    out = subprocess.run([sys.executable, "-m", "snakemake", "-s", str(ROOT / "Snakefile"), "-d", str(tmp_path),
                          "--configfile", str(tmp_path / "mix.yaml"), "-n", "-p"],
                         capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert out.returncode == 0, out.stderr + out.stdout
    scenario_cmd = next(line for line in out.stdout.splitlines() if "picker scenarios --name mix" in line)
    assert scenario_cmd.split("--summaries ")[1].split(" --out")[0].split() == [
        "results/Pendulum-v1/subpolicies/ppo-mlp/seed0/summary.json",
        "results/Pendulum-v1/subpolicies/trpo-leaky/seed1/summary.json",
    ]
    members = set(re.findall(r"baselines/mix/member-([^ ]+)/seed\d+/final\.json", out.stdout))
    assert members == {"ppo-mlp-seed0", "trpo-leaky-seed1@final"}  # one path component each


def test_picker_seeds_run_the_pickers_and_baselines_not_the_subpolicies(tmp_path):
    """picker.seeds [3, 4, 5] with sub-policy seeds [0, 1]: sub-policies train on 0/1, pickers and baselines on 3-5."""
    import yaml

    config = yaml.safe_load((ROOT / "config" / "smoke.yaml").read_text())
    config["seeds"] = [0, 1]
    config["picker"]["seeds"] = [3, 4, 5]
    (tmp_path / "seeds.yaml").write_text(yaml.safe_dump(config))
    (tmp_path / "report").symlink_to(ROOT / "report")
    out = subprocess.run([str(SNAKEMAKE), "-s", str(ROOT / "Snakefile"), "-d", str(tmp_path), "--configfile",
                          str(tmp_path / "seeds.yaml"), "-n", "-p"], capture_output=True, text=True, cwd=ROOT,
                         timeout=120)
    assert out.returncode == 0, out.stderr + out.stdout
    seeds = lambda pattern: set(re.findall(pattern, out.stdout))  # noqa: E731
    assert seeds(r"subpolicies/[^/ ]+/seed(\d+)/summary\.json") == {"0", "1"}
    assert seeds(r"pickers/[^ ]+/seed(\d+)/final\.json") == {"3", "4", "5"}
    assert seeds(r"baselines/[^ ]+/seed(\d+)/final\.json") == {"3", "4", "5"}
    counts = dict(re.findall(r"^(\w+)\s+(\d+)$", out.stdout, re.M))
    n_terms, n_variants = len(config["picker"]["terms"]), len(config["picker"]["variants"])
    assert counts["pickers"] == str(2 * n_variants * n_terms * 3)  # 2 scenarios x variants x terms x 3 seeds
    assert counts["subpolicies"] == str(len(config["subpolicies"]["algos"]) * len(config["subpolicies"]["archs"]) * 2)


@pytest.mark.slow
def test_baseline_batches_of_different_member_lists_each_run_their_own(tmp_path):
    """A similar scenario of 2 members (scenarios.similar.algos) beside a differ of 3: each batch job runs with its
    own members. Only running the jobs shows it: the dry run prints the command as defined, but a job formats
    its shell string when it runs (the bug: every batch took the last batch's members, and the similar one failed
    on the differ's {output.m2})."""
    import yaml

    config = yaml.safe_load((ROOT / "config" / "smoke.yaml").read_text())
    config["seeds"] = [0]
    config["subpolicies"]["archs"] = ["mlp"]
    config["picker"]["seeds"] = [0]
    config["scenarios"]["similar"] = {"rule": "similar", "algos": ["ppo", "trpo"]}
    (tmp_path / "algos.yaml").write_text(yaml.safe_dump(config))
    (tmp_path / "report").symlink_to(ROOT / "report")
    base = "results/Pendulum-v1/baselines"
    targets = [f"{base}/similar/member-trpo/seed0/final.json", f"{base}/differ/member-sac/seed0/final.json"]
    out = subprocess.run([str(SNAKEMAKE), "-s", str(ROOT / "Snakefile"), "-d", str(tmp_path), "--configfile",
                          str(tmp_path / "algos.yaml"), "--cores", "2", *targets], capture_output=True, text=True,
                         cwd=ROOT, timeout=900)
    assert out.returncode == 0, out.stderr[-3000:] + out.stdout[-3000:]
    for scenario, members in (("similar", {"ppo", "trpo"}), ("differ", {"ppo", "trpo", "sac"})):
        made = {p.parent.parent.name.removeprefix("member-") for p in (tmp_path / base / scenario).glob("member-*/seed0/final.json")}
        assert made == members, (scenario, made)
