"""Helpers of the picker tests: a tiny env and constant sub-policies (imported by the tests and conftest)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import torch

from picker.subpolicy import SubPolicy, algo_class


class LineEnv(gym.Env):
    """A 2-dim observation walk with a 1-dim action in [-1, 1]; reward = action * sign, ``length`` steps.

    ``sign`` is +1 (``context=False``) or the sign of obs[0] (``context=True``, redrawn each step),
    so a constant +1 policy is best, or the best constant policy depends on the observation.
    """

    def __init__(self, length: int = 20, context: bool = False) -> None:
        self.observation_space = gym.spaces.Box(-1.0, 1.0, (2,), np.float32)
        self.action_space = gym.spaces.Box(-1.0, 1.0, (1,), np.float32)
        self.length, self.context = length, context
        self._t = 0
        self._obs = np.zeros(2, np.float32)

    def _draw(self) -> np.ndarray:
        self._obs = self.np_random.uniform(-1, 1, 2).astype(np.float32)
        return self._obs

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        self._t = 0
        return self._draw(), {}

    def step(self, action):
        sign = np.sign(self._obs[0]) if self.context else 1.0
        reward = float(action[0]) * float(sign)
        self._t += 1
        return self._draw(), reward, False, self._t >= self.length, {}


def constant_policy(name: str, value: float, env: gym.Env, algo: str = "ppo") -> SubPolicy:
    """A SubPolicy whose deterministic action is always ``value`` (PPO with a zeroed action head)."""
    model = algo_class(algo)("MlpPolicy", env, seed=0, device="cpu")
    with torch.no_grad():
        model.policy.action_net.weight.zero_()
        model.policy.action_net.bias.fill_(value)
    return SubPolicy(name, model.policy, env.action_space)


def write_summary(folder: Path, algo: str, arch: str, seed: int, checkpoints: list[tuple[int, str, float]],
                  time_feature: int | None = None) -> Path:
    """summary.json (+ evaluations.npz) as the sub-policy stage writes them; checkpoints: (step, zip, mean)."""
    folder.mkdir(parents=True, exist_ok=True)
    records = [{"step": s, "path": p, "normalization": None, "mean": m, "std": 1.0} for s, p, m in checkpoints]
    best = max(records, key=lambda r: r["mean"])
    summary = {"env": "Pendulum-v1", "algo": algo, "arch": arch, "seed": seed, "time_feature": time_feature,
               "checkpoints": records, "best": {k: best[k] for k in ("step", "mean", "std")},
               "final": {k: records[-1][k] for k in ("step", "mean", "std")}}
    (folder / "summary.json").write_text(json.dumps(summary))
    results = np.array([[m - 1.0, m + 1.0] for _, _, m in checkpoints])
    np.savez(folder / "evaluations.npz", timesteps=np.array([s for s, _, _ in checkpoints]), results=results,
             ep_lengths=np.full(results.shape, 200))
    return folder / "summary.json"
