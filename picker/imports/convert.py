"""Import one external sub-policy: verify, convert, re-evaluate.

``python -m picker imports convert --env Pendulum-v1 --entry-json '{"name": ..., "algo": ..., "zip": ...}' --index 0
--out results/Pendulum-v1/external/NAME --episodes 10 --eval-seed 1000000``

Steps, in this order (every check happens before any compute):

1. check the entry and name the files it opens (:mod:`picker.imports.sources`); a ``url:`` or ``hub:``
   entry names the cached files of its fetch receipt (``--fetched``, :mod:`picker.imports.fetch`);
2. hash every file, refusing a missing file or an sha256 that differs from the config's,
   before anything is parsed or unpickled;
3. read the zip without unpickling (:mod:`picker.imports.sb3zip`) and the observation statistics
   with a restricted unpickler (:mod:`picker.imports.safe_pickle`); check the declared spaces and the
   statistics against the env's spaces (plus the time feature);
4. rebuild the policy with today's SB3 and save ``policy.zip`` + ``normalization.npz``;
5. load ``policy.zip`` back exactly as a picker does (:meth:`SubPolicy.from_checkpoint`) and run
   ``episodes`` deterministic episodes, resetting with ``eval_seed`` on the first one (the convention of
   trained sub-policies); write ``evaluations.npz/csv`` and ``summary.json``.
"""

from __future__ import annotations

import time
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np

from picker.envspec import EnvSpec, load_spec
from picker.imports.sb3zip import ZipFormatError, declared_space, read_zip, rebuild
from picker.imports.safe_pickle import normalization_from_vecnormalize
from picker.imports.sources import (ExternalError, check_files, parse_entry, resolve_zoo,
                                     time_feature_steps)
from picker.io import atomic_path, package_versions, write_evaluations, write_json
from picker.layout import run_record
from picker.subpolicy import ObsNormalization, SubPolicy


def policy_observation_space(env_space: gym.spaces.Box, time_feature: int | None) -> gym.spaces.Box:
    """The space the policy sees: the env's, plus TimeFeatureWrapper's ``[0, 1]`` feature if any."""
    if time_feature is None:
        return env_space
    low = np.append(env_space.low, 0.0).astype(np.float32)
    high = np.append(env_space.high, 1.0).astype(np.float32)
    return gym.spaces.Box(low, high, dtype=np.float32)


def check_spaces(where: str, data: dict[str, Any], obs_space: gym.spaces.Box, action_space: gym.spaces.Box,
                 env_name: str, time_feature: int | None) -> None:
    """Refuse a zip whose declared spaces differ from the env's (shape; action bounds where readable)."""
    if not isinstance(action_space, gym.spaces.Box) or not isinstance(obs_space, gym.spaces.Box):
        raise ExternalError(f"{where}: env {env_name} has spaces {obs_space} / {action_space}; only Box spaces are supported")
    declared = declared_space(data, "action_space")
    if declared and declared["shape"] is not None and declared["shape"] != action_space.shape:
        raise ExternalError(f"{where}: the zip's action space has shape {declared['shape']} but env {env_name}'s is "
                            f"{action_space} (shape {action_space.shape}); the policy was trained on another env")
    if declared:
        for bound, env_bound in (("low", action_space.low), ("high", action_space.high)):
            value = declared.get(bound)
            if value is not None and value.shape == env_bound.shape and not np.allclose(value, env_bound):
                raise ExternalError(f"{where}: the zip's action space {bound} {value.tolist()} differs from env "
                                    f"{env_name}'s {env_bound.tolist()}; actions would be clipped or scaled wrongly")
    declared = declared_space(data, "observation_space")
    if declared and declared["shape"] is not None and declared["shape"] != obs_space.shape:
        hint = f" (env {obs_space.shape[0] - 1} + time feature)" if time_feature else ""
        raise ExternalError(f"{where}: the zip's observation space has shape {declared['shape']} but the policy would see "
                            f"{obs_space.shape}{hint} on env {env_name}; check the env and the TimeFeatureWrapper setting")


def evaluate(policy: SubPolicy, spec: EnvSpec, episodes: int, eval_seed: int) -> tuple[list[float], list[int]]:
    """Deterministic returns and lengths of ``episodes`` episodes; reset seed ``eval_seed`` on the first only."""
    env = spec.make()
    returns, lengths = [], []
    try:
        for episode in range(episodes):
            obs, _ = env.reset(seed=eval_seed if episode == 0 else None)
            total, t, done = 0.0, 0, False
            while not done:
                obs, reward, terminated, truncated, _ = env.step(policy.act(obs, t))
                total += float(reward)
                t += 1
                done = terminated or truncated
            returns.append(total)
            lengths.append(t)
    finally:
        env.close()
    return returns, lengths


def import_subpolicy(raw_entry: dict[str, Any], index: int, env_name: str, out: Path, episodes: int,
                     eval_seed: int, default_tolerance: float | None = None,
                     fetched: dict[str, Any] | None = None) -> dict[str, Any]:
    """Verify, convert and re-evaluate one external sub-policy; write and return its summary.

    ``fetched`` is the fetch receipt of a url/hub entry (its files are hashed again here before parsing).
    """
    started = time.monotonic()
    spec = load_spec(env_name)
    entry = parse_entry(raw_entry, index, spec.id, fetched)
    if entry.env is not None and entry.env not in (env_name, spec.id):
        raise ExternalError(f"{entry.where}: trained on env {entry.env!r}, but imported for {env_name!r}")
    if entry.expected_return is not None and entry.tolerance is None:
        entry.tolerance = default_tolerance
        if entry.tolerance is None:
            raise ExternalError(f"{entry.where}: expected_return given without tolerance (entry `tolerance` or `external.tolerance`)")
    # ---- 1-2: files and hashes, before anything is parsed ----
    digests = check_files(entry)
    resolve_zoo(entry, spec.id)  # safe YAML; may add vecnormalize.pkl
    digests = check_files(entry)
    time_feature = time_feature_steps(entry.wrappers, entry.where)
    # ---- 3: read without unpickling; check spaces ----
    probe = spec.make()
    env_obs_space, action_space = probe.observation_space, probe.action_space
    probe.close()
    obs_space = policy_observation_space(env_obs_space, time_feature)
    try:
        contents = read_zip(entry.files["model"])
    except ZipFormatError as exc:
        raise ExternalError(f"{entry.where}: {exc}") from exc
    check_spaces(entry.where, contents.data, obs_space, action_space, env_name, time_feature)
    normalization: ObsNormalization | None = None
    norm_file = entry.files.get("normalization")
    if norm_file is not None:
        normalization = (ObsNormalization.load(norm_file) if norm_file.suffix == ".npz"
                         else normalization_from_vecnormalize(norm_file))
        if normalization is not None and normalization.mean.shape != obs_space.shape:
            raise ExternalError(f"{entry.where}: {norm_file} normalises observations of shape {normalization.mean.shape}, "
                                f"but the policy sees {obs_space.shape} on env {env_name}")
    # ---- 4: rebuild and save in the project's format ----
    try:
        rebuilt = rebuild(contents, entry.algo, obs_space, action_space, entry.policy_kwargs, entry.where)
    except ZipFormatError as exc:
        raise ExternalError(str(exc)) from exc
    out.mkdir(parents=True, exist_ok=True)
    policy_path = out / "policy.zip"
    with atomic_path(policy_path) as tmp:
        rebuilt.model.save(tmp)
    norm_path = None
    if normalization is not None:
        norm_path = out / "normalization.npz"
        normalization.save(norm_path)
    # ---- 5: re-evaluate what the pickers will load ----
    policy = SubPolicy.from_checkpoint(entry.name, entry.algo, policy_path, action_space,
                                       normalization=norm_path, time_feature=time_feature)
    returns, lengths = evaluate(policy, spec, episodes, eval_seed)
    write_evaluations(out, [0], [returns], [lengths])  # one evaluation, at step 0
    mean, std = float(np.mean(returns)), float(np.std(returns))
    within = None if entry.expected_return is None else bool(abs(mean - entry.expected_return) <= entry.tolerance)
    stats = {"step": 0, "mean": mean, "std": std}
    summary = {
        "name": entry.name, "env": env_name, "algo": entry.algo, "arch": "external", "seed": None,
        "time_feature": time_feature,
        "checkpoints": [{"step": 0, "path": str(policy_path), "normalization": str(norm_path) if norm_path else None,
                         "mean": mean, "std": std}],
        "best": stats, "final": stats,
        "source": str(entry.source), "source_kind": entry.kind,
        "fetched": None if fetched is None else {k: v for k, v in fetched.items() if k != "files"},
        "source_sha256": digests["model"],
        "files": {role: {"path": str(path), "sha256": digests[role]} for role, path in entry.files.items()},
        "sha256_verified": sorted(entry.expected_sha256),
        "sb3_version": contents.sb3_version, "converted_shared_layers": rebuilt.converted_shared,
        "policy_kwargs": {k: (v.__module__ + "." + v.__name__ if isinstance(v, type) else v)
                          for k, v in rebuilt.policy_kwargs.items()},
        "use_sde": rebuilt.use_sde, "notes": rebuilt.notes,
        "expected_return": entry.expected_return, "tolerance": entry.tolerance, "within_tolerance": within,
        "eval_episodes": episodes, "eval_seed": eval_seed,
        "wall_s": time.monotonic() - started, "versions": package_versions(),
        "run": run_record("external", env=env_name, name=entry.name),
    }
    write_json(out / "summary.json", summary)
    return summary
