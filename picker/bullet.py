"""pybullet's locomotion envs with fewer Python calls per step, computing the same bits.

A step of ``AntBulletEnv-v0`` costs ~0.67 ms on one core, of which the physics (``stepSimulation``) is ~0.25 ms:
the rest is pybullet_envs_gymnasium's Python, mostly one ``getLinkState`` call per body part and one
``getJointState`` per joint in ``WalkerBase.calc_state``, and ``BulletClient.__getattr__``, which builds a new
``functools.partial`` at every attribute access (~45 a step). Every environment step of every job goes through
it, so it is the largest single cost of the default run (issue 38). :func:`install` replaces:

* ``BulletClient.__getattr__``: the same partial, kept on the instance after its first use (``disconnect`` is
  never kept: it marks the client closed);
* ``WalkerBase.calc_state``: the parts' positions by one ``getLinkStates`` call per body and the joints' by one
  ``getJointStates``; the same doubles (pybullet reads the same cached link and joint states), put into the
  same arrays, then the original's arithmetic line for line;
* ``WalkerBase.apply_action``: the clip of the whole action at once (the same values) before the same
  ``setJointMotorControl2`` calls.

Each replacement checks it is replacing the function it was written against (a pybullet_envs_gymnasium upgrade
that changes one keeps that one as it is) and falls back to the original for robots whose joints span several bodies. ``tests/test_bullet.py`` steps every locomotion task with and without the replacements
and requires equal bytes of every observation and reward. ``PICKER_BULLET=reference`` (in the job's
environment) leaves pybullet_envs_gymnasium as it is: the check, and the bench's before.
"""

from __future__ import annotations

import functools
import hashlib
import inspect
import os

import numpy as np

from picker.patches import Patches

#: ``PICKER_BULLET``: ``fast`` (default) installs the replacements at the first env made; ``reference`` does not
VARIABLE = "PICKER_BULLET"

#: sha256 (first 12 hex digits) of the source of each function replaced: the code the replacements reproduce
ORIGINAL_SOURCES = {
    "__getattr__": "230000b44857",  # pybullet_utils.bullet_client.BulletClient (pybullet 3.2.7)
    "calc_state": "41cd90e98f1b",  # pybullet_envs_gymnasium.robot_locomotors.WalkerBase (pybullet_envs_gymnasium 0.6.0)
    "apply_action": "4c649141dd6a",
}


def source_digest(function: object) -> str:
    return hashlib.sha256(inspect.getsource(function).encode()).hexdigest()[:12]


def _getattr(self, name):
    """``BulletClient.__getattr__``, the partial kept on the instance (so later lookups do not reach here)."""
    attribute = getattr(_pybullet(), name)
    if inspect.isbuiltin(attribute):
        attribute = functools.partial(attribute, physicsClientId=self._client)
    if name == "disconnect":
        self._client = -1
    else:
        self.__dict__[name] = attribute
    return attribute


def _pybullet():
    import pybullet

    return pybullet


def _single_body(items, body_of) -> int | None:
    """The one body id all ``items`` are on, or None if they span several (then the original is used)."""
    bodies = {body_of(item) for item in items}
    return bodies.pop() if len(bodies) == 1 else None


def _parts_xyz(robot) -> np.ndarray:
    """``np.array([p.pose().xyz() for p in robot.parts.values()]).flatten()`` by one ``getLinkStates`` call per
    body (a robot's parts include the floor's base: body 0, link -1, in the original's mean too)."""
    parts = [(part.bodies[part.bodyIndex], part.bodyPartIndex) for part in robot.parts.values()]
    links: dict[int, list[int]] = {}
    for body, link in parts:
        if link != -1:
            links.setdefault(body, []).append(link)
    states = {body: iter(robot._p.getLinkStates(body, indices)) for body, indices in links.items()}
    rows = []
    for body, link in parts:
        rows.append(robot._p.getBasePositionAndOrientation(body)[0] if link == -1 else next(states[body])[0])
    return np.array(rows, dtype=np.float64).flatten()


def _joints(robot) -> np.ndarray | None:
    """``np.array([j.current_relative_position() for j in robot.ordered_joints], float32).flatten()``."""
    joints = robot.ordered_joints
    body = _single_body(joints, lambda joint: joint.bodies[joint.bodyIndex])
    if body is None:
        return None
    states = robot._p.getJointStates(body, [joint.jointIndex for joint in joints])
    rows = []
    for joint, (pos, vel, _, _) in zip(joints, states):
        scaled_pos = 2 * (pos - joint.lowerLimit) / (joint.upperLimit - joint.lowerLimit) - 1.0
        rows.append((scaled_pos, 0.1 * vel))
    return np.array(rows, dtype=np.float32).flatten()


def calc_state(self):
    """``WalkerBase.calc_state`` (pybullet_envs_gymnasium 0.6.0) with the batched reads; the rest as written."""
    j = _joints(self)
    if j is None:
        return _PATCHES.original["calc_state"](self)
    parts_xyz = _parts_xyz(self)
    self.joint_speeds = j[1::2]
    self.joints_at_limit = np.count_nonzero(np.abs(j[0::2]) > 0.99)

    body_pose = self.robot_body.pose()
    self.body_xyz = (
        parts_xyz[0::3].mean(),
        parts_xyz[1::3].mean(),
        body_pose.xyz()[2],
    )
    self.body_real_xyz = body_pose.xyz()
    self.body_rpy = body_pose.rpy()
    z = self.body_xyz[2]
    if self.initial_z is None:
        self.initial_z = z
    r, p, yaw = self.body_rpy
    self.walk_target_theta = np.arctan2(self.walk_target_y - self.body_xyz[1], self.walk_target_x - self.body_xyz[0])
    self.walk_target_dist = np.linalg.norm([self.walk_target_y - self.body_xyz[1], self.walk_target_x - self.body_xyz[0]])
    angle_to_target = self.walk_target_theta - yaw

    rot_speed = np.array([[np.cos(-yaw), -np.sin(-yaw), 0], [np.sin(-yaw), np.cos(-yaw), 0], [0, 0, 1]])
    vx, vy, vz = np.dot(rot_speed, self.robot_body.speed())

    more = np.array(
        [z - self.initial_z, np.sin(angle_to_target), np.cos(angle_to_target), 0.3 * vx, 0.3 * vy, 0.3 * vz, r, p],
        dtype=np.float32,
    )
    return np.clip(np.concatenate([more, j, self.feet_contact]), -5, +5)


def apply_action(self, a):
    """``WalkerBase.apply_action``: the same torques, the action clipped once instead of joint by joint."""
    assert np.isfinite(a).all()
    clipped = np.clip(a, -1, +1)
    joints = self.ordered_joints
    body = _single_body(joints, lambda joint: joint.bodies[joint.bodyIndex])
    torques = [self.power * j.power_coef * float(clipped[n]) for n, j in enumerate(joints)]
    if body is None:
        for j, torque in zip(joints, torques):
            j.set_motor_torque(torque)
        return
    self._p.setJointMotorControlArray(body, [j.jointIndex for j in joints], _pybullet().TORQUE_CONTROL, forces=torques)


def _patches() -> Patches:
    from pybullet_envs_gymnasium.robot_locomotors import WalkerBase
    from pybullet_utils.bullet_client import BulletClient

    replacements = ((BulletClient, "__getattr__", _getattr), (WalkerBase, "calc_state", calc_state),
                    (WalkerBase, "apply_action", apply_action))
    return Patches(tuple((owner, name, new) for owner, name, new in replacements
                         if source_digest(getattr(owner, name)) == ORIGINAL_SOURCES[name]))


_PATCHES: Patches | None = None


def install() -> bool:
    """Install the replacements unless ``PICKER_BULLET=reference``; True if they are (now or before) in place."""
    global _PATCHES
    if os.environ.get(VARIABLE, "fast") == "reference":
        return False
    if _PATCHES is None:
        _PATCHES = _patches()
    _PATCHES.install()
    return True


def uninstall() -> None:
    """Put pybullet_envs_gymnasium back as it was (tests, the bench's before)."""
    if _PATCHES is not None:
        _PATCHES.uninstall()
