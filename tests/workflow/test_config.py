"""Bad configs fail at validation, before any job, naming the key, the value and what is accepted."""

import copy
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

import picker.envspec
from picker.config import ConfigError, check_config

ROOT = Path(__file__).resolve().parents[2]
CONFIGS = sorted((ROOT / "config").glob("*.yaml"))


def load(name="config.yaml"):
    return yaml.safe_load((ROOT / "config" / name).read_text())


@pytest.mark.parametrize("path", [p for p in CONFIGS if p.name != "external.yaml"], ids=lambda p: p.name)
def test_shipped_configs_are_valid(path):
    check_config(yaml.safe_load(path.read_text()), str(path))


@pytest.mark.parametrize(
    "mutate, expected",
    [
        (lambda c: c["subpolicies"].update(algos=["ppo", "dqn"]),
         r"subpolicies\.algos\.1: 'dqn' is not one of .*accepted: \['ppo', 'trpo', 'sac', 'a2c', 'ddpg', 'td3', 'tqc'\]"),
        (lambda c: c["subpolicies"].update(archs=["cnn"]), r"subpolicies\.archs\.0: 'cnn' is not one of .*'mlp', 'leaky'"),
        (lambda c: c.update(envs=["Walker-v9"]), r"'Walker-v9', which has no spec in envs/; known environments: AntBulletEnv-v0, .*Pendulum-v1"),
        (lambda c: c.update(seeds=[]), r"seeds: \[\] should be non-empty"),
        (lambda c: c["picker"].update(seeds=[0, -1]), r"picker\.seeds\.1: -1 is less than the minimum of 0"),
        (lambda c: c["picker"].update(seeds=[2, 2]), r"picker\.seeds: \[2, 2\] has non-unique elements"),
        (lambda c: c.update(budget="huge"), r"budget: 'huge' is not one of .*'smoke', 'quick', 'paper'"),
        (lambda c: c["picker"].update(terms=[0, 6]), r"picker\.terms\.0: 0 is less than the minimum of 1"),
        (lambda c: c["evaluation"].update(episodes=0), r"evaluation\.episodes: 0 is less than the minimum of 1"),
        (lambda c: c.update(threads=0), r"threads: 0 is less than the minimum of 1"),
        (lambda c: c["scenarios"]["differ"].update(fractions=[0.5]), r"scenarios\.differ: fractions \[0\.5\] must have .* = 2 entries"),
        (lambda c: c["scenarios"]["differ"].update(fractions=[1.5, 0.2]),
         r"scenarios\.differ\.fractions\.0: 1\.5 is greater than or equal to the maximum of 1"),
        (lambda c: c["scenarios"].update(mine={"rule": "fixed", "members": ["nobody"]}), r"members \['nobody'\] are not configured external sub-policies"),
        (lambda c: c["scenarios"].update(mine={"rule": "fixed", "members": ["a2c-mlp/seed0"]}),
         r"scenarios\.mine\.members\[0\]: 'a2c-mlp/seed0' names algo 'a2c', which is not trained by this config; subpolicies\.algos: \['ppo', 'trpo', 'sac'\]"),
        (lambda c: c["scenarios"].update(mine={"rule": "fixed", "members": ["ppo-mlp/seed0", "sac-cnn/seed1"]}),
         r"scenarios\.mine\.members\[1\]: 'sac-cnn/seed1' names arch 'cnn', .*; subpolicies\.archs: \['mlp', 'leaky'\]"),
        (lambda c: c["scenarios"].update(mine={"rule": "fixed", "members": ["ppo-mlp/seed7@final"]}),
         r"'ppo-mlp/seed7@final' names seed 7, which is not trained by this config; seeds: \[0\]"),
        (lambda c: c["scenarios"].update(mine={"rule": "fixed", "members": ["ppo-mlp/seed0@latest"]}),
         r"scenarios\.mine\.members\[0\]: 'ppo-mlp/seed0@latest' has selector '@latest'; accepted: '@best' \(default\), '@final' or '@<step>'"),
        (lambda c: c["scenarios"].update(mine={"rule": "fixed", "members": ["ppo-mlp/seed0", "ppo-mlp/seed0@best"]}),
         r"scenarios\.mine: members 'ppo-mlp/seed0' and 'ppo-mlp/seed0@best' name the same checkpoint"),
        (lambda c: c.update(external={"subpolicies": [{"name": "ppo-mlp-seed0", "algo": "ppo", "zip": "x.zip"}]})
         or c["scenarios"].update(mine={"rule": "fixed", "members": ["ppo-mlp-seed0", "ppo-mlp/seed0"]}),
         r"members 'ppo-mlp-seed0' and 'ppo-mlp/seed0' get the same member name 'ppo-mlp-seed0'"),
        (lambda c: c["scenarios"]["similar"].update(algos=["ppo", "a2c"]),
         r"config scenarios\.similar\.algos is \['ppo', 'a2c'\], which names \['a2c'\], not trained by this config; "
         r"accepted: 2 or more of subpolicies\.algos \['ppo', 'trpo', 'sac'\]"),
        (lambda c: c["scenarios"]["similar"].update(algos=["ppo"]),
         r"config scenarios\.similar\.algos is \['ppo'\]: .*needs at least 2 algos; accepted: 2 or more of "
         r"subpolicies\.algos \['ppo', 'trpo', 'sac'\]"),
        (lambda c: c["scenarios"]["similar"].update(algos=[]), r"config scenarios\.similar\.algos is \[\]: .*at least 2"),
        (lambda c: c["scenarios"]["similar"].update(algos=["ppo", "trpo", "ppo"]),
         r"config scenarios\.similar\.algos is \['ppo', 'trpo', 'ppo'\], which lists \['ppo'\] more than once; list "
         r"each algo once"),
        (lambda c: c["scenarios"].update(mine={"rule": "fixed", "members": ["ppo-mlp/seed0"], "algos": ["ppo", "trpo"]}),
         r"config scenarios\.mine\.algos is \['ppo', 'trpo'\], but rule 'fixed' names its members .*accepted by the "
         r"rules \['similar', 'differ'\]"),
        (lambda c: c["scenarios"]["differ"].update(algos=["ppo", "trpo"]),
         r"config scenarios\.differ: fractions \[0\.5, 0\.275\] must have len\(scenarios\.differ\.algos\) - 1 = 1 "
         r"entries \(one per algo after the leading one; scenarios\.differ\.algos: \['ppo', 'trpo'\]\)"),
        (lambda c: c["scenarios"]["similar"].update(algos="ppo trpo"),
         r"scenarios\.similar\.algos: 'ppo trpo' is not of type 'array'"),
    ],
    ids=["algo", "arch", "env", "seeds", "picker-seeds-negative", "picker-seeds-repeated", "budget", "term", "episodes", "threads", "fractions", "fractions-above-1", "fixed-member",
         "fixed-trained-algo", "fixed-trained-arch", "fixed-trained-seed", "fixed-selector", "fixed-duplicate",
         "fixed-name-clash", "algos-untrained", "algos-one", "algos-empty", "algos-repeated", "algos-on-fixed",
         "algos-differ-fractions", "algos-not-a-list"],
)
def test_bad_values_are_named(mutate, expected):
    config = copy.deepcopy(load())
    mutate(config)
    with pytest.raises(ConfigError, match=expected):
        check_config(config)


def test_schema_algo_enums_are_the_algos_the_package_knows():
    """Every place the schema lists algorithms lists picker.envspec.ALGOS, in order."""
    schema = yaml.safe_load((ROOT / "workflow" / "schemas" / "config.schema.yaml").read_text())
    props = schema["properties"]
    enums = {
        "subpolicies.algos": props["subpolicies"]["properties"]["algos"]["items"]["enum"],
        "budgets.subpolicy": props["budgets"]["properties"]["subpolicy"]["propertyNames"]["enum"],
        "external.subpolicies[].algo": props["external"]["properties"]["subpolicies"]["items"]["properties"]["algo"]["enum"],
    }
    for where, enum in enums.items():
        assert tuple(enum) == picker.envspec.ALGOS, where


def test_new_algos_pass_the_config_check():
    config = copy.deepcopy(load("smoke.yaml"))
    config["subpolicies"]["algos"] = list(picker.envspec.ALGOS)
    config["budgets"] = {"subpolicy": {"tqc": {"timesteps": 300}}}
    config["scenarios"] = {"mix": {"rule": "fixed", "members": ["a2c-mlp/seed0", "td3-leaky/seed1", "tqc-mlp/seed0@final"]}}
    check_config(config)


def test_fixed_scenario_may_mix_trained_and_external_members():
    config = copy.deepcopy(load())
    config["seeds"] = [0, 1]
    config["external"] = {"subpolicies": [{"name": "sac-zoo", "algo": "sac", "zip": "x.zip"}]}
    config["scenarios"]["mix"] = {"rule": "fixed", "members": ["ppo-mlp/seed0", "sac-zoo", "trpo-leaky/seed1@final",
                                                               "ppo-mlp/seed1@40000"]}
    check_config(config)


def test_non_positive_budget_in_env_spec_is_named(tmp_path, monkeypatch):
    spec = yaml.safe_load((ROOT / "envs" / "Pendulum-v1.yaml").read_text())
    spec["budgets"]["quick"]["subpolicy"]["sac"]["timesteps"] = 0
    (tmp_path / "Pendulum-v1.yaml").write_text(yaml.safe_dump(spec))
    monkeypatch.setattr(picker.envspec, "ENVS_DIR", tmp_path)
    config = load()
    config["envs"] = ["Pendulum-v1"]
    with pytest.raises(ConfigError, match=r"budgets\.quick\.subpolicy\.sac\.timesteps = 0; must be a positive integer"):
        check_config(config)


def test_snakemake_refuses_a_bad_config_before_any_job(tmp_path):
    """The whole path a user takes: snakemake -n with a bad --config fails, listing the accepted values."""
    snakemake = Path(sys.executable).with_name("snakemake")
    if not snakemake.exists():
        snakemake = shutil.which("snakemake")
    result = subprocess.run([str(snakemake), "-n", "--config", "envs=[Nope-v0]"], cwd=ROOT, capture_output=True,
                            text=True, timeout=300)
    assert result.returncode != 0
    assert "'Nope-v0', which has no spec in envs/; known environments" in result.stdout + result.stderr
    assert "subpolicies" not in result.stdout  # failed at parse time, no job was scheduled


@pytest.mark.parametrize("path", sorted((ROOT / "config").glob("*.yaml")), ids=lambda p: p.name)
def test_check_config_fills_the_defaults_snakemake_validate_fills(path: Path) -> None:
    """The schema runs once (check_config), and fills into the config exactly what Snakemake's validate() filled
    when it ran a second time: the resolved config, and so every recorded config sha256, are unchanged."""
    import copy

    from snakemake.utils import validate

    from picker.config import SCHEMA_PATH

    ours = yaml.safe_load(path.read_text())
    check_config(ours, str(path))
    theirs = yaml.safe_load(path.read_text())
    validate(theirs, str(SCHEMA_PATH))
    assert ours == theirs
    again = copy.deepcopy(ours)
    check_config(again)
    assert again == ours  # filling is idempotent: the config job's second check changes nothing


def test_the_typed_config_applies_every_default_once() -> None:
    from picker.config import Config

    config = yaml.safe_load((ROOT / "config" / "smoke.yaml").read_text())
    del config["stats"], config["picker"]["variants"], config["evaluation"]["final_seed"]
    check_config(config)
    typed = Config.from_dict(config)
    assert typed.evaluation.final_seed == 2_000_000 and typed.picker_seeds == (0, 1)
    assert typed.stats["bootstrap_reps"] == 2000 and typed.stats["claims"]["oracle_share"] == 0.8
    assert {n: (v.update, v.observe) for n, v in typed.variants.items()} == {"paper": ("paper", "current")}
    assert typed.scenarios["differ"].envs == ("Pendulum-v1",) and typed.scenarios["differ"].paper_role == "differ"
    assert "stats" not in config  # the recorded dict is not widened: a missing section stays missing
