"""Read an SB3 zip (1.x or 2.x) without unpickling it and rebuild it as an SB3 2.x model.

An SB3 zip holds ``data`` (JSON; what JSON cannot hold is cloudpickled, with a readable copy of
its first-level attributes beside it), ``policy.pth`` (the policy's state dict) and, among others,
``_stable_baselines3_version``. Acting needs only the spaces, the network's shape
(``policy_kwargs``, ``use_sde``) and the weights, so this module:

* parses ``data`` with :func:`json.loads` and reads the *readable* copies of cloudpickled entries
  (``net_arch`` is stored as JSON there; classes as ``"<class 'torch.nn...LeakyReLU'>"``, which are
  resolved only from an allowlist of packages); the spaces come from the environment, the
  schedules and the optimizer state are not needed;
* loads ``policy.pth`` with ``torch.load(weights_only=True)`` (tensors only, no code);
* builds a fresh model of the same shape with today's SB3 and loads the weights strictly.

SB3 1.x's shared layers (``net_arch=[64, 64, {"pi": [...], "vf": [...]}]``, which SB3 2.x refuses)
become the project's shared trunk (:class:`picker.subpolicies.networks.LeakyTrunk`, a features extractor
shared by actor and critic) with ``mlp_extractor.shared_net.*`` moved to ``features_extractor.shared_net.*``.
"""

from __future__ import annotations

import ast
import importlib
import inspect
import io
import json
import re
import zipfile
import zlib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import torch
from torch import nn

from picker.envspec import OFF_POLICY
from picker.subpolicy import algo_class

#: Packages whose classes a readable ``"<class '...'>"`` entry may name.
ALLOWED_CLASS_PREFIXES = ("torch.nn.", "stable_baselines3.", "sb3_contrib.", "picker.")
#: ``policy_kwargs`` that shape the acting network; the others (optimizer, ...) are dropped.
STRUCTURE_KWARGS = {
    "net_arch", "activation_fn", "log_std_init", "ortho_init", "use_expln", "squash_output", "full_std",
    "features_extractor_class", "features_extractor_kwargs", "share_features_extractor", "normalize_images",
    "n_critics", "clip_mean", "n_quantiles",
}


class ZipFormatError(ValueError):
    """An SB3 zip that cannot be read or rebuilt; the message names the file and the entry."""


@dataclass
class ZipContents:
    """What an SB3 zip says about its policy, read without unpickling.

    Attributes:
        path: the zip file.
        sb3_version: content of ``_stable_baselines3_version`` (``"unknown"`` if absent).
        data: the parsed ``data`` JSON (cloudpickled entries left encoded, never decoded).
        state_dict: ``policy.pth``, the policy's parameters.
    """

    path: Path
    sb3_version: str
    data: dict[str, Any]
    state_dict: dict[str, torch.Tensor]
    notes: list[str] = field(default_factory=list)

    @property
    def major(self) -> int:
        match = re.match(r"(\d+)\.", self.sb3_version)
        return int(match.group(1)) if match else 2


def _check_complete(path: Path, archive: zipfile.ZipFile) -> None:
    """Refuse a zip whose end-of-archive record is not at the end of the file: truncated (a copy or download
    cut short) or with data appended. A truncated SB3 zip would otherwise open as the archive stored inside
    it (policy.pth is itself a zip) and be reported as lacking 'data'."""
    size = path.stat().st_size
    with open(path, "rb") as handle:
        try:
            record = zipfile._EndRecData(handle)  # what ZipFile itself found: (..., comment, location)
        except (OSError, AttributeError):  # pragma: no cover - private helper gone in a future Python
            return
    if record is None:
        return
    end = record[zipfile._ECD_LOCATION] + zipfile.sizeEndCentDir + len(record[zipfile._ECD_COMMENT])
    if end != size:
        raise ZipFormatError(f"{path}: truncated or damaged zip: its end-of-archive record ends at byte {end:,} but "
                             f"the file has {size:,} bytes; copy or download the file again")


def read_zip(path: str | Path) -> ZipContents:
    """Read ``data``, the version and ``policy.pth`` of an SB3 zip (no pickle is executed).

    Every unusable file is refused with one line naming it: missing, not a zip, truncated, an entry
    whose CRC-32 fails, no ``data``/``policy.pth``, ``data`` not JSON, ``policy.pth`` not plain tensors.
    """
    path = Path(path)
    if not path.is_file():
        raise ZipFormatError(f"{path}: missing file; expected an SB3 model zip")
    try:
        archive = zipfile.ZipFile(path)
    except zipfile.BadZipFile as exc:
        raise ZipFormatError(f"{path}: not a zip file, or a truncated one (no end-of-archive record: {exc}); "
                             f"expected an SB3 model zip") from exc
    with archive:
        _check_complete(path, archive)
        try:
            damaged = archive.testzip()  # reads every entry, checking its CRC-32
        except (zipfile.BadZipFile, zlib.error, EOFError, OSError) as exc:
            raise ZipFormatError(f"{path}: damaged zip ({exc}); copy or download the file again") from exc
        if damaged is not None:
            raise ZipFormatError(f"{path}: entry {damaged!r} fails its CRC-32 check (the file is corrupt); "
                                 f"copy or download it again")
        names = set(archive.namelist())
        for needed in ("data", "policy.pth"):
            if needed not in names:
                raise ZipFormatError(f"{path}: no {needed!r} in the zip (it has {sorted(names)}); expected an SB3 model zip")
        try:
            data = json.loads(archive.read("data").decode())
        except (UnicodeDecodeError, json.JSONDecodeError) as exc:
            raise ZipFormatError(f"{path}: 'data' is not JSON ({exc})") from exc
        version = archive.read("_stable_baselines3_version").decode().strip() if "_stable_baselines3_version" in names else "unknown"
        try:
            state = torch.load(io.BytesIO(archive.read("policy.pth")), map_location="cpu", weights_only=True)
        except Exception as exc:  # weights_only refuses anything but tensors and plain containers
            raise ZipFormatError(f"{path}: policy.pth is not a plain state dict of tensors ({exc})") from exc
    if not isinstance(state, dict) or not all(isinstance(v, torch.Tensor) for v in state.values()):
        raise ZipFormatError(f"{path}: policy.pth holds {type(state).__name__}, expected a state dict of tensors")
    if version != "unknown" and not re.match(r"[12]\.", version):
        raise ZipFormatError(f"{path}: saved by stable-baselines3 {version}, which this importer cannot read; "
                             f"accepted: SB3 1.x and 2.x zips")
    return ZipContents(path, version, data, dict(state))


def _class_from_text(text: str, where: str) -> type:
    match = re.fullmatch(r"<class '([\w.]+)'>", text.strip())
    if not match:
        raise ZipFormatError(f"{where}: {text!r} is not a class reference")
    dotted = match.group(1)
    if not dotted.startswith(ALLOWED_CLASS_PREFIXES):
        raise ZipFormatError(f"{where}: class {dotted} is outside the allowed packages "
                             f"({', '.join(p.rstrip('.') for p in ALLOWED_CLASS_PREFIXES)}); give the entry's "
                             "`policy_kwargs` in the config instead")
    module, _, name = dotted.rpartition(".")
    try:
        return getattr(importlib.import_module(module), name)
    except (ImportError, AttributeError) as exc:
        raise ZipFormatError(f"{where}: cannot import {dotted} ({exc})") from exc


def _readable_value(value: Any, where: str) -> Any:
    """A readable copy's value: JSON as is, ``"<class ...>"`` resolved, other text as a Python literal."""
    if not isinstance(value, str):
        return value
    if value.startswith("<class '"):
        return _class_from_text(value, where)
    try:
        return ast.literal_eval(value)
    except (ValueError, SyntaxError):
        return value


def readable_entry(data: dict[str, Any], key: str, where: str, resolve: set[str] | None = None) -> Any:
    """``data[key]`` without unpickling: plain JSON, or the readable attributes of a cloudpickled entry.

    ``resolve``: the attributes whose text is turned into values (classes, literals); the others stay
    text, so that a class nobody needs (A2C's ``optimizer_class: RMSprop``) is never imported.
    """
    if key not in data:
        return None
    item = data[key]
    if isinstance(item, dict) and ":serialized:" in item:
        return {k: _readable_value(v, f"{where}: data[{key!r}][{k!r}]") if resolve is None or k in resolve else v
                for k, v in item.items() if k not in (":type:", ":serialized:")}
    return item


def declared_space(data: dict[str, Any], key: str) -> dict[str, Any] | None:
    """Shape and bounds a zip declares for ``observation_space`` / ``action_space`` (readable copy), if any."""
    item = data.get(key)
    if not isinstance(item, dict):
        return None
    shape = item.get("_shape", item.get("shape"))
    if isinstance(shape, str):
        try:
            shape = ast.literal_eval(shape)
        except (ValueError, SyntaxError):
            shape = None
    out: dict[str, Any] = {"type": item.get(":type:", "?"), "shape": tuple(shape) if shape is not None else None}
    for bound in ("low", "high"):
        value = item.get(bound)
        try:
            if isinstance(value, str):
                value = np.array(value.strip("[]").split(), dtype=np.float64)
            out[bound] = np.asarray(value, np.float64) if value is not None else None
        except ValueError:
            out[bound] = None
    return out


def split_net_arch(net_arch: Any) -> tuple[list[int], dict[str, list[int]] | None]:
    """SB3 1.x ``net_arch`` list -> (shared layer widths, head dict or None); a dict has no shared layers."""
    if net_arch is None:
        return [], None
    if isinstance(net_arch, dict):
        return [], dict(net_arch)
    shared: list[int] = []
    heads = None
    for item in net_arch:
        if isinstance(item, int):
            if heads is not None:
                raise ZipFormatError(f"net_arch {net_arch!r}: shared layers after the head dict")
            shared.append(int(item))
        elif isinstance(item, dict):
            heads = {k: list(v) for k, v in item.items()}
        else:
            raise ZipFormatError(f"net_arch {net_arch!r}: item {item!r} is neither a width nor a dict")
    return shared, heads


@dataclass
class Rebuilt:
    """A rebuilt SB3 2.x model and how it was obtained."""

    model: Any
    policy_kwargs: dict[str, Any]
    use_sde: bool
    converted_shared: bool
    notes: list[str]


class _SpacesOnly(gym.Env):
    """An env that only declares spaces: enough for SB3 to build a model of the right shape."""

    def __init__(self, observation_space: gym.spaces.Box, action_space: gym.spaces.Box) -> None:
        self.observation_space, self.action_space = observation_space, action_space

    def reset(self, *, seed: int | None = None, options: dict | None = None):  # pragma: no cover - never stepped
        raise RuntimeError("_SpacesOnly is never reset: it only gives a model its spaces")

    def step(self, action):  # pragma: no cover - never stepped
        raise RuntimeError("_SpacesOnly is never stepped")


def target_policy_kwargs(algo: str, source_kwargs: dict[str, Any], where: str,
                         sb3_major: int = 1) -> tuple[dict[str, Any], bool, list[str]]:
    """SB3 2.x ``policy_kwargs`` for a source's kwargs: (kwargs, shared layers converted?, notes).

    Only SB3 1.x reads a ``net_arch`` list as shared layers (``[64, 64, {pi, vf}]``, or ``[64, 64]``:
    all shared); SB3 2.x reads ``[64, 64]`` as the same widths for both heads, so 2.x kwargs are kept.
    """
    from picker.subpolicies.networks import LeakyTrunk

    notes = [f"dropped policy_kwargs {k!r} (not needed to act)" for k in sorted(set(source_kwargs) - STRUCTURE_KWARGS)]
    kwargs = {k: v for k, v in source_kwargs.items() if k in STRUCTURE_KWARGS}
    converted = False
    if algo not in OFF_POLICY and sb3_major < 2 and isinstance(kwargs.get("net_arch"), list):
        shared, heads = split_net_arch(kwargs["net_arch"])
        heads = {"pi": list((heads or {}).get("pi", [])), "vf": list((heads or {}).get("vf", []))}
        if shared:
            activation = kwargs.get("activation_fn", nn.Tanh)
            if activation is not nn.LeakyReLU:
                raise ZipFormatError(f"{where}: shared layers {shared} with activation {getattr(activation, '__name__', activation)}; "
                                     "only the paper's LeakyReLU shared trunk converts (picker.subpolicies.networks.LeakyTrunk)")
            if kwargs.get("features_extractor_class") not in (None,) and "Flatten" not in kwargs["features_extractor_class"].__name__:
                raise ZipFormatError(f"{where}: shared layers on top of a custom features extractor cannot be converted")
            kwargs.update(features_extractor_class=LeakyTrunk, features_extractor_kwargs={"hidden": shared},
                          share_features_extractor=True)
            converted = True
            notes.append(f"converted SB3 1.x shared layers {shared} onto LeakyTrunk(hidden={shared})")
        kwargs["net_arch"] = heads
    return kwargs, converted, notes


def _remap_shared(state: dict[str, torch.Tensor], target_keys: list[str]) -> dict[str, torch.Tensor]:
    """Rename ``mlp_extractor.shared_net.*`` to the trunk's keys under every alias of the features extractor."""
    out = {k: v for k, v in state.items() if not k.startswith("mlp_extractor.shared_net.")}
    for key in target_keys:
        for prefix in ("features_extractor.", "pi_features_extractor.", "vf_features_extractor."):
            if key.startswith(prefix + "shared_net."):
                source = "mlp_extractor." + key[len(prefix):]
                if source in state:
                    out[key] = state[source]
    return out


def rebuild(contents: ZipContents, algo: str, observation_space: gym.spaces.Box, action_space: gym.spaces.Box,
            override_kwargs: dict[str, Any] | None = None, where: str = "") -> Rebuilt:
    """A fresh SB3 2.x model of ``algo`` with the zip's network and weights, on the given spaces.

    Args:
        observation_space: what the policy sees (the env's, plus the time feature if any).
        action_space: the env's action space.
        override_kwargs: ``policy_kwargs`` from the config, replacing the zip's own.
    """
    where = where or str(contents.path)
    if override_kwargs is not None:
        from picker.subpolicies.networks import resolve_policy_kwargs

        source_kwargs = resolve_policy_kwargs(override_kwargs)
    else:
        source_kwargs = readable_entry(contents.data, "policy_kwargs", where, resolve=STRUCTURE_KWARGS) or {}
    kwargs, converted, notes = target_policy_kwargs(algo, dict(source_kwargs), where, contents.major)
    use_sde = bool(contents.data.get("use_sde", False))
    cls = algo_class(algo)
    # an off-policy model gets a one-transition replay buffer: acting needs none
    extra: dict[str, Any] = {"buffer_size": 1, "learning_starts": 0} if algo in OFF_POLICY else {}
    if "use_sde" in inspect.signature(cls.__init__).parameters:
        extra["use_sde"] = use_sde
    elif use_sde:
        raise ZipFormatError(f"{where}: the zip says use_sde = true, but {algo} has no gSDE; is `algo: {algo}` right?")
    env = _SpacesOnly(observation_space, action_space)
    try:
        model = cls("MlpPolicy", env, policy_kwargs=kwargs, device="cpu", seed=0, verbose=0, **extra)
    except Exception as exc:
        raise ZipFormatError(f"{where}: SB3 cannot build a {algo} MlpPolicy with policy_kwargs {kwargs!r} ({exc})") from exc
    state = contents.state_dict
    target = model.policy.state_dict()
    if converted:
        state = _remap_shared(state, list(target))
    missing = sorted(set(target) - set(state))
    unexpected = sorted(set(state) - set(target))
    if missing or unexpected:
        raise ZipFormatError(f"{where}: policy.pth does not fit a {algo} policy with policy_kwargs {kwargs!r}: "
                             f"missing {missing}, unexpected {unexpected}")
    wrong = [f"{k}: zip {tuple(state[k].shape)} vs model {tuple(target[k].shape)}" for k in target
             if tuple(state[k].shape) != tuple(target[k].shape)]
    if wrong:
        raise ZipFormatError(f"{where}: weight shapes do not fit the env's spaces "
                             f"(obs {observation_space.shape}, action {action_space.shape}): {'; '.join(wrong)}")
    model.policy.load_state_dict(state, strict=True)
    model.policy.set_training_mode(False)
    return Rebuilt(model, kwargs, use_sde, converted, notes)
