"""A scenario's ``member_observation: own`` (picker/pickers/train.py, own_observation and load_members): a member
trained on another env sees the observation that env gave it, the switching task's indicator replaced by its own
constant one or dropped; ``env`` (the default) leaves every member on this env's observation."""

from __future__ import annotations

import json

import numpy as np
import pytest

from picker.envspec import load_spec
from picker.pickers.env import PickerError
from picker.pickers.train import load_members, own_observation
from picker.subpolicy import algo_class

BODY = np.arange(28, dtype=np.float32)


def view_of(env: str, trained_on: str):
    return own_observation(load_spec(env), load_spec(trained_on))


def test_a_lame_skill_on_the_switching_ant_sees_its_own_indicator_whatever_the_condition():
    for trained_on, own in (("AntFrontLame-v0", [1, 0]), ("AntHindLame-v0", [0, 1])):
        view, says = view_of("AntSwitchingLame-v0", trained_on)
        for shown in ([1, 0], [0, 1]):
            seen = view(np.concatenate([BODY, shown]).astype(np.float32))
            assert seen.dtype == np.float32 and seen[:28].tolist() == BODY.tolist() and seen[28:].tolist() == own
        assert f"its own indicator {[float(v) for v in own]} ({trained_on})" in says


def test_on_the_indicated_healthy_ant_and_with_no_indicator_to_replace():
    view, _ = view_of("AntIndicated-v0", "AntHindLame-v0")  # the synergy scenario: [0, 0] becomes the skill's [0, 1]
    assert view(np.concatenate([BODY, [0, 0]]).astype(np.float32))[28:].tolist() == [0, 1]
    view, says = view_of("AntFrontLame-v0", "AntFrontLame-v0")
    assert view is None and "the one it was trained on" in says
    assert view_of("AntBulletEnv-v0", "AntFrontLame-v0")[0] is None  # this env shows no indicator
    view, says = view_of("AntSwitchingLame-v0", "AntBulletEnv-v0")  # trained without one: the entries are dropped
    assert view(np.concatenate([BODY, [0, 1]]).astype(np.float32)).tolist() == BODY.tolist()
    assert "without its 2 indicator entries" in says
    assert view_of("AntSwitchingLameRandom-v0", "AntSwitchingLame-v0")[0] is None  # it saw varying indicators too


def test_an_indicator_of_another_width_is_refused_naming_both_envs(tmp_path):
    spec = load_spec("AntFrontLame-v0")
    wider = type(spec)(**{**spec.__dict__, "name": "AntWide-v0",
                          "wrappers": ({**spec.wrappers[0], "kwargs": {**spec.wrappers[0]["kwargs"], "indicator": [1, 0, 0]}},)})
    with pytest.raises(PickerError, match=r"AntWide-v0 appends a 3-entry indicator, AntSwitchingLame-v0 a 2-entry one"):
        own_observation(load_spec("AntSwitchingLame-v0"), wider)


@pytest.mark.parametrize("choice", ["env", "own"])
def test_load_members_applies_the_scenarios_choice_and_records_what_each_member_sees(tmp_path, choice):
    env = load_spec("AntSwitchingLame-v0").make()
    path = tmp_path / "front.zip"
    algo_class("ppo")("MlpPolicy", env, seed=0, device="cpu").save(path)
    env.close()
    record = {"source": "trained", "algo": "ppo", "arch": "mlp", "seed": 0, "step": 0, "checkpoint": str(path),
              "normalization": None, "time_feature": None, "returns": [0.0], "mean": 0.0, "std": 0.0,
              "name": "front", "source_env": "AntFrontLame-v0"}
    scenario = tmp_path / "switching.json"
    scenario.write_text(json.dumps({"name": "switching", "rule": "fixed", "members": [record],
                                    "member_observation": choice}))
    _, (member,) = load_members(scenario, load_spec("AntSwitchingLame-v0"))
    front, hind = (np.concatenate([BODY / 28, shown]).astype(np.float32) for shown in ([1, 0], [0, 1]))
    same = np.array_equal(member.act(front), member.act(hind))
    assert same == (choice == "own")  # own: the hind condition's indicator is hidden from the front skill
    assert ("observes" in member.info) == (choice == "own")
