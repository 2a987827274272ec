"""The oracle baseline picks the member of the condition the observation's indicator shows."""

from __future__ import annotations

import dataclasses

import gymnasium as gym
import numpy as np
import pytest

from picker.baselines.evaluate import oracle_chooser, spec_indicators
from picker.pickers.env import PickerEnv, PickerError
from picker.pickers.learner import evaluate
from picker.envspec import load_spec
from picker_helpers import LineEnv, constant_policy


def test_the_oracle_reads_the_indicator_at_the_end_of_the_observation() -> None:
    spec = load_spec("AntSwitchingLame-v0")
    assert spec_indicators(spec) == [[1.0, 0.0], [0.0, 1.0]]
    choose = oracle_chooser(spec, 2)
    body = np.zeros(28, np.float32)
    assert choose(np.concatenate([body, [1.0, 0.0]])) == 0
    assert choose(np.concatenate([body, [0.0, 1.0]])) == 1
    with pytest.raises(PickerError, match=r"observation tail \[0.0, 0.0\] matches no indicator"):
        choose(np.concatenate([body, [0.0, 0.0]]))


def test_the_oracle_needs_one_member_per_condition_and_a_switching_env() -> None:
    with pytest.raises(PickerError, match="has 2 conditions but the scenario 3 members"):
        oracle_chooser(load_spec("AntSwitchingLame-v0"), 3)
    with pytest.raises(PickerError, match="no wrapper with 'conditions'"):
        oracle_chooser(load_spec("AntFrontLame-v0"), 2)


@pytest.mark.slow
def test_on_the_switching_ant_the_oracle_follows_the_switch() -> None:
    spec = load_spec("AntSwitchingLame-v0")
    # the spec's wrapper with a switch every 5 steps: an ant under constant zero torques falls within ~20 steps
    every = 5
    wrappers = tuple(dict(w, kwargs=dict(w["kwargs"], every=every)) if "conditions" in w.get("kwargs", {}) else w
                     for w in spec.wrappers)
    spec = dataclasses.replace(spec, wrappers=wrappers)
    probe = spec.make()
    members = [constant_policy(f"m{i}", 0.0, probe) for i in range(2)]
    env = PickerEnv(spec.make(), members, 1)
    ev = evaluate(env, oracle_chooser(spec, 2), episodes=1, seed=0)
    length = int(ev.lengths[0])
    assert length > 2 * every  # long enough to see both conditions
    # condition (t // every) % 2 at step t: member 0 gets the even blocks of `every` steps, member 1 the odd ones
    expected0 = sum(min(every, length - start) for start in range(0, length, 2 * every))
    assert ev.env_steps.tolist() == [expected0, length - expected0]


class _Conditions(gym.Wrapper):
    """LineEnv whose info reports condition (t // 3) % 2 for the next step (as picker.wrappers.SwitchingJoints)."""

    def reset(self, **kwargs):
        self.t = 0
        obs, info = self.env.reset(**kwargs)
        return obs, {**info, "condition": 0}

    def step(self, action):
        out = self.env.step(action)
        self.t += 1
        return (*out[:4], {**out[4], "condition": (self.t // 3) % 2})


def test_an_evaluation_measures_how_often_the_pick_is_the_conditions_member() -> None:
    members = [constant_policy(f"m{i}", 0.5, LineEnv()) for i in range(2)]
    env = PickerEnv(_Conditions(LineEnv(length=12)), members, 1)
    always_first = evaluate(env, lambda obs: 0, episodes=2, seed=0)
    np.testing.assert_allclose(always_first.condition_match, [0.5, 0.5])  # steps 0-2, 6-8 of 12 are condition 0
    follows = [0] * 3 + [1] * 3
    steps = iter(range(10**6))
    ev = evaluate(env, lambda obs: follows[next(steps) % 6], episodes=2, seed=0)
    np.testing.assert_allclose(ev.condition_match, [1.0, 1.0])
    assert evaluate(PickerEnv(LineEnv(), members, 1), lambda obs: 0, 1, 0).condition_match is None
