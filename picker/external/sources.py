"""External sub-policy entries of the config: which files to open, their hashes, their wrappers.

A config entry (``external.subpolicies[i]``) is either

* ``{name, algo, zip: path, normalization: path?, wrappers: [...]?, policy_kwargs: {...}?}``: an
  SB3 zip, optionally with observation statistics (a zoo/SB3 ``vecnormalize.pkl`` or this
  project's ``.npz``) and the wrappers it was trained with; or
* ``{name, algo, zoo: folder, model: file?}``: an rl-baselines3-zoo run folder holding
  ``<model>`` (default ``<env id>.zip``, else ``best_model.zip``), ``<env id>/config.yml`` and,
  when that config normalises observations, ``<env id>/vecnormalize.pkl``;

plus optional ``sha256`` (a hex string for the model, or ``{model, normalization, config}``),
``expected_return`` and ``tolerance`` (absolute, in return units), and ``env`` (the env it was
trained on; it must then match the env it is imported for).
"""

from __future__ import annotations

import ast
import re
from collections import OrderedDict
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from picker.io import sha256_file

ALGOS = ("ppo", "trpo", "sac")
ROLES = ("model", "normalization", "config")
#: Wrapper names recognised as sb3-contrib's TimeFeatureWrapper (zoo versions moved it around).
TIME_FEATURE_WRAPPERS = {
    "sb3_contrib.common.wrappers.TimeFeatureWrapper",
    "sb3_contrib.common.wrappers.time_feature.TimeFeatureWrapper",
    "utils.wrappers.TimeFeatureWrapper",
    "rl_zoo3.wrappers.TimeFeatureWrapper",
}


class ExternalError(ValueError):
    """An external sub-policy that cannot be imported; the message names the entry, the value and what is accepted."""


@dataclass
class Entry:
    """One checked ``external.subpolicies`` entry.

    Attributes:
        name: member name used by scenarios and reports.
        algo: ppo, trpo or sac (the SB3 class that rebuilds it).
        where: ``"external.subpolicies[i] (name)"``, for messages.
        files: role (model, normalization, config) -> file to open; nothing else is opened.
        expected_sha256: role -> expected hex digest, checked before a file is parsed.
        wrappers: wrapper specs as the zoo writes ``env_wrapper`` (entry ``wrappers`` or zoo config).
        normalize: whether observations are normalised (zoo config ``normalize``; or a normalization file given).
        expected_return, tolerance: the return the source reports and the accepted absolute difference.
    """

    name: str
    algo: str
    where: str
    source: Path
    kind: str
    files: dict[str, Path]
    expected_sha256: dict[str, str]
    wrappers: list[Any] = field(default_factory=list)
    normalize: bool = False
    policy_kwargs: dict[str, Any] | None = None
    expected_return: float | None = None
    tolerance: float | None = None
    env: str | None = None


class _ZooLoader(yaml.SafeLoader):
    """Safe YAML loader that also reads the ``collections.OrderedDict`` tag rl-zoo's ``config.yml`` uses."""


def _ordered_dict(loader: yaml.SafeLoader, node: yaml.Node) -> OrderedDict:
    pairs = loader.construct_sequence(node.value[0], deep=True) if isinstance(node, yaml.SequenceNode) and node.value else []
    return OrderedDict((k, v) for k, v in pairs)


_ZooLoader.add_constructor("tag:yaml.org,2002:python/object/apply:collections.OrderedDict", _ordered_dict)


def read_zoo_config(path: Path) -> dict[str, Any]:
    """rl-zoo's ``config.yml`` (a pickled-looking OrderedDict) as a plain dict, executing nothing."""
    try:
        loaded = yaml.load(path.read_text(), Loader=_ZooLoader)  # noqa: S506 - _ZooLoader is a SafeLoader
    except yaml.YAMLError as exc:
        raise ExternalError(f"{path}: not a readable rl-zoo config.yml ({exc})") from exc
    if not isinstance(loaded, dict):
        raise ExternalError(f"{path}: expected a mapping of hyperparameters, found {type(loaded).__name__}")
    return dict(loaded)


def zoo_normalize(value: Any, where: str) -> bool:
    """Whether a zoo ``normalize`` value normalises observations (``true``, or ``"{'norm_obs': ...}"``)."""
    if value in (None, False, True):
        return bool(value)
    if isinstance(value, str):
        try:
            value = ast.literal_eval(value)
        except (ValueError, SyntaxError) as exc:
            raise ExternalError(f"{where}: normalize {value!r} is neither a bool nor a dict of VecNormalize kwargs") from exc
    if isinstance(value, dict):
        return bool(value.get("norm_obs", True))
    raise ExternalError(f"{where}: normalize {value!r} is neither a bool nor a dict of VecNormalize kwargs")


def time_feature_steps(wrappers: Any, where: str) -> int | None:
    """``max_steps`` of a TimeFeatureWrapper among zoo-style wrappers (None if absent); other wrappers are refused.

    Accepted forms (rl-zoo's ``env_wrapper``): a dotted name, a list of dotted names, a list of
    ``{dotted name: kwargs}``.
    """
    if wrappers in (None, [], ""):
        return None
    items = wrappers if isinstance(wrappers, list) else [wrappers]
    steps = None
    for item in items:
        if isinstance(item, str):
            name, kwargs = item, {}
        elif isinstance(item, dict) and len(item) == 1:
            name, kwargs = next(iter(item.items()))
            kwargs = kwargs or {}
        else:
            raise ExternalError(f"{where}: wrapper {item!r} is neither a dotted name nor {{name: kwargs}}")
        if name not in TIME_FEATURE_WRAPPERS:
            raise ExternalError(f"{where}: wrapper {name!r} cannot be reproduced by the picker; supported: "
                                f"{', '.join(sorted(TIME_FEATURE_WRAPPERS))}")
        steps = int(kwargs.get("max_steps", 1000))
        if steps <= 0:
            raise ExternalError(f"{where}: TimeFeatureWrapper max_steps = {steps}; must be positive")
    return steps


def _expected_hashes(raw: Any, where: str) -> dict[str, str]:
    if raw is None:
        return {}
    hashes = {"model": raw} if isinstance(raw, str) else raw
    if not isinstance(hashes, dict) or set(hashes) - set(ROLES):
        raise ExternalError(f"{where}: sha256 {raw!r} must be a hex string (the model) or a mapping with keys {list(ROLES)}")
    for role, digest in hashes.items():
        if not isinstance(digest, str) or not re.fullmatch(r"[0-9a-fA-F]{64}", digest):
            raise ExternalError(f"{where}: sha256.{role} = {digest!r} is not 64 hex digits")
    return {role: digest.lower() for role, digest in hashes.items()}


def parse_entry(raw: dict[str, Any], index: int, env_id: str) -> Entry:
    """Check one config entry and name the files it opens (for env id ``env_id``); opens nothing yet."""
    name = raw.get("name")
    where = f"external.subpolicies[{index}] ({name!r})"
    if not isinstance(name, str) or not re.fullmatch(r"[A-Za-z0-9][A-Za-z0-9_.-]*", name):
        raise ExternalError(f"{where}: name {name!r} must be letters, digits, '_', '.', '-' (it becomes a folder name)")
    algo = raw.get("algo")
    if algo not in ALGOS:
        raise ExternalError(f"{where}: algo {algo!r} unknown; accepted: {', '.join(ALGOS)}")
    if ("zip" in raw) == ("zoo" in raw):
        raise ExternalError(f"{where}: give exactly one of `zip` (an SB3 model zip) or `zoo` (an rl-baselines3-zoo run folder)")
    expected = _expected_hashes(raw.get("sha256"), where)
    common = dict(name=name, algo=algo, where=where, expected_sha256=expected, policy_kwargs=raw.get("policy_kwargs"),
                  expected_return=raw.get("expected_return"), tolerance=raw.get("tolerance"), env=raw.get("env"))
    if "zip" in raw:
        files = {"model": Path(raw["zip"])}
        if raw.get("normalization"):
            files["normalization"] = Path(raw["normalization"])
        entry = Entry(source=Path(raw["zip"]), kind="zip", files=files, wrappers=raw.get("wrappers") or [],
                      normalize="normalization" in files, **common)
    else:
        folder = Path(raw["zoo"])
        if not folder.is_dir():
            raise ExternalError(f"{where}: zoo folder {folder} does not exist (or is not a folder)")
        if raw.get("model"):
            model = folder / raw["model"]
        else:
            candidates = [folder / f"{env_id}.zip", folder / "best_model.zip"]
            model = next((c for c in candidates if c.is_file()), candidates[0])
        files = {"model": model, "config": folder / env_id / "config.yml"}
        entry = Entry(source=folder, kind="zoo", files=files, **common)
    for role in expected:
        if role not in entry.files and not (role == "normalization" and entry.kind == "zoo"):
            raise ExternalError(f"{where}: sha256.{role} given, but this entry opens no {role} file")
    return entry


def check_files(entry: Entry) -> dict[str, str]:
    """sha256 of every file the entry opens; raise before anything is parsed if one is missing or differs."""
    digests = {}
    for role, path in entry.files.items():
        if not path.is_file():
            raise ExternalError(f"{entry.where}: {role} file {path} does not exist")
        digests[role] = sha256_file(path)
        want = entry.expected_sha256.get(role)
        if want is not None and digests[role] != want:
            raise ExternalError(f"{entry.where}: sha256 of {path} is {digests[role]}, but the config expects {want}; "
                                "refusing to load it (the file changed, or the config names the wrong file)")
    return digests


def resolve_zoo(entry: Entry, env_id: str) -> None:
    """Read a zoo folder's ``config.yml`` (safe YAML) and add ``vecnormalize.pkl`` if it normalises observations."""
    if entry.kind != "zoo":
        return
    config = read_zoo_config(entry.files["config"])
    where = f"{entry.where}: {entry.files['config']}"
    entry.wrappers = config.get("env_wrapper") or []
    entry.normalize = zoo_normalize(config.get("normalize"), where)
    if entry.normalize:
        entry.files["normalization"] = entry.source / env_id / "vecnormalize.pkl"
    elif "normalization" in entry.expected_sha256:
        raise ExternalError(f"{entry.where}: sha256.normalization given, but {entry.files['config']} does not normalise observations")
