"""The two policy networks of the paper: SB3's MlpPolicy (``mlp``) and the custom one (``leaky``).

The paper's custom network for PPO/TRPO is, in SB3 1.x terms,
``activation_fn=LeakyReLU, net_arch=[64, 64, dict(vf=[64, 64], pi=[64, 64])]``: a 64-64 trunk
*shared* by actor and critic, then separate 64-64 heads. SB3 2.x removed shared layers from
``net_arch``, so the trunk becomes a features extractor shared by actor and critic
(``share_features_extractor=True``). Its module is named ``shared_net`` with the same layer
indices (0, 2) as SB3 1.x's ``mlp_extractor.shared_net``, so 1.x weights map one to one.
For SAC the custom network is ``LeakyReLU, net_arch=dict(pi=[64, 64], qf=[400, 300])``.

The paper trains only PPO, TRPO and SAC. ``leaky`` carries its networks over by policy family: A2C
(an actor-critic policy like PPO's) gets the shared trunk, and the other off-policy algorithms (DDPG,
TD3, TQC: an actor and Q critics like SAC's) get SAC's actor and critic widths.
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import torch
from stable_baselines3.common.preprocessing import get_flattened_obs_dim
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor
from torch import nn

from picker.envspec import ALGOS, OFF_POLICY

ACTIVATIONS = {"ReLU": nn.ReLU, "Tanh": nn.Tanh, "LeakyReLU": nn.LeakyReLU, "ELU": nn.ELU, "GELU": nn.GELU}


class LeakyTrunk(BaseFeaturesExtractor):
    """Shared LeakyReLU trunk: ``Linear(obs, h0), LeakyReLU, Linear(h0, h1), LeakyReLU, ...``.

    Args:
        observation_space: the (flat) observation space.
        hidden: widths of the trunk's layers; the last one is the features dimension.
    """

    def __init__(self, observation_space: gym.Space, hidden: tuple[int, ...] | list[int] = (64, 64)) -> None:
        super().__init__(observation_space, features_dim=int(hidden[-1]))
        layers: list[nn.Module] = []
        width = get_flattened_obs_dim(observation_space)
        for out in hidden:
            layers += [nn.Linear(width, int(out)), nn.LeakyReLU()]
            width = int(out)
        self.flatten = nn.Flatten()
        self.shared_net = nn.Sequential(*layers)

    def forward(self, observations: torch.Tensor) -> torch.Tensor:
        return self.shared_net(self.flatten(observations))


def resolve_policy_kwargs(raw: dict[str, Any]) -> dict[str, Any]:
    """Turn a preset's YAML policy_kwargs (``activation_fn: ReLU``) into SB3 keyword arguments."""
    kwargs = dict(raw)
    if isinstance(kwargs.get("activation_fn"), str):
        name = kwargs["activation_fn"]
        if name not in ACTIVATIONS:
            raise ValueError(f"policy_kwargs.activation_fn {name!r} unknown; accepted: {sorted(ACTIVATIONS)}")
        kwargs["activation_fn"] = ACTIVATIONS[name]
    return kwargs


def policy_kwargs(algo: str, arch: str, preset_kwargs: dict[str, Any] | None = None) -> dict[str, Any]:
    """SB3 ``policy_kwargs`` for ``algo`` with network ``arch`` on top of a preset's own kwargs.

    ``mlp`` keeps the preset's network (SB3's MlpPolicy defaults under the ``paper`` preset);
    ``leaky`` replaces network and activation with the paper's custom network and keeps the
    rest of the preset (e.g. ``log_std_init``).
    """
    kwargs = resolve_policy_kwargs(preset_kwargs or {})
    if arch == "mlp":
        return kwargs
    if arch != "leaky":
        raise ValueError(f"arch {arch!r} unknown; accepted: mlp, leaky")
    kwargs.pop("net_arch", None)
    kwargs["activation_fn"] = nn.LeakyReLU
    if algo not in ALGOS:
        raise ValueError(f"algo {algo!r} unknown; accepted: {', '.join(ALGOS)}")
    if algo in OFF_POLICY:
        kwargs["net_arch"] = {"pi": [64, 64], "qf": [400, 300]}
    else:  # ppo, trpo, a2c
        kwargs.update(
            features_extractor_class=LeakyTrunk,
            features_extractor_kwargs={"hidden": [64, 64]},
            share_features_extractor=True,
            net_arch={"pi": [64, 64], "vf": [64, 64]},
        )
    return kwargs
