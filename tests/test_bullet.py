"""picker/bullet.py: pybullet's locomotion envs with fewer Python calls a step give the same bytes.

Each task is stepped in two fresh processes, one with the replacements (the default) and one with
``PICKER_BULLET=reference`` (pybullet_envs_gymnasium as published), through resets and actions beyond the
clip; every observation, reward and end flag is hashed. A separate process each, so neither run warms the
other's physics client (a bullet env's first reset differs from its later ones).
"""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

TASKS = ["AntBulletEnv-v0", "HalfCheetahBulletEnv-v0", "HopperBulletEnv-v0", "Walker2DBulletEnv-v0"]

SCRIPT = r"""
import hashlib, sys
import numpy as np
from picker import bullet
from picker.envspec import load_spec
spec_or_id, steps = sys.argv[1], int(sys.argv[2])
import gymnasium as gym, pybullet_envs_gymnasium  # noqa: F401
installed = bullet.install()
from pybullet_envs_gymnasium.robot_locomotors import WalkerBase
print("installed", installed, WalkerBase.calc_state.__module__)
env = gym.make(spec_or_id)
h = hashlib.sha256()
obs, _ = env.reset(seed=3)
h.update(obs.tobytes())
actions = np.random.default_rng(0).uniform(-1.3, 1.3, (steps,) + env.action_space.shape).astype(np.float32)
for a in actions:
    obs, r, terminated, truncated, _ = env.step(a)
    h.update(obs.tobytes()); h.update(np.float64(r).tobytes()); h.update(bytes([terminated, truncated]))
    if terminated or truncated:
        obs, _ = env.reset()
        h.update(obs.tobytes())
print("digest", h.hexdigest())
"""


def run(task: str, mode: str, steps: int) -> tuple[str, str]:
    env = dict(os.environ, PICKER_BULLET=mode)
    out = subprocess.run([sys.executable, "-c", SCRIPT, task, str(steps)], env=env, capture_output=True, text=True,
                         check=True).stdout
    lines = dict(line.split(" ", 1) for line in out.splitlines() if line.startswith(("installed", "digest")))
    return lines["installed"], lines["digest"]


@pytest.mark.slow
@pytest.mark.parametrize("task", TASKS)
def test_same_bytes_with_and_without_the_replacements(task):
    fast_installed, fast = run(task, "fast", 1500)
    reference_installed, reference = run(task, "reference", 1500)
    assert fast_installed == "True picker.bullet"  # the replacement ran, not pybullet_envs_gymnasium's own
    assert reference_installed.startswith("False pybullet_envs_gymnasium")
    assert fast == reference


@pytest.fixture
def originals():
    """pybullet_envs_gymnasium as published for the test (an env made earlier in this process installed the
    replacements), put back as it was after it."""
    from picker import bullet

    was = bullet._PATCHES is not None and bullet._PATCHES.installed()
    bullet.uninstall()
    yield bullet
    if was:
        bullet.install()


def test_a_changed_original_is_left_alone(monkeypatch, originals):
    """A replacement is installed only over the source it reproduces (an upgrade that edits one keeps it)."""
    bullet = originals
    monkeypatch.setitem(bullet.ORIGINAL_SOURCES, "calc_state", "0" * 12)
    patches = bullet._patches()
    assert [name for _, name, _ in patches.patches] == ["__getattr__", "apply_action"]


def test_the_recorded_sources_are_those_installed(originals):
    from pybullet_envs_gymnasium.robot_locomotors import WalkerBase
    from pybullet_utils.bullet_client import BulletClient

    bullet = originals
    functions = {"__getattr__": BulletClient.__getattr__, "calc_state": WalkerBase.calc_state,
                 "apply_action": WalkerBase.apply_action}
    assert {name: bullet.source_digest(f) for name, f in functions.items()} == bullet.ORIGINAL_SOURCES
