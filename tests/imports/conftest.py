"""Fixtures of the external-import tests: tiny checkpoints made here, with today's SB3, on Pendulum-v1."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
import torch

from picker.envspec import load_spec

ENV = "Pendulum-v1"


@pytest.fixture(autouse=True)
def _one_thread() -> None:
    torch.set_num_threads(1)


@pytest.fixture(scope="session")
def spec():
    return load_spec(ENV)


@pytest.fixture(scope="session")
def spaces(spec) -> tuple[gym.spaces.Box, gym.spaces.Box]:
    env = spec.make()
    try:
        return env.observation_space, env.action_space
    finally:
        env.close()


@pytest.fixture(scope="session")
def observations(spaces) -> np.ndarray:
    """A few observations spread over Pendulum's observation box."""
    rng = np.random.default_rng(0)
    return rng.uniform([-1, -1, -8], [1, 1, 8], size=(16, 3)).astype(np.float32)
