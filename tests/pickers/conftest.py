"""Fixtures of the picker tests: tiny SB3 checkpoints and sub-policy summaries, made on the spot."""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import pytest

from picker_helpers import LineEnv, write_summary  # noqa: F401 - fixtures below use it
from picker.subpolicy import algo_class


@pytest.fixture
def line_env() -> LineEnv:
    return LineEnv()


@pytest.fixture(scope="session")
def pendulum_zips(tmp_path_factory) -> dict[str, str]:
    """One untrained SB3 2.x zip per algo on Pendulum-v1 (ppo, trpo, sac)."""
    folder = tmp_path_factory.mktemp("zips")
    env = gym.make("Pendulum-v1")
    out = {}
    for algo in ("ppo", "trpo", "sac"):
        model = algo_class(algo)("MlpPolicy", env, seed=0, device="cpu")
        path = folder / f"{algo}.zip"
        model.save(path)
        out[algo] = str(path)
    return out


@pytest.fixture
def pendulum_summaries(tmp_path, pendulum_zips) -> list[Path]:
    """Summaries of ppo/trpo/sac (arch mlp, seeds 0 and 1) with hand-set checkpoint means.

    best per algo: ppo -100 (seed 1), trpo -300, sac -500; see tests for the expected picks.
    """
    means = {
        ("ppo", 0): [-900.0, -400.0, -150.0], ("ppo", 1): [-800.0, -250.0, -100.0],
        ("trpo", 0): [-1000.0, -600.0, -300.0], ("trpo", 1): [-1100.0, -700.0, -320.0],
        ("sac", 0): [-1200.0, -500.0, -510.0], ("sac", 1): [-1300.0, -900.0, -520.0],
    }
    paths = []
    for (algo, seed), values in means.items():
        ckpts = [(1000 * (i + 1), pendulum_zips[algo], v) for i, v in enumerate(values)]
        paths.append(write_summary(tmp_path / "subpolicies" / f"{algo}-mlp" / f"seed{seed}", algo, "mlp", seed, ckpts))
    return paths


@pytest.fixture
def scenario_json(tmp_path, pendulum_summaries) -> Path:
    """A "similar" scenario of the untrained ppo/trpo/sac summaries above."""
    from picker.scenarios import cli as scenario

    out = tmp_path / "scenarios" / "similar.json"
    assert scenario.main(["--name", "similar", "--rule", "similar", "--algos", "ppo", "trpo", "sac",
                          "--summaries", *map(str, pendulum_summaries), "--out", str(out)]) == 0
    return out
