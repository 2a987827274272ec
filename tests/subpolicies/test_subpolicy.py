"""SubPolicy's fast path: plain tensor functions where the modules allow it, the modules otherwise."""

import torch
from torch import nn

from picker.subpolicy import _as_chain


def test_linear_and_activation_chains_replay_exactly():
    torch.manual_seed(0)
    net = nn.Sequential(nn.Flatten(), nn.Linear(5, 7), nn.LeakyReLU(0.2), nn.Linear(7, 3), nn.Hardtanh(-2.0, 2.0))
    steps = _as_chain([net])
    assert steps is not None and len(steps) == 4  # Flatten is skipped: observations arrive flat
    x = torch.randn(1, 5)
    y = x
    for step in steps:
        y = step(y)
    assert torch.equal(y, net(x))


def test_unknown_module_falls_back_to_the_modules():
    assert _as_chain([nn.Sequential(nn.Linear(5, 7), nn.Dropout(0.5))]) is None
    assert _as_chain([nn.LayerNorm(5)]) is None


# ---- the numpy fast path of SubPolicy.act (the avx2 class) ----

FAST_PATH_SCRIPT = r"""
import gymnasium as gym, numpy as np, torch
from picker.reproducibility import activate
assert activate()
from picker import blas
from picker.subpolicies.networks import policy_kwargs
from picker.subpolicy import ObsNormalization, SubPolicy, TimeFeature, algo_class
assert blas.installed()
torch.set_num_threads(1)


class Spaces(gym.Env):  # spaces only: SB3 builds its policies from them
    def __init__(self, obs_dim):
        self.observation_space = gym.spaces.Box(-np.inf, np.inf, (obs_dim,), np.float32)
        self.action_space = gym.spaces.Box(-1.0, 1.0, (8,), np.float32)


def model(algo, arch, obs_dim=28):
    kwargs = policy_kwargs(algo, arch)
    return algo_class(algo)("MlpPolicy", Spaces(obs_dim), seed=0, device="cpu", policy_kwargs=kwargs or None)


def head(policy):
    return policy.action_net if hasattr(policy, "action_net") else policy.actor.mu


rng = np.random.default_rng(0)
action_space = Spaces(28).action_space
norm = ObsNormalization(rng.normal(0, 1, 29), rng.uniform(0.1, 4.0, 29), 1e-8, 5.0)
cases = {  # name -> (policy, normalization, time feature)
    "ppo (Tanh)": (model("ppo", "mlp").policy, None, None),
    "trpo (Tanh)": (model("trpo", "mlp").policy, None, None),
    "sac (ReLU, tanh squash)": (model("sac", "mlp").policy, None, None),
    "ppo leaky (LeakyReLU trunk)": (model("ppo", "leaky").policy, None, None),
    "trpo leaky": (model("trpo", "leaky").policy, None, None),
    "sac leaky": (model("sac", "leaky").policy, None, None),
    "ppo, normalisation + time feature": (model("ppo", "mlp", 29).policy, norm, TimeFeature(1000)),
}
torch.manual_seed(1)
with torch.no_grad():
    for policy, _, _ in cases.values():
        layer = head(policy) if not isinstance(head(policy), torch.nn.Sequential) else head(policy)[0]
        layer.weight.normal_(0.0, 1.0)  # actions beyond the bounds too: the clamp and the squash both act
observations = rng.standard_normal((300, 28)).astype(np.float32) * 3
for name, (policy, normalization, time_feature) in cases.items():
    fast = SubPolicy(name, policy, action_space, normalization=normalization, time_feature=time_feature)
    old = SubPolicy(name, policy, action_space, normalization=normalization, time_feature=time_feature,
                    fast_path=False)
    assert fast._numpy_steps is not None, name
    taken = []
    fast._act_torch = lambda obs: taken.append(obs)  # the fast path must not fall back
    for t, obs in enumerate(observations):
        a, b = fast.act(obs, t), old.act(obs, t)
        assert a.dtype == b.dtype == np.float32 and a.shape == b.shape == (8,), (name, a, b)
        assert np.array_equal(a.view(np.uint32), b.view(np.uint32)), (name, t, a, b)
    assert not taken, name
    print("bitwise equal:", name, len(observations))
print("fast path ok")
"""


def test_the_fast_path_gives_the_torch_paths_bits_in_the_avx2_class():
    """In the avx2 class (picker/blas.py installed by activate()) SubPolicy.act goes through numpy views of the layers;
    over 300 random observations its actions have the bits of the torch path (fast_path=False) for PPO and TRPO
    (Tanh), SAC (ReLU, tanh squash), the leaky networks (LeakyReLU shared trunk) and a member with normalisation
    and a time feature. A subprocess: the class's variables act only before torch and numpy load."""
    import subprocess
    import sys
    from pathlib import Path

    from picker.reproducibility import AVX2_ENV, unpinned_environment

    done = subprocess.run([sys.executable, "-c", FAST_PATH_SCRIPT], env=unpinned_environment() | AVX2_ENV,
                          cwd=Path(__file__).resolve().parents[2], capture_output=True, text=True, timeout=600)
    assert done.returncode == 0 and "fast path ok" in done.stdout, done.stdout[-2000:] + done.stderr[-3000:]
    assert done.stdout.count("bitwise equal:") == 7


def test_without_the_numpy_products_act_keeps_the_torch_path():
    """Outside the avx2 class (machine, portable: torch's products by MKL) numpy's matmul would give other bits, so
    act never takes the numpy path there, even with fast_path on."""
    import gymnasium as gym
    import numpy as np

    from picker import blas
    from picker.subpolicy import SubPolicy, algo_class

    assert not blas.installed()
    env = gym.make("Pendulum-v1")
    member = SubPolicy("ppo", algo_class("ppo")("MlpPolicy", env, seed=0, device="cpu").policy, env.action_space)
    assert member.fast_path and member._numpy_steps is not None
    member._act_numpy = None  # would raise if called
    assert member.act(np.ones(3, np.float32)).shape == (1,)
