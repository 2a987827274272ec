"""``PickerEnv``: the environment as the picker sees it.

One picker action names a sub-policy; the wrapper lets that sub-policy act for ``term``
environment steps (the paper's *picking term*), or until the episode ends, and returns
the undiscounted sum of the rewards (the paper's transition reward). ``info`` also holds
the discounted sum and the number of environment steps taken, which the SMDP update needs,
and how many environment steps each sub-policy acted.

Each sub-policy preprocesses the raw observation itself (:meth:`picker.subpolicy.SubPolicy.act`),
so members trained with different normalisation or wrappers can share one environment.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import gymnasium as gym
import numpy as np

from picker.subpolicy import SubPolicy


class PickerError(ValueError):
    """A picker input that cannot be used (bad term, mismatched action spaces, ...)."""


def check_members(members: Sequence[SubPolicy], action_space: gym.Space, source: str = "members",
                  observation_space: gym.Space | None = None) -> None:
    """Raise :class:`PickerError` unless every member acts in ``action_space`` (a Box of the same shape and bounds)
    and, if ``observation_space`` is given, reads observations of that size (plus one with a time feature)."""
    if not members:
        raise PickerError(f"{source}: a picker needs at least one sub-policy, got none")
    if not isinstance(action_space, gym.spaces.Box):
        raise PickerError(f"{source}: the environment's action space {action_space} is not a Box; "
                          "sub-policies are continuous-control policies")
    for member in members:
        space = member.action_space
        policy_space = getattr(member.policy, "action_space", space)
        for label, other in (("action_space", space), ("policy's action space", policy_space)):
            if not isinstance(other, gym.spaces.Box) or other.shape != action_space.shape:
                raise PickerError(f"{source}: sub-policy {member.name!r} has {label} {other}, "
                                  f"but the environment's is {action_space}; they must have the same shape")
        if not (np.allclose(space.low, action_space.low) and np.allclose(space.high, action_space.high)):
            raise PickerError(f"{source}: sub-policy {member.name!r} acts in {space}, the environment in {action_space}; "
                              "bounds must match")
        policy_obs = getattr(member.policy, "observation_space", None)
        if observation_space is not None and policy_obs is not None:
            expected = int(np.prod(observation_space.shape)) + (1 if member.time_feature is not None else 0)
            if int(np.prod(policy_obs.shape)) != expected:
                raise PickerError(f"{source}: sub-policy {member.name!r} reads observations of shape {policy_obs.shape}, "
                                  f"but the environment gives {observation_space.shape}"
                                  f"{' plus a time feature' if member.time_feature is not None else ''}")


class PickerEnv(gym.Env):
    """A gymnasium env whose actions are sub-policies, each held for ``term`` environment steps.

    Args:
        env: the environment the sub-policies were trained on (raw observations; each
            sub-policy applies its own normalisation / time feature).
        members: the sub-policies; action ``i`` runs ``members[i]``.
        term: the picking term k >= 1, environment steps per picker decision.
        gamma: discount used for ``info["discounted_reward"]`` (sum of gamma^i r_i inside the term).

    ``step`` returns ``(obs, reward, terminated, truncated, info)`` with ``reward`` the undiscounted
    sum of the term's rewards and ``info`` holding ``steps`` (environment steps taken, < term only
    when the episode ended), ``discounted_reward``, ``member`` (the action) and ``episode_steps``.
    ``counts`` accumulates environment steps per member since construction (or :meth:`reset_counts`).
    """

    metadata: dict[str, Any] = {"render_modes": []}

    def __init__(self, env: gym.Env, members: Sequence[SubPolicy], term: int, gamma: float = 0.99) -> None:
        if not isinstance(term, (int, np.integer)) or isinstance(term, bool) or term < 1:
            raise PickerError(f"picking term {term!r} is invalid; it must be an integer >= 1 (environment steps per decision)")
        check_members(members, env.action_space, observation_space=env.observation_space)
        self.env = env
        self.members = list(members)
        self.term = int(term)
        self.gamma = float(gamma)
        self.action_space = gym.spaces.Discrete(len(self.members))
        self.observation_space = env.observation_space
        self.names = [m.name for m in self.members]
        self.counts = np.zeros(len(self.members), dtype=np.int64)
        #: env steps whose member was the one of the condition they ran under (members[i] for condition i),
        #: and env steps under a known condition: for envs that report ``info["condition"]`` (picker/wrappers.py)
        self.matched_steps = 0
        self.condition_steps = 0
        self._obs: np.ndarray | None = None
        self._condition: int | None = None  # the condition the next env step runs under, if the env says
        self._t = 0  # environment steps since reset, for members with a time feature
        #: when a list, every env step appends (reward, condition it ran under or -1): a traced evaluation's record
        self.step_log: list[tuple[float, int]] | None = None
        #: resets so far: a bullet env's first reset starts ~1e-7 away from its later resets with the same seed (it
        #: builds the scene), so a replay of an evaluation must know whether the env had been reset before
        self.resets = 0

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict[str, Any]]:
        obs, info = self.env.reset(seed=seed, options=options)
        self.resets += 1
        self._obs, self._t = obs, 0
        self._condition = info.get("condition")
        return obs, info

    def reset_counts(self) -> np.ndarray:
        """Return the per-member step counts so far and start counting from zero."""
        counts, self.counts = self.counts, np.zeros_like(self.counts)
        return counts

    def step(self, action: int) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        if self._obs is None:
            raise RuntimeError("PickerEnv.step called before reset")
        index = int(action)
        if not 0 <= index < len(self.members):
            raise PickerError(f"picker action {action!r} out of range; accepted: 0..{len(self.members) - 1} ({self.names})")
        member, env, obs = self.members[index], self.env, self._obs
        total, discounted, scale = 0.0, 0.0, 1.0
        terminated = truncated = False
        steps = 0
        info: dict[str, Any] = {}
        while steps < self.term:
            if self._condition is not None:
                self.condition_steps += 1
                self.matched_steps += int(self._condition == index)
            obs, reward, terminated, truncated, info = env.step(member.act(obs, self._t))
            if self.step_log is not None:
                self.step_log.append((float(reward), -1 if self._condition is None else int(self._condition)))
            self._condition = info.get("condition")
            steps += 1
            self._t += 1
            total += float(reward)
            discounted += scale * float(reward)
            scale *= self.gamma
            if terminated or truncated:
                break
        self._obs = obs
        self.counts[index] += steps
        info = dict(info, steps=steps, discounted_reward=discounted, member=index, episode_steps=self._t)
        return obs, total, bool(terminated), bool(truncated), info

    def close(self) -> None:
        self.env.close()
