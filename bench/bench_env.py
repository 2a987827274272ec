"""pybullet's locomotion envs with and without picker/bullet.py's replacements, in one run.

Run: ``python bench/bench_env.py [--steps 6000] [--repeats 3] [--tasks AntBulletEnv-v0 ...]``.

Each task is stepped with pre-drawn random actions (resets included) in a fresh process per measurement, the two
modes alternating (``PICKER_BULLET=reference``: pybullet_envs_gymnasium as published; ``fast``: the default),
best of ``--repeats`` each. It prints ms a step (this process's CPU time, ``time.process_time``, so a busy machine
moves it less than the wall clock), the ratio fast / reference, and whether both modes gave the same digest of
every observation and reward (they must: tests/test_bullet.py).
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys

TASKS = ["AntBulletEnv-v0", "HalfCheetahBulletEnv-v0", "HopperBulletEnv-v0", "Walker2DBulletEnv-v0"]

CHILD = r"""
import hashlib, sys, time
import numpy as np
import gymnasium as gym
import pybullet_envs_gymnasium  # noqa: F401
from picker import bullet
bullet.install()
task, steps = sys.argv[1], int(sys.argv[2])
env = gym.make(task)
env.reset(seed=0)
actions = np.random.default_rng(0).uniform(-1, 1, (steps,) + env.action_space.shape).astype(np.float32)
h = hashlib.sha256()
start = time.process_time()
for a in actions:
    obs, r, terminated, truncated, _ = env.step(a)
    h.update(obs.tobytes()); h.update(np.float64(r).tobytes())
    if terminated or truncated:
        env.reset()
print((time.process_time() - start) / steps * 1e3, h.hexdigest()[:12])
"""


def measure(task: str, mode: str, steps: int) -> tuple[float, str]:
    env = dict(os.environ, PICKER_BULLET=mode)
    out = subprocess.run([sys.executable, "-c", CHILD, task, str(steps)], env=env, capture_output=True, text=True,
                         check=True).stdout.split()
    return float(out[-2]), out[-1]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=6000)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--tasks", nargs="+", default=TASKS)
    args = parser.parse_args()
    print(f"env step, ms of CPU (best of {args.repeats}, modes alternating, {args.steps} steps each)")
    print(f"{'task':<26}{'reference':>11}{'fast':>9}{'fast/ref':>10}  same bytes")
    for task in args.tasks:
        best: dict[str, float] = {}
        digests: dict[str, set[str]] = {"reference": set(), "fast": set()}
        for _ in range(args.repeats):
            for mode in ("reference", "fast"):
                ms, digest = measure(task, mode, args.steps)
                best[mode] = min(best.get(mode, ms), ms)
                digests[mode].add(digest)
        same = digests["reference"] == digests["fast"] and len(digests["fast"]) == 1
        print(f"{task:<26}{best['reference']:>11.3f}{best['fast']:>9.3f}{best['fast'] / best['reference']:>10.2f}  {same}")


if __name__ == "__main__":
    main()
