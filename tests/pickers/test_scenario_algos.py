"""Config ``scenarios.<name>.algos`` (issue 45): a similar or differ scenario drawing its members from some of the
trained algos only, every arch and seed of each; absent, every one of ``subpolicies.algos``, as before.

The checkpoints are conftest.pendulum_summaries': bests ppo -100 (seed 1), trpo -300, sac -500."""

from __future__ import annotations

import copy
import json
from pathlib import Path

import pytest
import yaml

from picker.config import Config, check_config
from picker.scenarios import build as sc
from picker.scenarios.cli import main as sc_main
from picker.workflow import Stages

ROOT = Path(__file__).resolve().parents[2]


class _Wildcards:
    def __init__(self, **values: str) -> None:
        self.__dict__.update(values)


def _pick(members):
    return {m["name"]: (m["seed"], m["step"], m["mean"]) for m in members}


def test_similar_of_two_algos_takes_the_lower_of_their_two_bests(pendulum_summaries):
    target, members = sc.build_similar(sc.candidates(pendulum_summaries), ["ppo", "trpo"])
    assert target == -300.0  # trpo's best; sac's -500 no longer sets it
    assert _pick(members) == {"ppo": (1, 2000, -250.0), "trpo": (0, 3000, -300.0)}


def test_differ_of_two_algos_has_one_fraction(pendulum_summaries):
    lead, members = sc.build_differ(sc.candidates(pendulum_summaries), ["trpo", "sac"], [3.0])
    assert lead == -300.0  # trpo leads sac (-500): its best, and sac near 3 x -300 = -900
    assert _pick(members) == {"trpo": (0, 3000, -300.0), "sac": (1, 2000, -900.0)}


def test_the_record_says_what_it_drew_from_only_when_given_its_own_algos(pendulum_summaries):
    summaries = [str(p) for p in pendulum_summaries]
    plain = sc.build("similar", "similar", summaries, ["ppo", "trpo", "sac"])
    assert "algos" not in plain and "subpolicy_algos" not in plain  # the record of today, key for key
    own = sc.build("similar", "similar", summaries, ["ppo", "trpo"], subpolicy_algos=["ppo", "trpo", "sac"])
    assert (own["algos"], own["subpolicy_algos"]) == (["ppo", "trpo"], ["ppo", "trpo", "sac"])
    assert [m["name"] for m in own["members"]] == ["ppo", "trpo"]


def test_cli_records_the_algos_beside_the_members(tmp_path, pendulum_summaries):
    out = tmp_path / "differ.json"
    assert sc_main(["--name", "differ", "--rule", "differ", "--algos", "ppo", "trpo", "--subpolicy-algos", "ppo",
                    "trpo", "sac", "--fractions", "3.0", "--summaries", *map(str, pendulum_summaries),
                    "--out", str(out)]) == 0
    record = json.loads(out.read_text())
    assert [m["name"] for m in record["members"]] == ["ppo", "trpo"]
    assert (record["algos"], record["subpolicy_algos"]) == (["ppo", "trpo"], ["ppo", "trpo", "sac"])


# ---- the workflow: which summaries, which command, which members ----
def _raw(**scenarios: dict) -> dict:
    smoke = yaml.safe_load((ROOT / "config" / "smoke.yaml").read_text())
    return {"envs": ["Pendulum-v1"], "budget": "smoke", "seeds": [0, 1], "evaluation": smoke["evaluation"],
            "subpolicies": {"algos": ["ppo", "trpo", "sac"], "archs": ["mlp", "leaky"]},
            "picker": {"seeds": [0, 1], "terms": [1, 6]}, "scenarios": scenarios}


def _stages(raw: dict) -> Stages:
    return Stages(Config.from_dict(check_config(copy.deepcopy(raw))), failed=lambda folder: False)


def _summaries(algos, seeds=(0, 1)):
    return [f"results/Pendulum-v1/subpolicies/{a}-{r}/seed{s}/summary.json" for a in algos for r in ("mlp", "leaky")
            for s in seeds]


SUBSET = {"similar": {"rule": "similar", "algos": ["ppo", "trpo"]},
          "differ": {"rule": "differ", "fractions": [0.5, 0.275]}}


def test_a_scenario_with_algos_chooses_from_their_runs_alone():
    stages = _stages(_raw(**SUBSET))
    similar, differ = (_Wildcards(env="Pendulum-v1", scenario=name) for name in ("similar", "differ"))
    assert stages.scenario_summaries(similar) == _summaries(("ppo", "trpo"))  # every arch and seed of each
    assert stages.scenario_summaries(differ) == _summaries(("ppo", "trpo", "sac"))
    assert stages.scenario_args(similar) == "--algos ppo trpo --subpolicy-algos ppo trpo sac"
    assert stages.scenario_args(differ) == "--algos ppo trpo sac --fractions 0.5 0.275"  # as without the key
    assert stages.scenario_members("similar") == ["ppo", "trpo"]
    # the batch rules group scenarios by their members: the two scenarios now have different ones
    assert stages.baseline_batches() == [("baselines_batch", ["similar"], ["ppo", "trpo"]),
                                         ("baselines_batch_2", ["differ"], ["ppo", "trpo", "sac"])]
    members = [f["member"] for kind, f in stages.seeded_runs([0]) if kind == "member" and f["scenario"] == "similar"]
    assert members == ["ppo", "trpo"]


def test_a_differ_with_algos_passes_their_fractions():
    stages = _stages(_raw(differ={"rule": "differ", "algos": ["sac", "ppo"], "fractions": [0.5]}))
    assert stages.scenario_args(_Wildcards(env="Pendulum-v1", scenario="differ")) == (
        "--algos sac ppo --subpolicy-algos ppo trpo sac --fractions 0.5")  # members in the order given
    assert stages.scenario_members("differ") == ["sac", "ppo"]


def test_without_the_key_the_config_records_none_and_draws_from_every_algo():
    raw = _raw(similar={"rule": "similar"}, differ={"rule": "differ", "fractions": [0.5, 0.275]})
    assert "algos" not in check_config(copy.deepcopy(raw))["scenarios"]["similar"]  # results/config.json's bytes
    stages = _stages(raw)
    assert stages.config.scenarios["similar"].algos == ()
    assert stages.scenario_args(_Wildcards(env="Pendulum-v1", scenario="similar")) == "--algos ppo trpo sac"


def test_per_seed_member_sets_share_the_scenarios_algos():
    stages = _stages(_raw(per_seed=True, **SUBSET))
    assert list(stages.config.scenarios) == ["similar-s0", "similar-s1", "differ-s0", "differ-s1"]
    for seed in (0, 1):
        wildcards = _Wildcards(env="Pendulum-v1", scenario=f"similar-s{seed}")
        assert stages.config.scenarios[f"similar-s{seed}"].algos == ("ppo", "trpo")
        assert stages.scenario_summaries(wildcards) == _summaries(("ppo", "trpo"), seeds=(seed,))
        assert stages.scenario_args(wildcards) == "--algos ppo trpo --subpolicy-algos ppo trpo sac"
        assert stages.scenario_members(f"similar-s{seed}") == ["ppo", "trpo"]
        assert stages.scenario_summaries(_Wildcards(env="Pendulum-v1", scenario=f"differ-s{seed}")) == _summaries(
            ("ppo", "trpo", "sac"), seeds=(seed,))


@pytest.mark.parametrize("algos", [["ppo", "trpo", "sac"], ["sac", "ppo", "trpo"]])
def test_every_trained_algo_given_is_no_subset(algos):
    """The key with every trained algo: accepted, recorded (the config names it), members in its order."""
    stages = _stages(_raw(similar={"rule": "similar", "algos": algos}))
    assert stages.scenario_members("similar") == algos
