"""Deformed bodies for pybullet robots: lame joints, a lameness that switches, a condition indicator.

The paper's conclusion proposes an ant that cannot use its front legs, one that cannot use its hind
legs, and pickers that combine such skills. These wrappers make those bodies out of any
pybullet_envs_gymnasium walker, named in an env spec (``envs/AntFrontLame-v0.yaml``):

- :class:`LameJoints` zeroes the torque of a fixed list of joints;
- :class:`SwitchingJoints` alternates between several such lists within an episode.

**Joints and actions.** A walker takes one action component per motor joint, in the order of
``env.unwrapped.robot.ordered_joints``; pybullet gets the torque
``power * power_coef * clip(a[i], -1, 1)`` for joint ``i`` (``WalkerBase.apply_action``). A lame
joint's component is set to 0 before the env sees the action, so its torque is exactly zero (the
joint swings freely under gravity and contacts) and the env's electricity cost counts nothing for
it. The action space is unchanged: a policy still emits every component.

**The ant's legs** (``AntBulletEnv-v0``, ``pybullet_data/mjcf/ant.xml``), action index -> joint::

    action  joints            MJCF leg body     foot at reset (x, y)   here
    0, 1    hip_1, ankle_1    front_left_leg    (+0.6, +0.6)           front (ANT_FRONT_LEGS)
    2, 3    hip_2, ankle_2    front_right_leg   (-0.6, +0.6)           hind  (ANT_HIND_LEGS)
    4, 5    hip_3, ankle_3    left_back_leg     (-0.6, -0.6)           hind
    6, 7    hip_4, ankle_4    right_back_leg    (+0.6, -0.6)           front

The ant walks towards +x (its walk target is (1000, 0) and its torso starts at yaw 0), so *front*
and *hind* here are the legs ahead of and behind the torso in that direction. The MJCF's body
names do not follow any one heading ("front_left" and "front_right" are both at +y, "left_back"
and "right_back" both at -y); read by name, "front" would be the ant's left side.
``tests/envs/test_wrappers.py`` checks the positions in the simulator.

**Observation convention** (the oracle baseline and the picker scenarios rely on it): when a
wrapper is given an indicator, it is appended to the observation, so the indicator is the LAST
``len(indicator)`` entries; the observation space is the inner Box extended by one ``[0, 1]`` entry
per indicator component (float32), whichever the indicator values, so that lame, switching and
healthy specs share one observation space. Conditions use one-hot indicators: front lame
``[1, 0]``, hind lame ``[0, 1]``; the healthy ant with the indicator appended uses ``[0, 0]``.
:func:`condition_of` reads the condition back from an observation. A wrapper added after these
(for instance a preset's ``TimeFeatureWrapper``) appends after the indicator and breaks the
convention.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any, SupportsFloat

import gymnasium as gym
import numpy as np

#: The ant's legs ahead of the torso in its walking direction (+x): legs 1 and 4.
ANT_FRONT_LEGS = ("hip_1", "ankle_1", "hip_4", "ankle_4")
#: The ant's legs behind the torso in its walking direction: legs 2 and 3.
ANT_HIND_LEGS = ("hip_2", "ankle_2", "hip_3", "ankle_3")


def motor_joints(env: gym.Env) -> list[str]:
    """Names of the robot's motor joints, in action order (one action component each).

    pybullet loads the robot at the first reset, so an env not reset yet is reset once here (a
    later ``reset(seed=...)`` reseeds it as usual).
    """
    robot = getattr(env.unwrapped, "robot", None)
    if robot is None or not hasattr(robot, "ordered_joints"):
        name = env.spec.id if env.spec is not None else type(env.unwrapped).__name__
        raise ValueError(f"{name} is not a pybullet_envs_gymnasium robot env (no env.unwrapped.robot.ordered_joints); "
                         "lame joints need one, such as AntBulletEnv-v0")
    if not robot.ordered_joints:
        env.reset()
    names = [joint.joint_name for joint in robot.ordered_joints]
    n_actions = int(np.prod(env.action_space.shape))
    if len(names) != n_actions:
        raise ValueError(f"{len(names)} motor joints {names} but {n_actions} action components; "
                         "cannot tell which component drives which joint")
    return names


def joint_indices(env: gym.Env, joints: Sequence[str], where: str = "joints") -> np.ndarray:
    """Action indices of ``joints`` (``where`` names them in errors); an unknown name is refused with the accepted names."""
    if isinstance(joints, str) or not isinstance(joints, Sequence) or not all(isinstance(j, str) for j in joints):
        raise ValueError(f"{where} = {joints!r}; must be a list of joint names")
    names = motor_joints(env)
    unknown = [j for j in joints if j not in names]
    if unknown:
        env_id = env.spec.id if env.spec is not None else type(env.unwrapped).__name__
        raise ValueError(f"unknown joint{'s' if len(unknown) > 1 else ''} {', '.join(map(repr, unknown))} in {where} = {list(joints)}; "
                         f"{env_id}'s motor joints are {', '.join(names)}")
    return np.array(sorted({names.index(j) for j in joints}), dtype=np.intp)


def check_indicator(indicator: Sequence[float], where: str = "indicator") -> np.ndarray:
    """``indicator`` as a float32 vector; it must be a non-empty list of numbers in [0, 1]."""
    ok = isinstance(indicator, Sequence) and not isinstance(indicator, str) and len(indicator) > 0
    ok = ok and all(isinstance(v, (int, float)) and not isinstance(v, bool) and 0 <= v <= 1 for v in indicator)
    if not ok:
        raise ValueError(f"{where} = {indicator!r}; must be a non-empty list of numbers in [0, 1], e.g. [1, 0]")
    return np.asarray(indicator, dtype=np.float32)


def with_indicator(space: gym.Space, size: int) -> gym.spaces.Box:
    """``space`` (a 1-d Box) extended by ``size`` entries bounded by [0, 1], float32."""
    if not isinstance(space, gym.spaces.Box) or len(space.shape) != 1:
        raise ValueError(f"an indicator can only be appended to a 1-d Box observation space, not {space}")
    low = np.concatenate([space.low.astype(np.float32), np.zeros(size, np.float32)])
    high = np.concatenate([space.high.astype(np.float32), np.ones(size, np.float32)])
    return gym.spaces.Box(low=low, high=high, dtype=np.float32)


def _lamed(action: np.ndarray, lame: np.ndarray) -> np.ndarray:
    """A copy of ``action`` with the components ``lame`` set to 0."""
    out = np.array(action, copy=True)
    out[lame] = 0
    return out


def _observe(obs: np.ndarray, indicator: np.ndarray | None) -> np.ndarray:
    return obs if indicator is None else np.concatenate([np.asarray(obs, np.float32), indicator])


class LameJoints(gym.Wrapper):
    """A robot whose ``joints`` get no torque; ``indicator``, if given, appended to every observation.

    :param env: a pybullet_envs_gymnasium walker (or a wrapper of one), e.g. ``AntBulletEnv-v0``
    :param joints: motor joint names to disable, any subset of :func:`motor_joints` (``[]``: none)
    :param indicator: numbers in [0, 1] appended to the observation, held constant; ``None``: the
        observation is unchanged
    """

    def __init__(self, env: gym.Env, joints: list[str], indicator: list[float] | None = None):
        super().__init__(env)
        self.joints = list(joints)
        self.lame = joint_indices(env, joints)
        self.indicator = None if indicator is None else check_indicator(indicator)
        if self.indicator is not None:
            self.observation_space = with_indicator(env.observation_space, len(self.indicator))

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        obs, info = self.env.reset(seed=seed, options=options)
        return _observe(obs, self.indicator), info

    def step(self, action: np.ndarray) -> tuple[np.ndarray, SupportsFloat, bool, bool, dict[str, Any]]:
        obs, reward, terminated, truncated, info = self.env.step(_lamed(action, self.lame))
        return _observe(obs, self.indicator), reward, terminated, truncated, info


class SwitchingJoints(gym.Wrapper):
    """A robot whose lame joints change within each episode; the current condition's indicator is observed.

    Condition ``c = (start + t // every) % len(conditions)`` holds for the ``t``-th action after reset
    (``t = 0, 1, ...``): condition ``start`` from reset, the next one from action ``every`` on, and so
    on round. ``start`` is 0, or with ``start="random"`` drawn uniformly at each reset from the
    wrapper's own generator (seeded by ``reset(seed=...)``, so the same reset seeds give the same
    conditions, and the env's own random stream is not touched): each member alone then meets every
    condition first equally often. The observation after ``t`` actions carries the indicator of the
    condition the next action is taken under, so a policy sees the switch as soon as it happens;
    ``info["condition"]`` gives the same index.

    :param env: a pybullet_envs_gymnasium walker, e.g. ``AntBulletEnv-v0``
    :param conditions: ``[{joints: [...], indicator: [...]}, ...]``: the joints each condition
        disables and its indicator (distinct, of one length, numbers in [0, 1]; one-hot by convention)
    :param every: environment steps each condition lasts
    :param start: ``"first"`` (condition 0 at every reset) or ``"random"``
    """

    def __init__(self, env: gym.Env, conditions: list[dict[str, Any]], every: int, start: str = "first"):
        super().__init__(env)
        if not isinstance(every, int) or isinstance(every, bool) or every < 1:
            raise ValueError(f"every = {every!r}; must be a positive integer (environment steps per condition)")
        if start not in ("first", "random"):
            raise ValueError(f"start = {start!r}; accepted: 'first' (condition 0 at every reset) or 'random'")
        if not isinstance(conditions, Sequence) or isinstance(conditions, str) or len(conditions) < 1:
            raise ValueError(f"conditions = {conditions!r}; must be a non-empty list of {{joints: [...], indicator: [...]}}")
        self.every = every
        self.lame: list[np.ndarray] = []
        self.indicators: list[np.ndarray] = []
        for i, condition in enumerate(conditions):
            if not isinstance(condition, Mapping) or set(condition) != {"joints", "indicator"}:
                raise ValueError(f"conditions[{i}] = {condition!r}; must be a mapping with exactly the keys joints and indicator")
            self.lame.append(joint_indices(env, condition["joints"], f"conditions[{i}].joints"))
            self.indicators.append(check_indicator(condition["indicator"], f"conditions[{i}].indicator"))
        if len({len(v) for v in self.indicators}) > 1:
            raise ValueError(f"conditions' indicators {[v.tolist() for v in self.indicators]} differ in length; they must have one length")
        if len({v.tobytes() for v in self.indicators}) < len(self.indicators):
            raise ValueError(f"conditions' indicators {[v.tolist() for v in self.indicators]} repeat; each condition needs its own")
        self.observation_space = with_indicator(env.observation_space, len(self.indicators[0]))
        self.start = start
        self.t = 0
        self.first = 0  # the condition at reset
        self._starts: np.random.Generator | None = None

    @property
    def condition(self) -> int:
        """Index of the condition the next action is taken under."""
        return (self.first + self.t // self.every) % len(self.indicators)

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        obs, info = self.env.reset(seed=seed, options=options)
        self.t = 0
        if self.start == "random":
            if seed is not None or self._starts is None:
                # its own stream: seeded by the reset seed (or, never seeded, by one draw of the env's)
                self._starts = np.random.default_rng(seed if seed is not None
                                                     else int(self.env.unwrapped.np_random.integers(2**63)))
            self.first = int(self._starts.integers(len(self.indicators)))
        return _observe(obs, self.indicators[self.first]), {**info, "condition": self.first}

    def step(self, action: np.ndarray) -> tuple[np.ndarray, SupportsFloat, bool, bool, dict[str, Any]]:
        obs, reward, terminated, truncated, info = self.env.step(_lamed(action, self.lame[self.condition]))
        self.t += 1
        return _observe(obs, self.indicators[self.condition]), reward, terminated, truncated, {**info, "condition": self.condition}


def condition_of(obs: np.ndarray, indicators: Sequence[Sequence[float]]) -> int | None:
    """Index of the indicator equal to the last entries of ``obs``; ``None`` if none is.

    :param obs: one observation, shape ``(obs_dim,)``, indicator last (see the module docstring)
    :param indicators: the conditions' indicators, e.g. ``[[1, 0], [0, 1]]``, all of one length
    """
    obs = np.asarray(obs, dtype=np.float32)
    vectors = [np.asarray(v, dtype=np.float32) for v in indicators]
    if obs.ndim != 1 or not vectors or len({v.shape for v in vectors}) > 1 or vectors[0].ndim != 1 or len(vectors[0]) > len(obs):
        raise ValueError(f"condition_of: a 1-d observation (got shape {obs.shape}) and non-empty indicators of one length "
                         f"at most its size (got {[v.tolist() for v in vectors]})")
    tail = obs[-len(vectors[0]):]
    for i, vector in enumerate(vectors):
        if np.array_equal(tail, vector):
            return i
    return None
