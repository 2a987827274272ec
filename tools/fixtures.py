"""Test fixture generator: external checkpoints to import, what the tests and ``config/external.yaml`` point at.

Not part of the ``picker`` package: the tests import it (``from tools.fixtures import ...``; pytest puts
the repository root on ``sys.path``, see pyproject.toml), and from the repository root

    .venv/bin/python -m tools.fixtures fixtures/external [--env Pendulum-v1] [--steps 512]

writes

* ``sb3-2x-ppo.zip`` — a tiny PPO trained and saved with today's SB3 (2.x); likewise
  ``sb3-2x-{a2c,ddpg,td3,tqc}.zip``, one for each algorithm the paper did not use;
* ``sb3-1x-sac.zip`` — a tiny SAC trained today, rewritten as an SB3 1.x zip saved under the old
  ``gym`` package: version ``1.6.2`` and spaces that pickle ``gym.spaces.box.Box``, so that plain
  ``SAC.load`` fails with ``No module named 'gym'``, as it does on real 1.x zips;
* ``sb3-1x-shared-ppo.zip`` — written by hand: the ``data`` JSON of an SB3 1.x PPO with the paper's
  shared ``net_arch=[64, 64, {"vf": [64, 64], "pi": [64, 64]}]`` (LeakyReLU) and a ``policy.pth`` with
  the 1.x state-dict keys (seeded random weights: untrained);
* ``zoo/ppo/<env id>_1/`` — an rl-baselines3-zoo run folder: a PPO trained with TimeFeatureWrapper and
  VecNormalize, ``<env id>.zip`` (rewritten as SB3 1.x, as the zoo's published agents are),
  ``<env id>/config.yml`` (the zoo's OrderedDict YAML naming
  ``sb3_contrib.common.wrappers.TimeFeatureWrapper`` and ``normalize: true``) and
  ``<env id>/vecnormalize.pkl`` pickling old-gym spaces;
* ``zoo/{a2c,ddpg,td3,tqc}/<env id>_1/`` — the same for the other algorithms, set up as the zoo's
  AntBulletEnv-v0 agents are: A2C with VecNormalize and no wrapper; DDPG, TD3 and TQC with
  TimeFeatureWrapper and no normalisation (their ``config.yml`` spells action noise and
  ``train_freq`` as the zoo does);
* ``manifest.json`` — every file's sha256 (for ``sha256:`` in a config).

:func:`write_hub_cache` lays such a zoo folder out as the Hugging Face Hub client's cache of an
rl-zoo agent repo (``models--<owner>--<name>/{blobs,snapshots/<commit>,refs/main}``), so that
``hub:`` sources can be tested offline (``HF_HUB_OFFLINE=1``).

Training is seeded, so the weights are the same on every run (the zip bytes are not: zips hold
timestamps and system info).
"""

from __future__ import annotations

import argparse
import base64
import contextlib
import io
import json
import pickle
import sys
import types
import zipfile
from collections import OrderedDict
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import torch
import yaml
from stable_baselines3.common.save_util import data_to_json

from picker.envspec import OFF_POLICY, load_spec
from picker.io import atomic_path, sha256_file, write_json
from picker.subpolicy import algo_class

OLD_SB3_VERSION = "1.6.2"
SHARED_NET_ARCH = [64, 64, {"vf": [64, 64], "pi": [64, 64]}]


@contextlib.contextmanager
def fake_gym() -> Iterator[type]:
    """Install a stand-in ``gym`` package (``gym.spaces.box.Box``) for pickling, as old SB3 zips did.

    Yields the stand-in Box class; removes the modules afterwards, so unpickling the result
    fails exactly as a real old-gym pickle does where ``gym`` is not installed.
    """
    names = ["gym", "gym.spaces", "gym.spaces.box"]
    saved = {n: sys.modules.get(n) for n in names}
    modules = {n: types.ModuleType(n) for n in names}
    box = type("Box", (), {"__module__": "gym.spaces.box", "__doc__": "gym 0.21 Box stand-in"})
    modules["gym.spaces.box"].Box = box
    modules["gym"].spaces = modules["gym.spaces"]
    modules["gym.spaces"].box = modules["gym.spaces.box"]
    sys.modules.update(modules)
    try:
        yield box
    finally:
        for name, module in saved.items():
            if module is None:
                sys.modules.pop(name, None)
            else:
                sys.modules[name] = module


def old_gym_box(box_class: type, space: gym.spaces.Box) -> Any:
    """A stand-in old-gym Box with gym 0.21's attributes (``low, high, _shape, dtype, ...``)."""
    old = box_class.__new__(box_class)
    old.__dict__.update(dtype=space.dtype, _shape=tuple(space.shape), low=space.low.copy(), high=space.high.copy(),
                        bounded_below=space.bounded_below.copy(), bounded_above=space.bounded_above.copy(),
                        _np_random=None)
    return old


def _write_zip(path: Path, members: dict[str, bytes]) -> None:
    with atomic_path(path) as tmp:
        with zipfile.ZipFile(tmp, "w") as archive:
            for name, content in members.items():
                archive.writestr(name, content)


def _torch_bytes(obj: Any) -> bytes:
    buffer = io.BytesIO()
    torch.save(obj, buffer)
    return buffer.getvalue()


def as_sb3_1x(source: Path, target: Path) -> None:
    """Rewrite an SB3 2.x zip as a 1.x zip saved under old gym (spaces pickle ``gym.spaces.box.Box``).

    The policy_kwargs are kept as they are: give the source a dict ``net_arch`` (or none), which
    means the same in both versions (a list of widths means shared layers in 1.x).
    """
    with zipfile.ZipFile(source) as archive:
        members = {name: archive.read(name) for name in archive.namelist()}
    data = json.loads(members["data"])
    # real 1.x zips keep the 1.x version and no observation space in gymnasium's form
    from stable_baselines3.common.save_util import json_to_data

    spaces = json_to_data(json.dumps({k: data[k] for k in ("observation_space", "action_space")}))
    with fake_gym() as box:
        old = {k: old_gym_box(box, v) for k, v in spaces.items()}
        data.update(json.loads(data_to_json(old)))
    members["data"] = json.dumps(data, indent=4).encode()
    members["_stable_baselines3_version"] = OLD_SB3_VERSION.encode()
    _write_zip(target, members)


def shared_state_dict(obs_dim: int, act_dim: int, seed: int = 0) -> dict[str, torch.Tensor]:
    """Seeded weights with SB3 1.x's keys for ``net_arch=[64, 64, {vf: [64, 64], pi: [64, 64]}]``."""
    generator = torch.Generator().manual_seed(seed)

    def linear(prefix: str, fan_in: int, fan_out: int) -> dict[str, torch.Tensor]:
        scale = 1.0 / np.sqrt(fan_in)
        return {f"{prefix}.weight": (torch.rand(fan_out, fan_in, generator=generator) * 2 - 1) * scale,
                f"{prefix}.bias": (torch.rand(fan_out, generator=generator) * 2 - 1) * scale}

    state: dict[str, torch.Tensor] = {}
    state |= linear("mlp_extractor.shared_net.0", obs_dim, 64) | linear("mlp_extractor.shared_net.2", 64, 64)
    state |= linear("mlp_extractor.policy_net.0", 64, 64) | linear("mlp_extractor.policy_net.2", 64, 64)
    state |= linear("mlp_extractor.value_net.0", 64, 64) | linear("mlp_extractor.value_net.2", 64, 64)
    state |= linear("action_net", 64, act_dim) | linear("value_net", 64, 1)
    state["log_std"] = torch.zeros(act_dim)
    return state


def write_shared_1x_zip(path: Path, observation_space: gym.spaces.Box, action_space: gym.spaces.Box,
                        seed: int = 0) -> dict[str, torch.Tensor]:
    """Hand-write an SB3 1.x PPO zip with the paper's shared net_arch; return its state dict."""
    state = shared_state_dict(observation_space.shape[0], action_space.shape[0], seed)
    kwargs = {"net_arch": SHARED_NET_ARCH, "activation_fn": torch.nn.LeakyReLU}
    with fake_gym() as box:
        data = json.loads(data_to_json({
            "policy_kwargs": kwargs,
            "observation_space": old_gym_box(box, observation_space),
            "action_space": old_gym_box(box, action_space),
        }))
    # a 1.x schedule and class reference whose pickles do not load here (never decoded on import)
    unloadable = base64.b64encode(pickle.dumps(None)[:2] + b"cgym.utils\nschedule\n.").decode()
    data |= {
        "policy_class": {":type:": "<class 'abc.ABCMeta'>", ":serialized:": unloadable,
                         "__module__": "stable_baselines3.common.policies"},
        "lr_schedule": {":type:": "<class 'function'>", ":serialized:": unloadable},
        "clip_range": {":type:": "<class 'function'>", ":serialized:": unloadable},
        "use_sde": False, "sde_sample_freq": -1, "num_timesteps": 0, "n_envs": 1, "gamma": 0.99,
    }
    _write_zip(path, {"data": json.dumps(data, indent=4).encode(), "policy.pth": _torch_bytes(state),
                      "pytorch_variables.pth": _torch_bytes({}),
                      "_stable_baselines3_version": OLD_SB3_VERSION.encode(),
                      "system_info.txt": b"- OS: fixture\n- Python: 3.8\n- Stable-Baselines3: 1.6.2\n- Gym: 0.21.0\n"})
    return state


#: Algorithms with a fixture beside the paper's three (an SB3 2.x zip and a zoo run folder each).
NEW_ALGOS = ("a2c", "ddpg", "td3", "tqc")
#: How the zoo's AntBulletEnv-v0 agent of each algorithm was run (hyperparams/<algo>.yml): whether it
#: normalises observations, whether it adds TimeFeatureWrapper, and config.yml keys only the zoo reads.
ZOO_SETUPS: dict[str, dict[str, Any]] = {
    "ppo": {"normalize": True, "time_feature": True, "extra": {"n_envs": 1, "n_steps": 256, "batch_size": 64}},
    "a2c": {"normalize": True, "time_feature": False,
            "extra": {"n_envs": 4, "n_steps": 8, "use_rms_prop": True, "use_sde": True, "learning_rate": "lin_0.00096"}},
    "ddpg": {"normalize": False, "time_feature": True,
             "extra": {"noise_type": "normal", "noise_std": 0.1, "train_freq": [1, "episode"], "gradient_steps": -1}},
    "td3": {"normalize": False, "time_feature": True,
            "extra": {"noise_type": "normal", "noise_std": 0.1, "train_freq": [1, "episode"], "gradient_steps": -1}},
    "tqc": {"normalize": False, "time_feature": True,
            "extra": {"ent_coef": "auto", "train_freq": 64, "gradient_steps": 64, "use_sde": True}},
}


def train_tiny(algo: str, env: Any, steps: int, seed: int = 0, **kwargs: Any) -> Any:
    """A seeded model of ``algo`` trained ``steps`` env steps with small rollouts (fixture quality only)."""
    if algo in OFF_POLICY:
        extra: dict[str, Any] = {"learning_starts": 100, "buffer_size": 10_000}
    elif algo == "a2c":
        extra = {"n_steps": 8}
    else:
        extra = {"n_steps": 256, "batch_size": 64}
    if algo == "trpo":
        extra.pop("batch_size")
    model = algo_class(algo)("MlpPolicy", env, seed=seed, device="cpu", verbose=0, **(extra | kwargs))
    model.learn(steps)
    return model


def write_zoo_folder(root: Path, env_name: str, steps: int, seed: int = 0, algo: str = "ppo") -> Path:
    """An rl-zoo run folder (``<algo>/<env id>_1``) of a tiny ``algo`` set up as in :data:`ZOO_SETUPS`.

    The zip is rewritten as SB3 1.x under old gym, as are ``vecnormalize.pkl``'s spaces (if any).
    """
    from sb3_contrib.common.wrappers import TimeFeatureWrapper
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import VecNormalize

    if algo not in ZOO_SETUPS:
        raise ValueError(f"no zoo fixture for algo {algo!r}; known: {', '.join(ZOO_SETUPS)}")
    setup = ZOO_SETUPS[algo]
    spec = load_spec(env_name)
    max_steps = spec.max_episode_steps
    make = (lambda: TimeFeatureWrapper(spec.make(), max_steps=max_steps)) if setup["time_feature"] else spec.make
    venv = make_vec_env(make, n_envs=1, seed=seed)
    if setup["normalize"]:
        venv = VecNormalize(venv)
    model = train_tiny(algo, venv, steps, seed)
    folder = root / algo / f"{spec.id}_1"
    (folder / spec.id).mkdir(parents=True, exist_ok=True)
    with atomic_path(folder / f"{spec.id}.zip") as tmp:
        model.save(tmp)
    as_sb3_1x(folder / f"{spec.id}.zip", folder / f"{spec.id}.zip")
    if setup["normalize"]:
        saved = (venv.observation_space, venv.action_space)
        with fake_gym() as box:
            venv.observation_space, venv.action_space = (old_gym_box(box, s) for s in saved)
            with atomic_path(folder / spec.id / "vecnormalize.pkl") as tmp:
                tmp.write_bytes(pickle.dumps(venv))
        venv.observation_space, venv.action_space = saved
    config = {"n_timesteps": float(steps), "normalize": setup["normalize"], "policy": "MlpPolicy", **setup["extra"]}
    if setup["time_feature"]:
        config["env_wrapper"] = [{"sb3_contrib.common.wrappers.TimeFeatureWrapper": {"max_steps": max_steps}}]
    hyperparams = OrderedDict(sorted(config.items()))
    with atomic_path(folder / spec.id / "config.yml") as tmp:
        tmp.write_text(yaml.dump(hyperparams))  # the zoo's own format: !!python/object/apply:collections.OrderedDict
    return folder


def write_hub_cache(cache: Path, repo: str, zoo_folder: Path, env_id: str, commit: str = "c0ffee" * 6 + "c0ff",
                    branch: str = "main") -> Path:
    """The hub client's cache of repo ``repo`` at ``commit`` holding a zoo run folder's files under the hub's names.

    As rl-zoo pushes agents: ``<repo name>.zip``, ``config.yml`` and (if present) ``vec_normalize.pkl``.
    Blobs are named by their sha256 (as LFS files are) and linked from ``snapshots/<commit>/``;
    ``refs/<branch>`` names the commit. Returns the snapshot folder.
    """
    storage = cache / ("models--" + repo.replace("/", "--"))
    snapshot = storage / "snapshots" / commit
    snapshot.mkdir(parents=True, exist_ok=True)
    (storage / "blobs").mkdir(exist_ok=True)
    sources = {f"{repo.split('/', 1)[1]}.zip": zoo_folder / f"{env_id}.zip",
               "config.yml": zoo_folder / env_id / "config.yml",
               "vec_normalize.pkl": zoo_folder / env_id / "vecnormalize.pkl"}
    for name, source in sources.items():
        if not source.is_file():
            continue
        blob = storage / "blobs" / sha256_file(source)
        blob.write_bytes(source.read_bytes())
        link = snapshot / name
        link.unlink(missing_ok=True)
        link.symlink_to(Path("..", "..", "blobs", blob.name))
    (storage / "refs").mkdir(exist_ok=True)
    (storage / "refs" / branch).write_text(commit)
    return snapshot


def make_fixtures(out: Path, env_name: str = "Pendulum-v1", steps: int = 512, seed: int = 0) -> dict[str, Any]:
    """Write every fixture under ``out``; return the manifest (file -> sha256)."""
    spec = load_spec(env_name)
    out.mkdir(parents=True, exist_ok=True)
    env = spec.make()
    ppo = train_tiny("ppo", env, steps, seed)
    with atomic_path(out / "sb3-2x-ppo.zip") as tmp:
        ppo.save(tmp)
    sac = train_tiny("sac", env, max(200, steps // 2), seed)
    with atomic_path(out / "sac-2x.zip") as tmp:
        sac.save(tmp)
    as_sb3_1x(out / "sac-2x.zip", out / "sb3-1x-sac.zip")
    (out / "sac-2x.zip").unlink()
    write_shared_1x_zip(out / "sb3-1x-shared-ppo.zip", env.observation_space, env.action_space, seed)
    for algo in NEW_ALGOS:
        model = train_tiny(algo, env, steps if algo not in OFF_POLICY else max(200, steps // 2), seed)
        with atomic_path(out / f"sb3-2x-{algo}.zip") as tmp:
            model.save(tmp)
    env.close()
    zoo = write_zoo_folder(out / "zoo", env_name, steps, seed)
    zoo_folders = {algo: str(write_zoo_folder(out / "zoo", env_name, steps if algo not in OFF_POLICY else max(200, steps // 2),
                                              seed, algo)) for algo in NEW_ALGOS}
    files = sorted(p for p in out.rglob("*") if p.is_file() and p.name != "manifest.json")
    manifest = {"env": env_name, "steps": steps, "seed": seed, "zoo_folder": str(zoo), "zoo_folders": zoo_folders,
                "sha256": {str(p.relative_to(out)): sha256_file(p) for p in files}}
    write_json(out / "manifest.json", manifest)
    return manifest


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m tools.fixtures", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("out", type=Path, nargs="?", default=Path("fixtures/external"), help="output folder")
    parser.add_argument("--env", default="Pendulum-v1", help="env spec name (envs/<env>.yaml)")
    parser.add_argument("--steps", type=int, default=512, help="training steps of each tiny model")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(sys.argv[1:] if argv is None else argv)
    torch.set_num_threads(1)
    manifest = make_fixtures(args.out, args.env, args.steps, args.seed)
    for name, digest in manifest["sha256"].items():
        print(f"{digest}  {args.out / name}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
