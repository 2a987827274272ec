"""Train one sub-policy (PPO, TRPO, A2C, SAC, DDPG, TD3 or TQC) and evaluate each of its checkpoints.

``python -m picker subpolicies --env AntBulletEnv-v0 --algo ppo --arch mlp --seed 0 --out DIR``

Every ``checkpoint_every`` environment steps, and once more when ``learn()`` returns, the model
is saved to ``DIR/checkpoints/step{N:08d}.zip`` and evaluated with ``evaluation.episodes``
deterministic episodes (SB3's ``evaluate_policy``) on a separate evaluation env, reset with the
evaluation seed on every evaluation so that every checkpoint meets the same episodes. The curve
is written as ``evaluations.npz`` in SB3's ``EvalCallback`` layout plus a tidy CSV, and a JSON
summary. The layout is in docs/results-layout.md.

Preset hyperparameters are SB3 keyword arguments, plus two rl-baselines3-zoo spellings translated
here (:func:`algo_kwargs`): ``noise_type``/``noise_std`` become ``action_noise`` (DDPG, TD3, any
off-policy algorithm) and a ``train_freq`` list such as ``[1, "episode"]`` becomes SB3's tuple.
"""

from __future__ import annotations

import json
import re
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import torch
from stable_baselines3.common.callbacks import BaseCallback, CallbackList
from stable_baselines3.common.env_util import make_vec_env
from stable_baselines3.common.evaluation import evaluate_policy
from stable_baselines3.common.noise import ActionNoise, NormalActionNoise, OrnsteinUhlenbeckActionNoise
from stable_baselines3.common.vec_env import VecEnv, VecNormalize, sync_envs_normalization

from picker.envspec import ALGOS, ARCHS, EnvSpec, check_noise, load_spec, resolve
from picker.io import Divergence, atomic_path, package_versions, stable_zip, write_evaluations, write_json
from picker.layout import run_record
from picker.schema import schema_default
from picker.subpolicy import ObsNormalization, algo_class
from picker.subpolicies.networks import policy_kwargs


@dataclass
class TrainArgs:
    """Arguments of one sub-policy training run: the options of ``python -m picker subpolicies``
    (picker/subpolicies/cli.py); each field's docstring is its ``--help`` line (picker/cli.py)."""

    env: str
    """environment name (a spec in envs/)"""
    algo: str = field(metadata={"choices": ALGOS})
    """ppo | trpo | sac | a2c | ddpg | td3 | tqc (picker.envspec.ALGOS)"""
    arch: str = field(metadata={"choices": ARCHS})
    """mlp (SB3's MlpPolicy) | leaky (the paper's custom network)"""
    seed: int
    """training seed: model, training envs (seed + i for env i)"""
    out: Path
    """output folder (results/{env}/subpolicies/{algo}-{arch}/seed{seed})"""
    preset: str = schema_default("subpolicies.preset")
    """hyperparameter preset in the env spec"""
    budget: str = "quick"
    """budget name in the env spec"""
    timesteps: int | None = None
    """override the budget's timesteps (benchmarks, tests)"""
    checkpoint_every: int | None = None
    """override the budget's checkpoint interval"""
    eval_episodes: int = schema_default("evaluation.episodes")
    """deterministic episodes per checkpoint evaluation"""
    eval_seed: int = schema_default("evaluation.seed")
    """reset seed of each evaluation's first episode (never a training seed)"""
    threads: int = schema_default("threads")
    """torch.set_num_threads"""
    hyperparams: dict[str, Any] = field(default_factory=dict, metadata={"parse": json.loads})
    """JSON object of extra algorithm keyword arguments on top of the preset (tests)"""
    progress_every: float = field(default=30.0, metadata={"cli": False})
    """seconds between progress lines in the log"""


def _spec_wrappers(wrappers: list[dict[str, Any]]):
    def wrap(env):
        for wrapper in wrappers:
            env = resolve(wrapper["class"])(env, **wrapper.get("kwargs", {}))
        return env

    return wrap


def _time_feature(wrappers: list[dict[str, Any]]) -> int | None:
    """max_steps of a TimeFeatureWrapper among the preset's wrappers (the picker must add it too)."""
    for wrapper in wrappers:
        if wrapper["class"].endswith("TimeFeatureWrapper"):
            return int(wrapper.get("kwargs", {}).get("max_steps", 1000))
    return None


#: rl-zoo's ``noise_type`` -> SB3 action noise class (``picker.envspec.NOISE_TYPES`` names the same keys).
ACTION_NOISE: dict[str, type[ActionNoise]] = {"normal": NormalActionNoise, "ornstein-uhlenbeck": OrnsteinUhlenbeckActionNoise}


def algo_kwargs(algo: str, hyperparams: dict[str, Any], action_space: Any, where: str) -> dict[str, Any]:
    """SB3 keyword arguments of ``algo`` from preset hyperparameters written as rl-baselines3-zoo writes them.

    ``noise_type`` + ``noise_std`` become ``action_noise``: zero mean, sigma ``noise_std`` on every action
    dimension, as the zoo builds it (``NormalActionNoise`` or ``OrnsteinUhlenbeckActionNoise``); a
    ``train_freq`` list (YAML has no tuples) becomes the tuple SB3 expects. ``where`` names the
    hyperparameters' source in errors.
    """
    check_noise(algo, hyperparams, where)
    kwargs = dict(hyperparams)
    noise_type, noise_std = kwargs.pop("noise_type", None), kwargs.pop("noise_std", None)
    if noise_type is not None:
        n_actions = int(np.prod(action_space.shape))
        kwargs["action_noise"] = ACTION_NOISE[noise_type](mean=np.zeros(n_actions),
                                                          sigma=float(noise_std) * np.ones(n_actions))
    if isinstance(kwargs.get("train_freq"), list):
        kwargs["train_freq"] = tuple(kwargs["train_freq"])
    return kwargs


def make_envs(spec: EnvSpec, preset: dict[str, Any], seed: int) -> tuple[VecEnv, VecEnv]:
    """Training and evaluation vec-envs (Monitor, spec and preset wrappers, VecNormalize if the preset says)."""
    wrap = _spec_wrappers(preset["wrappers"])
    make = lambda: wrap(spec.make())  # noqa: E731 - a factory per env
    train_env = make_vec_env(make, n_envs=preset["n_envs"], seed=seed)
    eval_env = make_vec_env(make, n_envs=1)
    normalize = preset["normalize"]
    if normalize:
        kwargs = normalize if isinstance(normalize, dict) else {}
        train_env = VecNormalize(train_env, **kwargs)
        eval_env = VecNormalize(eval_env, training=False, norm_reward=False, **{k: v for k, v in kwargs.items() if k != "norm_reward"})
    return train_env, eval_env


class DivergenceCheck(BaseCallback):
    """Stop a run whose rewards, actions, observations, losses or parameters become NaN or infinite.

    Raises :class:`picker.io.Divergence` naming the quantity and the training step, before SB3 would fail
    somewhere less telling (a NaN distribution parameter) or, worse, go on training on NaN.

    The parameters are read at the first rollout start at or after every ``param_every`` steps: an off-policy
    algorithm (SAC) starts a rollout every step, and reading its 34 tensors there was ~7% of its job's CPU. A
    non-finite parameter shows in the next actions anyway, which are checked every step.
    """

    def __init__(self, param_every: int = 100) -> None:
        super().__init__()
        self.param_every = param_every
        self.next_param_check = 0

    def _on_step(self) -> bool:
        for key in ("rewards", "actions", "new_obs"):
            value = self.locals.get(key)
            if isinstance(value, np.ndarray) and not np.all(np.isfinite(value)):
                raise Divergence(f"the {key.replace('new_obs', 'observations')}", self.num_timesteps,
                                 value[~np.isfinite(value)][0])
        return True

    def _on_rollout_start(self) -> None:
        # after every update: SB3's last losses and the policy's parameters
        for key, value in self.model.logger.name_to_value.items():
            if "loss" in key and isinstance(value, (int, float)) and not np.isfinite(value):
                raise Divergence(f"the logged {key}", self.num_timesteps, value)
        if self.num_timesteps < self.next_param_check:
            return
        self.next_param_check = self.num_timesteps + self.param_every
        for name, param in self.model.policy.named_parameters():
            if not torch.isfinite(param).all():
                raise Divergence(f"policy parameter {name}", self.num_timesteps, "not finite")


class CheckpointEvaluation(BaseCallback):
    """Save and evaluate the model every ``every`` steps; write the curve after each evaluation.

    Uses SB3's ``evaluate_policy`` on ``eval_env``; seeds the eval env before each evaluation
    (common random numbers across checkpoints). Prints a progress line at least every
    ``progress_every`` seconds.
    """

    def __init__(self, out: Path, eval_env: VecEnv, every: int, total: int, episodes: int, eval_seed: int,
                 progress_every: float = 30.0) -> None:
        super().__init__()
        self.out, self.eval_env, self.every, self.total = out, eval_env, every, total
        self.episodes, self.eval_seed, self.progress_every = episodes, eval_seed, progress_every
        self.next_checkpoint = every
        self.timesteps: list[int] = []
        self.results: list[list[float]] = []
        self.lengths: list[list[int]] = []
        self.checkpoints: list[dict[str, Any]] = []
        self.eval_seconds = 0.0

    def _on_training_start(self) -> None:
        self.start = self.last_print = time.monotonic()

    def _on_step(self) -> bool:
        # the last checkpoint is taken after learn() returns, on the fully trained model
        if self.num_timesteps >= self.next_checkpoint and self.next_checkpoint < self.total:
            self.checkpoint()
            self.next_checkpoint += self.every
        now = time.monotonic()
        if now - self.last_print >= self.progress_every:
            self.progress(now)
        return True

    def progress(self, now: float) -> None:
        elapsed = now - self.start
        fps = self.num_timesteps / max(elapsed, 1e-9)
        last = f"{np.mean(self.results[-1]):.1f}" if self.results else "none yet"
        left = (self.total - self.num_timesteps) / max(fps, 1e-9)
        print(f"[train] steps {self.num_timesteps}/{self.total}  fps {fps:.0f}  last eval {last}  "
              f"time left ~{left / 60:.1f} min", flush=True)
        self.last_print = now

    def checkpoint(self) -> None:
        step = int(self.num_timesteps)
        started = time.monotonic()
        path = self.out / "checkpoints" / f"step{step:08d}.zip"
        with atomic_path(path) as tmp:
            self.model.save(tmp)
            stable_zip(tmp)  # equal content, equal bytes: a checkpoint's sha256 can stand for it
        normalization = None
        train_env = self.model.get_env()
        if isinstance(train_env, VecNormalize):
            normalization = path.with_suffix(".normalization.npz")
            ObsNormalization.from_vecnormalize(train_env).save(normalization)
            sync_envs_normalization(train_env, self.eval_env)
        self.eval_env.seed(self.eval_seed)
        returns, lengths = evaluate_policy(self.model, self.eval_env, n_eval_episodes=self.episodes,
                                           deterministic=True, return_episode_rewards=True, warn=False)
        if not np.all(np.isfinite(returns)):
            raise Divergence("a checkpoint evaluation return", step, [r for r in returns if not np.isfinite(r)][0])
        self.timesteps.append(step)
        self.results.append([float(r) for r in returns])
        self.lengths.append([int(n) for n in lengths])
        self.checkpoints.append({"step": step, "path": str(path), "normalization": str(normalization) if normalization else None,
                                 "mean": float(np.mean(returns)), "std": float(np.std(returns))})
        self.eval_seconds += time.monotonic() - started
        write_evaluations(self.out, self.timesteps, self.results, self.lengths)
        print(f"[eval] step {step}: return {np.mean(returns):.1f} +- {np.std(returns):.1f} "
              f"over {self.episodes} episodes", flush=True)


def train(args: TrainArgs) -> dict[str, Any]:
    """Train, checkpoint, evaluate; return (and write) the run's summary."""
    if args.algo not in ALGOS:
        raise ValueError(f"--algo {args.algo!r} unknown; accepted: {', '.join(ALGOS)}")
    if args.arch not in ARCHS:
        raise ValueError(f"--arch {args.arch!r} unknown; accepted: {', '.join(ARCHS)}")
    spec = load_spec(args.env)
    preset = spec.preset(args.preset, args.algo)
    budget = dict(spec.budget(args.budget)["subpolicy"][args.algo])
    timesteps = int(args.timesteps or budget["timesteps"])
    every = int(args.checkpoint_every or budget["checkpoint_every"])
    for name, value in (("timesteps", timesteps), ("checkpoint_every", every), ("eval_episodes", args.eval_episodes)):
        if value <= 0:
            raise ValueError(f"{name} = {value}; must be a positive integer")

    hyperparams = {**preset["hyperparams"], **args.hyperparams}
    where = f"{spec.path}: presets.{args.preset}.{args.algo}.hyperparams" + (" with --hyperparams" if args.hyperparams else "")
    check_noise(args.algo, hyperparams, where)  # before any env is made; a SpecError is a ValueError

    # ---- seeding: everything the run draws from derives from args.seed ----
    torch.set_num_threads(args.threads)
    train_env, eval_env = make_envs(spec, preset, args.seed)
    kwargs = algo_kwargs(args.algo, hyperparams, train_env.action_space, where)
    model = algo_class(args.algo)("MlpPolicy", train_env, seed=args.seed, device="cpu", verbose=0,
                                  policy_kwargs=policy_kwargs(args.algo, args.arch, preset["policy_kwargs"]),
                                  **kwargs)

    args.out.mkdir(parents=True, exist_ok=True)
    callback = CheckpointEvaluation(args.out, eval_env, every, timesteps, args.eval_episodes, args.eval_seed,
                                    args.progress_every)
    print(f"[train] {args.env} {args.algo}-{args.arch} seed {args.seed}: {timesteps} steps, "
          f"checkpoint every {every}, preset {args.preset}, {args.threads} thread(s)", flush=True)
    started = time.monotonic()
    try:
        model.learn(total_timesteps=timesteps, callback=CallbackList([DivergenceCheck(), callback]))
    except ValueError as exc:
        # a NaN parameter inside SB3's update loop surfaces as torch.distributions' argument check
        broken = [name for name, p in model.policy.named_parameters() if not torch.isfinite(p).all()]
        if broken:
            raise Divergence(f"policy parameter {broken[0]} (during an update)", model.num_timesteps,
                             "not finite") from exc
        found = re.match(r"Expected parameter (\w+) .* but found invalid values", str(exc), re.S)
        if found:  # finite but degenerate parameters, e.g. a standard deviation of exactly 0
            raise Divergence(f"the action distribution's {found.group(1)} (during an update)", model.num_timesteps,
                             "invalid (NaN, infinite or out of range)") from exc
        raise
    callback.checkpoint()
    wall = time.monotonic() - started
    train_seconds = wall - callback.eval_seconds

    best = max(callback.checkpoints, key=lambda c: c["mean"])
    summary = {
        "env": args.env, "algo": args.algo, "arch": args.arch, "seed": args.seed, "preset": args.preset,
        "budget": args.budget, "timesteps": int(model.num_timesteps), "checkpoint_every": every,
        "hyperparams": hyperparams, "n_envs": preset["n_envs"], "normalize": bool(preset["normalize"]),
        "time_feature": _time_feature(preset["wrappers"]),
        "eval_episodes": args.eval_episodes, "eval_seed": args.eval_seed, "threads": args.threads,
        "wall_s": wall, "train_s": train_seconds, "eval_s": callback.eval_seconds,
        "train_fps": model.num_timesteps / max(train_seconds, 1e-9),
        "checkpoints": callback.checkpoints,
        "best": {k: best[k] for k in ("step", "mean", "std")},
        "final": {k: callback.checkpoints[-1][k] for k in ("step", "mean", "std")},
        "versions": package_versions(),
        "run": run_record("subpolicy", env=args.env, algo=args.algo, arch=args.arch, seed=args.seed),
    }
    write_json(args.out / "summary.json", summary)
    print(f"[train] done in {wall / 60:.1f} min ({summary['train_fps']:.0f} fps training); "
          f"best {best['mean']:.1f} at step {best['step']}, final {summary['final']['mean']:.1f}", flush=True)
    train_env.close()
    eval_env.close()
    return summary


__all__ = ["TrainArgs", "train", "asdict"]
