"""Environment specs: one YAML file per environment in ``envs/``.

A spec names the gymnasium id, the module whose import registers it, wrappers applied to
every instance, hyperparameter presets per algorithm and budgets by name. Adding an
environment to picker-bench means adding one such file (docs/adding-an-environment.md).
"""

from __future__ import annotations

import copy
import importlib
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import gymnasium as gym
import yaml

#: Folder of the shipped specs; ``PICKER_ENVS_DIR`` points elsewhere (tests, private envs).
ENVS_DIR = Path(os.environ.get("PICKER_ENVS_DIR", Path(__file__).resolve().parent.parent / "envs"))

#: Every continuous-control algorithm of SB3 (PPO, A2C, SAC, TD3, DDPG) and sb3-contrib (TRPO, TQC); the
#: config schema's enums list the same names (tests/workflow/test_config.py checks that they agree).
ALGOS = ("ppo", "trpo", "sac", "a2c", "ddpg", "td3", "tqc")
#: Off-policy algorithms (replay buffer, ``learning_starts``, optional ``action_noise``): wherever SAC
#: is treated specially, these are too.
OFF_POLICY = ("sac", "ddpg", "td3", "tqc")
ARCHS = ("mlp", "leaky")
#: rl-baselines3-zoo's ``noise_type`` values that the trainer builds as SB3 ``action_noise`` (with
#: ``noise_std`` as sigma on every action dimension); off-policy algorithms only.
NOISE_TYPES = ("normal", "ornstein-uhlenbeck")


class SpecError(ValueError):
    """A spec or config value that cannot be used; the message names it and what is accepted."""


@dataclass(frozen=True)
class EnvSpec:
    """One environment's spec, as read from ``envs/<name>.yaml``."""

    name: str
    id: str
    module: str
    max_episode_steps: int
    wrappers: tuple[dict[str, Any], ...]
    presets: dict[str, dict[str, dict[str, Any]]]
    budgets: dict[str, dict[str, Any]]
    reference_scores: dict[str, float] | None = None
    path: Path = field(default=Path("."))

    def make(self, seed: int | None = None, wrappers: bool = True, render_mode: str | None = None) -> gym.Env:
        """A fresh env (registration import, time limit, spec wrappers); reset with ``seed`` if given.
        ``render_mode`` ("rgb_array": off-screen frames) is passed to gymnasium only when given."""
        importlib.import_module(self.module)
        if self.module == "pybullet_envs_gymnasium":
            from picker import bullet

            bullet.install()  # the same bits with fewer Python calls a step (picker/bullet.py)
        kwargs = {"render_mode": render_mode} if render_mode else {}
        env = gym.make(self.id, max_episode_steps=self.max_episode_steps, **kwargs)
        if wrappers:
            for i, wrapper in enumerate(self.wrappers):
                try:
                    env = resolve(wrapper["class"])(env, **wrapper.get("kwargs", {}))
                except (TypeError, ValueError) as exc:  # bad kwargs, e.g. an unknown joint name
                    raise SpecError(f"{self.path}: wrappers[{i}] ({wrapper['class']}): {exc}") from exc
        if seed is not None:
            env.reset(seed=seed)
            env.action_space.seed(seed)
        return env

    def preset(self, preset: str, algo: str) -> dict[str, Any]:
        """The ``{hyperparams, policy_kwargs, normalize, n_envs, wrappers}`` of one algorithm."""
        if preset not in self.presets:
            raise SpecError(f"{self.path}: preset {preset!r} unknown; known: {sorted(self.presets)}")
        if algo not in self.presets[preset]:
            raise SpecError(f"{self.path}: preset {preset!r} has no algo {algo!r}; it has {sorted(self.presets[preset])}")
        raw = self.presets[preset][algo] or {}
        return {
            "hyperparams": dict(raw.get("hyperparams", {})),
            "policy_kwargs": dict(raw.get("policy_kwargs", {})),
            "normalize": raw.get("normalize", False),
            "n_envs": int(raw.get("n_envs", 1)),
            "wrappers": list(raw.get("wrappers", [])),
        }

    def budget(self, budget: str, overrides: dict[str, Any] | None = None) -> dict[str, Any]:
        """``budgets.<budget>`` of this spec, with a config's ``budgets`` section merged over it (a copy).

        ``overrides``: ``{picker: {timesteps, eval_every}, subpolicy: {<algo>: {timesteps, checkpoint_every}}}``,
        any subset; one run's change of step counts without editing the spec.
        """
        if budget not in self.budgets:
            raise SpecError(f"{self.path}: budget {budget!r} unknown; known: {sorted(self.budgets)}")
        return merge(self.budgets[budget], overrides or {})


def merge(base: dict[str, Any], override: dict[str, Any]) -> dict[str, Any]:
    """A copy of ``base`` with ``override`` merged in, mapping by mapping."""
    out = copy.deepcopy(base)
    for key, value in override.items():
        out[key] = merge(out[key], value) if isinstance(value, dict) and isinstance(out.get(key), dict) else value
    return out


def resolve(dotted: str) -> Any:
    """Import ``package.module.Name`` and return ``Name``."""
    module, _, attr = dotted.rpartition(".")
    if not module:
        raise SpecError(f"{dotted!r} is not a dotted path such as 'sb3_contrib.common.wrappers.TimeFeatureWrapper'")
    try:
        return getattr(importlib.import_module(module), attr)
    except (ImportError, AttributeError) as exc:
        raise SpecError(f"cannot import {dotted!r}: {exc}") from exc


def check_noise(algo: str, hyperparams: dict[str, Any], where: str) -> None:
    """Refuse zoo exploration-noise keys the trainer cannot build (``where`` names their place)."""
    if "noise_std_final" in hyperparams:
        raise SpecError(f"{where}: noise_std_final (rl-zoo's decaying noise) is not supported; give a constant noise_std")
    noise_type, noise_std = hyperparams.get("noise_type"), hyperparams.get("noise_std")
    if noise_type is None and noise_std is None:
        return
    if algo not in OFF_POLICY:
        raise SpecError(f"{where}: noise_type/noise_std given for {algo!r}, which takes no action noise; "
                        f"only the off-policy algos do: {', '.join(OFF_POLICY)}")
    if noise_type not in NOISE_TYPES:
        raise SpecError(f"{where}: noise_type {noise_type!r} unknown; accepted: {', '.join(NOISE_TYPES)} (with noise_std)")
    if isinstance(noise_std, bool) or not isinstance(noise_std, (int, float)) or not noise_std > 0:
        raise SpecError(f"{where}: noise_std {noise_std!r} must be a positive number (the sigma of {noise_type} noise)")


def known_envs(envs_dir: Path | None = None) -> list[str]:
    """Names of the environments that have a spec file."""
    return sorted(p.stem for p in Path(envs_dir or ENVS_DIR).glob("*.yaml"))


def load_spec(name: str, envs_dir: Path | None = None) -> EnvSpec:
    """Read and check ``envs/<name>.yaml``; an unknown name lists the known ones."""
    envs_dir = Path(envs_dir or ENVS_DIR)
    path = envs_dir / f"{name}.yaml"
    if not path.is_file():
        raise SpecError(f"environment {name!r} has no spec {path}; known environments: {', '.join(known_envs(envs_dir))}")
    raw = yaml.safe_load(path.read_text()) or {}
    for key in ("id", "module", "max_episode_steps", "presets", "budgets"):
        if key not in raw:
            raise SpecError(f"{path}: missing key {key!r}")
    for preset, algos in raw["presets"].items():
        unknown = set(algos or {}) - set(ALGOS)
        if unknown:
            raise SpecError(f"{path}: preset {preset!r} names unknown algos {sorted(unknown)}; accepted: {list(ALGOS)}")
        for algo, entry in (algos or {}).items():
            check_noise(algo, dict((entry or {}).get("hyperparams") or {}), f"{path}: presets.{preset}.{algo}.hyperparams")
    for budget, stages in raw["budgets"].items():
        for algo, b in (stages.get("subpolicy") or {}).items():
            for key in ("timesteps", "checkpoint_every"):
                if not isinstance(b.get(key), int) or b[key] <= 0:
                    raise SpecError(f"{path}: budgets.{budget}.subpolicy.{algo}.{key} = {b.get(key)!r}; must be a positive integer")
        picker = stages.get("picker") or {}
        for key in ("timesteps", "eval_every", "eval_episodes"):
            if key in picker and (not isinstance(picker[key], int) or isinstance(picker[key], bool) or picker[key] <= 0):
                raise SpecError(f"{path}: budgets.{budget}.picker.{key} = {picker[key]!r}; must be a positive integer")
    wrappers = raw.get("wrappers") or []
    if not isinstance(wrappers, list):
        raise SpecError(f"{path}: wrappers = {wrappers!r}; must be a list of {{class: dotted.path, kwargs: {{...}}}}")
    for i, wrapper in enumerate(wrappers):
        if (not isinstance(wrapper, dict) or not isinstance(wrapper.get("class"), str) or not set(wrapper) <= {"class", "kwargs"}
                or not isinstance(wrapper.get("kwargs", {}), dict)):
            raise SpecError(f"{path}: wrappers[{i}] = {wrapper!r}; must be {{class: dotted.path, kwargs: {{...}}}} (kwargs optional)")
        try:
            resolve(wrapper["class"])
        except SpecError as exc:
            raise SpecError(f"{path}: wrappers[{i}]: {exc}") from exc
    return EnvSpec(
        name=name,
        id=raw["id"],
        module=raw["module"],
        max_episode_steps=int(raw["max_episode_steps"]),
        wrappers=tuple(wrappers),
        presets=raw["presets"],
        budgets=raw["budgets"],
        reference_scores=raw.get("reference_scores"),
        path=path,
    )
