"""Lame joints, the switching ant and the indicator convention (picker/wrappers.py), on the real pybullet ant."""

import gymnasium as gym
import numpy as np
import pybullet
import pybullet_envs_gymnasium  # noqa: F401 - registers AntBulletEnv-v0
import pytest

from picker.wrappers import ANT_FRONT_LEGS, ANT_HIND_LEGS, LameJoints, SwitchingJoints, condition_of, motor_joints

ANT_JOINTS = ["hip_1", "ankle_1", "hip_2", "ankle_2", "hip_3", "ankle_3", "hip_4", "ankle_4"]
CONDITIONS = [{"joints": list(ANT_FRONT_LEGS), "indicator": [1, 0]}, {"joints": list(ANT_HIND_LEGS), "indicator": [0, 1]}]


def ant() -> gym.Env:
    return gym.make("AntBulletEnv-v0", max_episode_steps=1000)


def actions(n: int, seed: int = 0) -> np.ndarray:
    return np.random.default_rng(seed).uniform(-1, 1, size=(n, 8)).astype(np.float32)


def rollout(env: gym.Env, acts: np.ndarray, seed: int = 3) -> np.ndarray:
    """Observations after each action (stepping on past a fall: only the physics matters here)."""
    env.reset(seed=seed)
    return np.array([env.step(a)[0] for a in acts])


class RecordActions(gym.Wrapper):
    """Keeps every action that reaches the env below it."""

    def __init__(self, env):
        super().__init__(env)
        self.seen = []

    def step(self, action):
        self.seen.append(np.array(action))
        return self.env.step(action)


def test_motor_joints_and_legs_are_where_the_module_says():
    env = ant()
    assert motor_joints(env) == ANT_JOINTS  # resets the env once to load the robot
    env.reset(seed=0)
    robot = env.unwrapped.robot
    body = robot.ordered_joints[0].bodies[0]
    # x of the link each ankle moves (the foot), at reset: the ant walks towards +x
    foot_x = {j.joint_name: robot._p.getLinkState(body, j.jointIndex)[0][0] for j in robot.ordered_joints if "ankle" in j.joint_name}
    assert all(foot_x[j] > 0.3 for j in ANT_FRONT_LEGS if "ankle" in j)
    assert all(foot_x[j] < -0.3 for j in ANT_HIND_LEGS if "ankle" in j)
    assert sorted(ANT_FRONT_LEGS + ANT_HIND_LEGS) == sorted(ANT_JOINTS)
    assert env.unwrapped.walk_target_x > 100 and env.unwrapped.walk_target_y == 0
    env.close()


def test_lame_joints_get_zero_torque():
    """The torque each joint is given, read at pybullet's setJointMotorControl2 call (or, with picker/bullet.py's
    replacements, the step's one setJointMotorControlArray call).

    ``getJointState``'s appliedJointMotorTorque reads 0 for every joint under TORQUE_CONTROL (pybullet
    reports it for position and velocity control only), so it could not tell a lame joint from a healthy one.
    """
    env = LameJoints(ant(), joints=list(ANT_FRONT_LEGS))
    env.reset(seed=1)
    robot = env.unwrapped.robot
    client = robot._p
    torques: dict[int, list[float]] = {}

    def spy(*args, **kwargs):
        if kwargs.get("controlMode") == pybullet.TORQUE_CONTROL:
            torques.setdefault(kwargs["jointIndex"], []).append(kwargs["force"])
        return pybullet.setJointMotorControl2(*args, physicsClientId=client._client, **kwargs)

    def spy_array(body, indices, mode, *args, **kwargs):  # picker/bullet.py sets a step's torques in one call
        if mode == pybullet.TORQUE_CONTROL:
            for index, force in zip(indices, kwargs["forces"]):
                torques.setdefault(index, []).append(force)
        return pybullet.setJointMotorControlArray(body, indices, mode, *args, physicsClientId=client._client, **kwargs)

    client.setJointMotorControl2 = spy  # shadows BulletClient.__getattr__ for this client only
    client.setJointMotorControlArray = spy_array
    for a in actions(50):
        env.step(a)
    by_name = {j.joint_name: torques[j.jointIndex] for j in robot.ordered_joints}
    for name in ANT_JOINTS:
        assert len(by_name[name]) == 50
        if name in ANT_FRONT_LEGS:
            assert all(t == 0.0 for t in by_name[name]), name
        else:
            assert min(abs(t) for t in by_name[name]) > 0, name
    env.close()


def test_lame_ant_moves_differently_and_exactly_as_zeroed_actions():
    acts = actions(60, seed=5)
    zeroed = acts.copy()
    zeroed[:, [ANT_JOINTS.index(j) for j in ANT_HIND_LEGS]] = 0
    healthy = rollout(ant(), acts)
    by_hand = rollout(ant(), zeroed)
    lame = rollout(LameJoints(ant(), joints=list(ANT_HIND_LEGS)), acts)
    np.testing.assert_array_equal(lame, by_hand)
    # 28 entries: [0] height, [1:3] angle to target, [3:6] speed, [6:8] roll/pitch, [8:24] joints, [24:28] feet contact
    assert np.abs(lame[-1][3:24] - healthy[-1][3:24]).max() > 0.1
    hind_speeds = [8 + 2 * ANT_JOINTS.index(j) + 1 for j in ANT_HIND_LEGS]
    assert np.abs(lame[:, hind_speeds] - healthy[:, hind_speeds]).max() > 0.1


def test_indicator_is_appended_and_changes_nothing_else():
    acts = actions(30)
    healthy = rollout(ant(), acts)
    env = LameJoints(ant(), joints=[], indicator=[0, 0])
    indicated = rollout(env, acts)
    assert env.observation_space.shape == (30,) and env.observation_space.dtype == np.float32
    assert env.action_space == ant().action_space
    np.testing.assert_array_equal(indicated[:, :28], healthy)
    assert (indicated[:, 28:] == 0).all() and indicated.dtype == np.float32
    assert env.reset(seed=0)[0][-2:].tolist() == [0, 0]
    assert env.observation_space.contains(indicated[0])


def test_switch_happens_every_n_steps_and_the_indicator_follows():
    every = 7
    env = SwitchingJoints(RecordActions(ant()), conditions=CONDITIONS, every=every)
    recorder = env.env
    front = [ANT_JOINTS.index(j) for j in ANT_FRONT_LEGS]
    hind = [ANT_JOINTS.index(j) for j in ANT_HIND_LEGS]
    obs, info = env.reset(seed=0)
    assert obs[-2:].tolist() == [1, 0] and info["condition"] == 0
    for t, a in enumerate(actions(4 * every + 3)):
        expected = (t // every) % 2  # the condition action t is taken under
        lamed, other = (front, hind) if expected == 0 else (hind, front)
        obs, _, _, _, info = env.step(a)
        seen = recorder.seen[-1]
        assert (seen[lamed] == 0).all() and (seen[other] == a[other]).all(), t
        after = ((t + 1) // every) % 2  # the observation announces the next action's condition
        assert obs[-2:].tolist() == CONDITIONS[after]["indicator"] and info["condition"] == after, t
        assert condition_of(obs, [c["indicator"] for c in CONDITIONS]) == after
    # a reset starts again at condition 0, mid-cycle or not
    obs, info = env.reset(seed=1)
    assert obs[-2:].tolist() == [1, 0] and info["condition"] == 0
    env.step(actions(1)[0])
    assert (recorder.seen[-1][front] == 0).all()


def test_a_random_start_condition_is_drawn_per_reset_from_the_reset_seed_and_leaves_the_ant_as_it_is():
    every = 5
    acts = actions(2 * every)
    starts = {}
    for seed in range(12):
        env = SwitchingJoints(ant(), conditions=CONDITIONS, every=every, start="random")
        obs, info = env.reset(seed=seed)
        first = info["condition"]
        assert obs[-2:].tolist() == CONDITIONS[first]["indicator"] and env.condition == first
        for t, a in enumerate(acts):
            _, _, _, _, info = env.step(a)
            assert info["condition"] == (first + (t + 1) // every) % 2  # then round as from condition 0
        later = [env.reset()[1]["condition"] for _ in range(3)]  # unseeded resets continue the wrapper's stream
        starts[seed] = [first, *later]
        again = SwitchingJoints(ant(), conditions=CONDITIONS, every=every, start="random")
        assert [again.reset(seed=seed)[1]["condition"], *[again.reset()[1]["condition"] for _ in range(3)]] == starts[seed]
    firsts = [v[0] for v in starts.values()]
    assert 0 < sum(firsts) < len(firsts)  # both conditions start some episodes
    # the body's own observations are those of a start="first" ant under the same seed: its stream is untouched
    plain, random_start = (SwitchingJoints(ant(), conditions=CONDITIONS, every=every, start=s) for s in ("first", "random"))
    for seed in (3, None, None):
        np.testing.assert_array_equal(random_start.reset(seed=seed)[0][:28], plain.reset(seed=seed)[0][:28])
    with pytest.raises(ValueError, match=r"start = 'last'; accepted: 'first' \(condition 0 at every reset\) or 'random'"):
        SwitchingJoints(ant(), conditions=CONDITIONS, every=every, start="last")


def test_condition_of():
    indicators = [[1, 0], [0, 1]]
    assert condition_of(np.array([5.0, -2.0, 1, 0], np.float32), indicators) == 0
    assert condition_of(np.array([5.0, -2.0, 0, 1]), indicators) == 1
    assert condition_of(np.array([5.0, 1.0, 0, 0]), indicators) is None  # the healthy ant's [0, 0]
    assert condition_of(np.array([0.0, 0.0, 0.1]), [[0.1], [0.2]]) == 0  # float32 observations of non-binary values
    with pytest.raises(ValueError, match="indicators of one length"):
        condition_of(np.zeros(4), [[1, 0], [0, 1, 0]])
    with pytest.raises(ValueError, match="1-d observation"):
        condition_of(np.zeros((2, 4)), indicators)


def test_unknown_joint_names_the_value_and_the_accepted_names():
    with pytest.raises(ValueError, match=r"unknown joint 'knee_1' in joints = \['hip_1', 'knee_1'\]; "
                                         r"AntBulletEnv-v0's motor joints are hip_1, ankle_1, hip_2, .*ankle_4"):
        LameJoints(ant(), joints=["hip_1", "knee_1"])
    with pytest.raises(ValueError, match=r"unknown joints 'hip_5', 'hip_6' in conditions\[1\].joints = \['hip_5', 'hip_6'\]"):
        SwitchingJoints(ant(), conditions=[CONDITIONS[0], {"joints": ["hip_5", "hip_6"], "indicator": [0, 1]}], every=10)


def test_bad_wrapper_arguments_are_refused():
    with pytest.raises(ValueError, match=r"joints = 'hip_1'; must be a list of joint names"):
        LameJoints(ant(), joints="hip_1")
    with pytest.raises(ValueError, match=r"indicator = \[2, 0\]; must be a non-empty list of numbers in \[0, 1\]"):
        LameJoints(ant(), joints=[], indicator=[2, 0])
    with pytest.raises(ValueError, match=r"Pendulum-v1 is not a pybullet_envs_gymnasium robot env"):
        LameJoints(gym.make("Pendulum-v1"), joints=[])
    with pytest.raises(ValueError, match=r"every = 0; must be a positive integer"):
        SwitchingJoints(ant(), conditions=CONDITIONS, every=0)
    with pytest.raises(ValueError, match=r"indicators \[\[1.0, 0.0\], \[1.0, 0.0\]\] repeat"):
        SwitchingJoints(ant(), conditions=[CONDITIONS[0], {**CONDITIONS[1], "indicator": [1, 0]}], every=5)
    with pytest.raises(ValueError, match=r"differ in length"):
        SwitchingJoints(ant(), conditions=[CONDITIONS[0], {**CONDITIONS[1], "indicator": [0, 1, 0]}], every=5)
    with pytest.raises(ValueError, match=r"conditions\[0\] = .*exactly the keys joints and indicator"):
        SwitchingJoints(ant(), conditions=[{"joints": []}], every=5)
