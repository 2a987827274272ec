"""Sub-policies: an existing policy plus the observation preprocessing it was trained with.

The picker stage calls :meth:`SubPolicy.act` once per environment step, so it goes to the
policy's torch modules directly (one forward, no ``model.predict`` bookkeeping). Each
sub-policy carries its own preprocessing (observation normalisation statistics, a time
feature), because sub-policies may come from different sources.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import torch
import torch.nn.functional as F
from stable_baselines3.common.policies import ActorCriticPolicy, BasePolicy
from torch import nn

from picker import blas

#: algo -> (module, class) of its SB3 / sb3-contrib implementation; the names are :data:`picker.envspec.ALGOS`.
ALGO_CLASSES = {
    "ppo": ("stable_baselines3", "PPO"),
    "trpo": ("sb3_contrib", "TRPO"),
    "sac": ("stable_baselines3", "SAC"),
    "a2c": ("stable_baselines3", "A2C"),
    "ddpg": ("stable_baselines3", "DDPG"),
    "td3": ("stable_baselines3", "TD3"),
    "tqc": ("sb3_contrib", "TQC"),
}


def algo_class(algo: str) -> type:
    """The SB3 / sb3-contrib algorithm class of ``algo`` (one of :data:`ALGO_CLASSES`), imported on demand."""
    if algo not in ALGO_CLASSES:
        raise ValueError(f"algo {algo!r} unknown; accepted: {', '.join(ALGO_CLASSES)}")
    module, name = ALGO_CLASSES[algo]
    return getattr(importlib.import_module(module), name)


@dataclass(frozen=True)
class ObsNormalization:
    """VecNormalize's observation transform: ``clip((obs - mean) / sqrt(var + epsilon), -clip, clip)``."""

    mean: np.ndarray
    var: np.ndarray
    epsilon: float = 1e-8
    clip: float = 10.0

    @classmethod
    def from_vecnormalize(cls, vec_normalize: Any) -> "ObsNormalization":
        rms = vec_normalize.obs_rms
        return cls(np.asarray(rms.mean, np.float64), np.asarray(rms.var, np.float64),
                   float(vec_normalize.epsilon), float(vec_normalize.clip_obs))

    def save(self, path: str | Path) -> None:
        """Write the statistics as ``.npz`` (plain arrays: loading them runs no code, unlike a pickle)."""
        from picker.io import atomic_path

        with atomic_path(path) as tmp:
            with open(tmp, "wb") as handle:
                np.savez(handle, mean=self.mean, var=self.var, epsilon=self.epsilon, clip=self.clip)

    @classmethod
    def load(cls, path: str | Path) -> "ObsNormalization":
        with np.load(path, allow_pickle=False) as data:
            return cls(data["mean"], data["var"], float(data["epsilon"]), float(data["clip"]))

    def __call__(self, obs: np.ndarray) -> np.ndarray:
        scaled = (obs - self.mean) / np.sqrt(self.var + self.epsilon)
        return np.clip(scaled, -self.clip, self.clip).astype(np.float32)


@dataclass(frozen=True)
class TimeFeature:
    """sb3-contrib's ``TimeFeatureWrapper``: appends ``1 - t / max_steps`` (t = steps since reset)."""

    max_steps: int = 1000

    def __call__(self, obs: np.ndarray, t: int) -> np.ndarray:
        return np.append(obs, np.float32(1.0 - t / self.max_steps)).astype(np.float32)


#: Elementwise modules the fast path can replay as functions (module -> function of a tensor).
_ELEMENTWISE: dict[type, Callable[[nn.Module], Callable[[torch.Tensor], torch.Tensor]]] = {
    nn.ReLU: lambda m: F.relu,
    nn.Tanh: lambda m: torch.tanh,
    nn.LeakyReLU: lambda m: (lambda x, slope=m.negative_slope: F.leaky_relu(x, slope)),
    nn.ELU: lambda m: (lambda x, alpha=m.alpha: F.elu(x, alpha)),
    nn.GELU: lambda m: (lambda x, approximate=m.approximate: F.gelu(x, approximate=approximate)),
    nn.Hardtanh: lambda m: (lambda x, lo=m.min_val, hi=m.max_val: F.hardtanh(x, lo, hi)),
}


def _leaves(modules: list[nn.Module]) -> list[nn.Module] | None:
    """The Linear and elementwise activation leaves of ``modules``, in order, or None if one is not a Linear, an
    elementwise activation, Flatten or Identity (then the caller keeps the modules' own forward)."""
    out: list[nn.Module] = []
    for module in modules:
        leaves = [m for m in module.modules() if not list(m.children())] if list(module.children()) else [module]
        for leaf in leaves:
            if isinstance(leaf, nn.Linear) or type(leaf) in _ELEMENTWISE:
                out.append(leaf)
            elif isinstance(leaf, (nn.Flatten, nn.Identity)):
                continue  # observations arrive flat, as (1, obs_dim)
            else:
                return None
    return out


def _torch_steps(leaves: list[nn.Module]) -> list[Callable[[torch.Tensor], torch.Tensor]]:
    return [(lambda x, w=leaf.weight, b=leaf.bias: F.linear(x, w, b)) if isinstance(leaf, nn.Linear)
            else _ELEMENTWISE[type(leaf)](leaf) for leaf in leaves]


def _as_chain(modules: list[nn.Module]) -> list[Callable[[torch.Tensor], torch.Tensor]] | None:
    """The modules as a flat list of tensor functions, or None if :func:`_leaves` refuses one."""
    leaves = _leaves(modules)
    return None if leaves is None else _torch_steps(leaves)


def _chained(steps: list[Callable[[torch.Tensor], torch.Tensor]], squash: bool) -> Callable[[torch.Tensor], torch.Tensor]:
    def forward(obs: torch.Tensor) -> torch.Tensor:
        for step in steps:
            obs = step(obs)
        return torch.tanh(obs) if squash else obs

    return forward


def _policy_chain(policy: BasePolicy) -> tuple[list[nn.Module], bool] | None:
    """(leaves from the observation to the deterministic action, whether a tanh squashes them) for the MLP
    policies of flat Box observations; None for any other policy (it keeps its modules' forward)."""
    if not (isinstance(policy.observation_space, gym.spaces.Box) and len(policy.observation_space.shape) == 1):
        return None
    actor = getattr(policy, "actor", None)
    if isinstance(policy, ActorCriticPolicy):  # PPO, TRPO, A2C: the Gaussian's mean
        modules, squash = [policy.pi_features_extractor, policy.mlp_extractor.policy_net, policy.action_net], False
    elif actor is not None and hasattr(actor, "get_action_dist_params"):  # SAC, TQC: tanh of the mean
        modules, squash = [actor.features_extractor, actor.latent_pi, actor.mu], True
    elif actor is not None and isinstance(getattr(actor, "mu", None), nn.Sequential):  # DDPG, TD3: mu ends in Tanh
        modules, squash = [actor.features_extractor, actor.mu], False
    else:
        return None
    leaves = _leaves(modules)
    return None if leaves is None else (leaves, squash)


def _deterministic_forward(policy: BasePolicy, chain: tuple[list[nn.Module], bool] | None
                           ) -> Callable[[torch.Tensor], torch.Tensor]:
    """The shortest path from an observation batch to the deterministic action (before clipping).

    For the MLP policies used here (flat Box observations) the modules are replayed as plain
    tensor functions sharing the modules' parameters (no per-module call overhead, ~2x faster);
    anything else goes through the modules themselves.
    """
    if chain is not None:  # _policy_chain(policy)
        return _chained(_torch_steps(chain[0]), squash=chain[1])
    actor = getattr(policy, "actor", None)
    if isinstance(policy, ActorCriticPolicy):
        def forward(obs: torch.Tensor) -> torch.Tensor:
            features = policy.extract_features(obs, policy.pi_features_extractor)
            return policy.action_net(policy.mlp_extractor.forward_actor(features))

        return forward
    if actor is not None and hasattr(actor, "get_action_dist_params"):
        def forward(obs: torch.Tensor) -> torch.Tensor:
            mean, _, _ = actor.get_action_dist_params(obs)
            return torch.tanh(mean)

        return forward
    if actor is not None and isinstance(getattr(actor, "mu", None), nn.Sequential):
        return actor
    return lambda obs: policy._predict(obs, deterministic=True)


#: a step of :func:`_numpy_steps`: a layer's (weight^T, bias) as numpy views, or an activation's torch function
NumpyStep = tuple[np.ndarray, np.ndarray | None] | Callable[[torch.Tensor], torch.Tensor]


def _numpy_steps(leaves: list[nn.Module]) -> list[NumpyStep] | None:
    """The chain for :meth:`SubPolicy.act`'s numpy path: each Linear as numpy views of its weight (transposed)
    and bias, made once, each activation as its torch function; None unless every layer is float32 on the CPU
    (what :func:`picker.blas.linear` hands numpy)."""
    steps: list[NumpyStep] = []
    for leaf in leaves:
        if not isinstance(leaf, nn.Linear):
            steps.append(_ELEMENTWISE[type(leaf)](leaf))
            continue
        params = [leaf.weight] if leaf.bias is None else [leaf.weight, leaf.bias]
        if any(p.dtype is not torch.float32 or not p.is_cpu or p.layout is not torch.strided for p in params):
            return None
        steps.append((leaf.weight.detach().numpy().T, None if leaf.bias is None else leaf.bias.detach().numpy()))
    return steps


@dataclass
class SubPolicy:
    """One member the picker can choose.

    Args:
        name: how reports and selection counts call it (e.g. ``"ppo"``).
        policy: an SB3 policy (``model.policy``), in eval mode, on the CPU.
        action_space: the env's action space; actions are clipped (or un-squashed) into it.
        normalization: observation normalisation statistics, if the policy was trained with them.
        time_feature: append the time feature, if the policy was trained with it.
        info: provenance (checkpoint path, sha256, algo, step, measured return, ...).
        view: maps the env's observation to the one the policy was trained on, first (a scenario's
            ``member_observation: own``: :func:`picker.pickers.train.own_observation`); None: the env's as it is.
        fast_path: act through numpy views of the layers when torch's products go to numpy anyway (the avx2
            class, :mod:`picker.blas` installed): the same operations as the torch path, without its per-layer
            conversions and checks. False: always the torch path (bench/bench_picker.py measures both).
    """

    name: str
    policy: BasePolicy
    action_space: gym.spaces.Box
    normalization: ObsNormalization | None = None
    time_feature: TimeFeature | None = None
    info: dict[str, Any] = field(default_factory=dict)
    view: Callable[[np.ndarray], np.ndarray] | None = None
    fast_path: bool = True

    def __post_init__(self) -> None:
        self.policy.set_training_mode(False)
        chain = _policy_chain(self.policy)
        self._forward = _deterministic_forward(self.policy, chain)
        self._numpy_steps = None if chain is None else _numpy_steps(chain[0])
        self._numpy_squash = chain is not None and chain[1]
        self._squashed = bool(getattr(self.policy, "squash_output", False))
        self._low = torch.as_tensor(self.action_space.low, dtype=torch.float32)
        self._high = torch.as_tensor(self.action_space.high, dtype=torch.float32)
        self._half_range = 0.5 * (self._high - self._low)

    def preprocess(self, obs: np.ndarray, t: int) -> np.ndarray:
        """The observation this policy was trained on, from the env's observation at step ``t``."""
        obs = np.asarray(obs, np.float32)
        if self.view is not None:
            obs = self.view(obs)
        if self.normalization is not None and self.time_feature is not None:
            # VecNormalize wraps the TimeFeature env, so the feature is normalised too
            return self.normalization(self.time_feature(obs, t))
        if self.time_feature is not None:
            obs = self.time_feature(obs, t)
        if self.normalization is not None:
            obs = self.normalization(obs)
        return obs

    def act(self, obs: np.ndarray, t: int = 0) -> np.ndarray:
        """Deterministic action for one env observation; ``t`` is the step count since reset.

        As SB3's ``predict(deterministic=True)``: a squashed (SAC, TQC, DDPG, TD3) action is mapped from [-1, 1]
        onto the action space's bounds, any other is clipped to them (done in torch: numpy's
        ``clip`` costs more than the network on arrays this small).
        """
        x = self.preprocess(obs, t)
        fast = self._numpy_steps is not None and self.fast_path and blas.installed()
        if fast and x.ndim == 1 and x.flags.c_contiguous:
            return self._act_numpy(x.reshape(1, -1))
        return self._act_torch(x)

    def _act_numpy(self, x: np.ndarray) -> np.ndarray:
        """:meth:`_act_torch` in the avx2 class, operation for operation: each layer as :func:`picker.blas.linear`
        computes it there (``y = np.matmul(x, W.T); y += b`` on a (1, n) row), each activation, the squash and the
        clamp by the same torch functions on the same arrays (numpy's tanh would give other bits)."""
        for step in self._numpy_steps:
            if type(step) is tuple:
                x = np.matmul(x, step[0])
                if step[1] is not None:
                    x += step[1]
            else:
                x = step(torch.from_numpy(x)).numpy()
        action = torch.from_numpy(x[0])
        return self._bounded(torch.tanh(action) if self._numpy_squash else action)

    @torch.inference_mode()
    def _act_torch(self, obs: np.ndarray) -> np.ndarray:
        return self._bounded(self._forward(torch.from_numpy(obs).unsqueeze(0))[0])

    def _bounded(self, action: torch.Tensor) -> np.ndarray:
        """The network's action in the action space's bounds: a squashed one mapped from [-1, 1], any other clamped."""
        if self._squashed:
            action = self._low + (action + 1.0) * self._half_range
        else:
            action = torch.clamp(action, self._low, self._high)
        return action.numpy()

    @classmethod
    def from_checkpoint(cls, name: str, algo: str, path: str | Path, action_space: gym.spaces.Box,
                        normalization: str | Path | None = None, time_feature: int | None = None,
                        info: dict[str, Any] | None = None) -> "SubPolicy":
        """Load an SB3 2.x zip written by this project (training or the import stage).

        Args:
            normalization: ``.npz`` written by :meth:`ObsNormalization.save`, if any.
            time_feature: the ``max_steps`` of a TimeFeatureWrapper the policy was trained with.
        """
        model = algo_class(algo).load(str(path), device="cpu")
        return cls(name=name, policy=model.policy, action_space=action_space,
                   normalization=ObsNormalization.load(normalization) if normalization else None,
                   time_feature=TimeFeature(time_feature) if time_feature else None,
                   info=dict(info or {}, algo=algo, checkpoint=str(path)))

    @classmethod
    def from_record(cls, record: dict[str, Any], action_space: gym.spaces.Box) -> "SubPolicy":
        """Load a scenario member record (``scenario.json``: name, algo, checkpoint, normalization, time_feature)."""
        return cls.from_checkpoint(record["name"], record["algo"], record["checkpoint"], action_space,
                                   normalization=record.get("normalization"),
                                   time_feature=record.get("time_feature"), info=record)
