"""The paper's custom ("leaky") networks have the layer shapes the paper gives."""

import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3 import A2C, DDPG, PPO, SAC, TD3
from sb3_contrib import TQC, TRPO
from torch import nn

from picker.subpolicies.networks import LeakyTrunk, policy_kwargs

OBS = gym.spaces.Box(-np.inf, np.inf, (28,), np.float32)  # AntBulletEnv-v0's shapes, without the simulator
ACT = gym.spaces.Box(-1.0, 1.0, (8,), np.float32)


class _Dummy(gym.Env):
    observation_space, action_space = OBS, ACT

    def reset(self, seed=None, options=None):
        return np.zeros(28, np.float32), {}

    def step(self, action):
        return np.zeros(28, np.float32), 0.0, False, False, {}


def linear_shapes(module: nn.Module) -> list[tuple[int, int]]:
    return [(m.in_features, m.out_features) for m in module.modules() if isinstance(m, nn.Linear)]


@pytest.mark.parametrize("algo, algo_class", [("ppo", PPO), ("trpo", TRPO), ("a2c", A2C)])
def test_leaky_actor_critic_has_shared_trunk_then_separate_heads(algo, algo_class):
    model = algo_class("MlpPolicy", _Dummy(), policy_kwargs=policy_kwargs(algo, "leaky"), device="cpu", n_steps=64,
                       **({"batch_size": 64} if algo_class is PPO else {}))
    policy = model.policy
    assert isinstance(policy.features_extractor, LeakyTrunk)
    assert policy.pi_features_extractor is policy.vf_features_extractor  # one trunk for actor and critic
    assert linear_shapes(policy.features_extractor) == [(28, 64), (64, 64)]
    assert linear_shapes(policy.mlp_extractor.policy_net) == [(64, 64), (64, 64)]
    assert linear_shapes(policy.mlp_extractor.value_net) == [(64, 64), (64, 64)]
    assert linear_shapes(policy.action_net) == [(64, 8)]
    assert linear_shapes(policy.value_net) == [(64, 1)]
    activations = {type(m) for m in policy.modules() if not isinstance(m, (nn.Linear, nn.Sequential, nn.Flatten))}
    assert nn.LeakyReLU in activations and nn.Tanh not in activations and nn.ReLU not in activations
    # keys a converted SB3 1.x checkpoint maps onto (NOTES.md: mlp_extractor.shared_net.{0,2})
    keys = set(policy.state_dict())
    assert {"features_extractor.shared_net.0.weight", "features_extractor.shared_net.2.weight"} <= keys


def test_leaky_sac_pi_64_64_qf_400_300():
    model = SAC("MlpPolicy", _Dummy(), policy_kwargs=policy_kwargs("sac", "leaky"), device="cpu", buffer_size=10)
    assert linear_shapes(model.actor.latent_pi) == [(28, 64), (64, 64)]
    for q_net in model.critic.q_networks:
        assert linear_shapes(q_net) == [(36, 400), (400, 300), (300, 1)]
    assert any(isinstance(m, nn.LeakyReLU) for m in model.actor.modules())


@pytest.mark.parametrize("algo, algo_class", [("ddpg", DDPG), ("td3", TD3)])
def test_leaky_deterministic_actor_pi_64_64_qf_400_300(algo, algo_class):
    """DDPG/TD3 get SAC's leaky widths; their actor ends in the Tanh that squashes actions."""
    model = algo_class("MlpPolicy", _Dummy(), policy_kwargs=policy_kwargs(algo, "leaky"), device="cpu", buffer_size=10)
    assert linear_shapes(model.actor.mu) == [(28, 64), (64, 64), (64, 8)]
    assert isinstance(model.actor.mu[-1], nn.Tanh)
    for q_net in model.critic.q_networks:
        assert linear_shapes(q_net) == [(36, 400), (400, 300), (300, 1)]
    assert any(isinstance(m, nn.LeakyReLU) for m in model.actor.modules())


def test_leaky_tqc_pi_64_64_quantile_critics_400_300():
    model = TQC("MlpPolicy", _Dummy(), policy_kwargs=policy_kwargs("tqc", "leaky"), device="cpu", buffer_size=10)
    assert linear_shapes(model.actor.latent_pi) == [(28, 64), (64, 64)]
    for q_net in model.critic.q_networks:
        assert linear_shapes(q_net) == [(36, 400), (400, 300), (300, 25)]


def test_unknown_algo_is_named():
    with pytest.raises(ValueError, match=r"algo 'dqn' unknown; accepted: ppo, trpo, sac, a2c, ddpg, td3, tqc"):
        policy_kwargs("dqn", "leaky")


def test_mlp_keeps_sb3_defaults():
    model = PPO("MlpPolicy", _Dummy(), policy_kwargs=policy_kwargs("ppo", "mlp"), device="cpu", n_steps=64, batch_size=64)
    assert linear_shapes(model.policy.mlp_extractor.policy_net) == [(28, 64), (64, 64)]
    assert any(isinstance(m, nn.Tanh) for m in model.policy.modules())


def test_unknown_arch_and_activation_are_named():
    with pytest.raises(ValueError, match="arch 'wide' unknown; accepted: mlp, leaky"):
        policy_kwargs("ppo", "wide")
    with pytest.raises(ValueError, match="activation_fn 'Swish' unknown"):
        policy_kwargs("ppo", "mlp", {"activation_fn": "Swish"})
