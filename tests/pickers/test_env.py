"""PickerEnv: holds a choice for k steps, stops at episode ends, counts steps, rejects bad input."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

from picker.pickers.env import PickerEnv, PickerError
from picker_helpers import LineEnv, constant_policy


class ActionRecorder(gym.Wrapper):
    """Remembers every action the sub-policies sent to the env."""

    def __init__(self, env: gym.Env) -> None:
        super().__init__(env)
        self.actions: list[float] = []

    def step(self, action):
        self.actions.append(float(action[0]))
        return self.env.step(action)


def make(term: int, length: int = 20) -> tuple[PickerEnv, ActionRecorder]:
    base = ActionRecorder(LineEnv(length=length))
    members = [constant_policy("down", -0.5, base), constant_policy("up", 0.5, base)]
    return PickerEnv(base, members, term), base


def test_holds_choice_for_exactly_k_steps():
    env, recorder = make(term=3)
    env.reset(seed=0)
    _, reward, terminated, truncated, info = env.step(1)
    assert info["steps"] == 3 and recorder.actions == [0.5, 0.5, 0.5]
    assert reward == pytest.approx(1.5)  # undiscounted sum of three +0.5 rewards
    assert info["discounted_reward"] == pytest.approx(0.5 * (1 + 0.99 + 0.99**2))
    env.step(0)
    assert recorder.actions[3:] == [-0.5, -0.5, -0.5]
    assert not (terminated or truncated)


def test_episode_end_mid_term_and_counts_sum_to_steps():
    env, recorder = make(term=6, length=20)
    env.reset(seed=0)
    steps, done, actions = [], False, [0, 1, 1, 0]
    for action in actions:
        _, _, terminated, truncated, info = env.step(action)
        steps.append(info["steps"])
        done = terminated or truncated
    assert steps == [6, 6, 6, 2] and done  # the fourth term is cut by the 20-step limit
    assert env.counts.tolist() == [6 + 2, 12]
    assert env.counts.sum() == len(recorder.actions) == 20


@pytest.mark.parametrize("term", [0, -1, 1.5, True])
def test_bad_term_is_rejected(term):
    base = LineEnv()
    with pytest.raises(PickerError, match="picking term"):
        PickerEnv(base, [constant_policy("up", 1.0, base)], term)


def test_member_with_other_action_space_is_rejected():
    base = LineEnv()
    other = LineEnv()
    other.action_space = gym.spaces.Box(-1.0, 1.0, (2,), np.float32)
    wrong = constant_policy("wide", 0.0, other)
    with pytest.raises(PickerError, match="'wide'.*same shape"):
        PickerEnv(base, [constant_policy("up", 1.0, base), wrong], 1)


def test_member_with_other_observation_space_is_rejected():
    base = LineEnv()
    other = LineEnv()
    other.observation_space = gym.spaces.Box(-1.0, 1.0, (5,), np.float32)
    member = constant_policy("blind", 0.0, other)
    member.action_space = base.action_space
    with pytest.raises(PickerError, match="'blind' reads observations of shape"):
        PickerEnv(base, [member], 1)


def test_action_out_of_range():
    env, _ = make(term=1)
    env.reset(seed=0)
    with pytest.raises(PickerError, match="out of range"):
        env.step(2)
