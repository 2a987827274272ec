"""External sub-policy entries of the config: which files to open, their hashes, their wrappers.

A config entry (``external.subpolicies[i]``) is either

* ``{name, algo, zip: path, normalization: path?, wrappers: [...]?, policy_kwargs: {...}?}``: an
  SB3 zip, optionally with observation statistics (a zoo/SB3 ``vecnormalize.pkl`` or this
  project's ``.npz``) and the wrappers it was trained with; or
* ``{name, algo, zoo: folder, model: file?}``: an rl-baselines3-zoo run folder holding
  ``<model>`` (default ``<env id>.zip``, else ``best_model.zip``), ``<env id>/config.yml`` and,
  when that config normalises observations, ``<env id>/vecnormalize.pkl``;
* ``{name, algo, url: http(s)://... or file://..., normalization: path?, wrappers: [...]?}``: an SB3
  zip downloaded by the fetch step (:mod:`picker.imports.fetch`) into a cache, pinned by ``sha256``
  or, with ``sha256_policy: trust-on-first-use``, by the hash seen at first download;
* ``{name, algo, hub: owner/repo, revision: commit, model: file?}``: an rl-baselines3-zoo agent on
  the Hugging Face Hub (``<repo name>.zip``, ``config.yml``, ``vec_normalize.pkl``), read like a zoo
  run folder once fetched;

plus optional ``sha256`` (a hex string for the model, or ``{model, normalization, config}``),
``expected_return`` and ``tolerance`` (absolute, in return units), and ``env`` (the env it was
trained on; it must then match the env it is imported for).

``url`` and ``hub`` entries open nothing at DAG time: the fetch job writes a receipt (the cached
files and their verified sha256) and the import job builds its :class:`Entry` from that receipt.
"""

from __future__ import annotations

import ast
import re
from collections import OrderedDict
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any
from urllib.parse import unquote, urlsplit

import yaml

from picker.envspec import ALGOS
from picker.io import sha256_file
from picker.schema import schema_default

ROLES = ("model", "normalization", "config")
#: Where an entry's files come from; exactly one of these keys names the source.
SOURCE_KINDS = {
    "zip": "an SB3 model zip",
    "zoo": "an rl-baselines3-zoo run folder",
    "url": "an http(s):// or file:// URL of an SB3 zip",
    "hub": "a Hugging Face Hub repo owner/name of an rl-baselines3-zoo agent",
}
REMOTE_KINDS = ("url", "hub")
URL_SCHEMES = ("http", "https", "file")
#: ``require``: a url entry must give sha256 and a hub entry a commit revision; ``trust-on-first-use``:
#: the hash (or commit) seen at the first fetch is recorded in the cache and enforced afterwards.
SHA256_POLICIES = ("require", "trust-on-first-use")
COMMIT = re.compile(r"[0-9a-f]{40}")
HUB_REPO = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.-]*/[A-Za-z0-9][A-Za-z0-9_.-]*")
#: Keys that only some source kinds read; elsewhere they would be silently ignored, so they are refused.
_KIND_KEYS = {"normalization": ("zip", "url"), "wrappers": ("zip", "url"), "model": ("zoo", "hub"),
              "revision": ("hub",)}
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
        algo: one of :data:`picker.envspec.ALGOS` (the SB3 / sb3-contrib class that rebuilds it).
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
    source: Path | str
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


def expected_hashes(raw: Any, where: str) -> dict[str, str]:
    if raw is None:
        return {}
    hashes = {"model": raw} if isinstance(raw, str) else raw
    if not isinstance(hashes, dict) or set(hashes) - set(ROLES):
        raise ExternalError(f"{where}: sha256 {raw!r} must be a hex string (the model) or a mapping with keys {list(ROLES)}")
    for role, digest in hashes.items():
        if not isinstance(digest, str) or not re.fullmatch(r"[0-9a-fA-F]{64}", digest):
            raise ExternalError(f"{where}: sha256.{role} = {digest!r} is not 64 hex digits")
    return {role: digest.lower() for role, digest in hashes.items()}


def entry_where(raw: Any, index: int) -> str:
    """``external.subpolicies[i] ('name')``: how every message names an entry."""
    name = raw.get("name") if isinstance(raw, dict) else None
    return f"external.subpolicies[{index}] ({name!r})"


def source_kind(raw: dict[str, Any], where: str) -> str:
    """Which of zip/zoo/url/hub names the entry's source (exactly one must)."""
    given = [kind for kind in SOURCE_KINDS if kind in raw]
    if len(given) != 1:
        accepted = "; ".join(f"`{k}` ({v})" for k, v in SOURCE_KINDS.items())
        raise ExternalError(f"{where}: give exactly one of {accepted}; found {', '.join(given) or 'none'}")
    kind = given[0]
    for key, kinds in _KIND_KEYS.items():
        if key in raw and kind not in kinds:
            raise ExternalError(f"{where}: `{key}` is read only with {' or '.join(f'`{k}`' for k in kinds)}, "
                                f"not with `{kind}`")
    return kind


def sha256_policy(raw: dict[str, Any], default: str, where: str) -> str:
    """The entry's ``sha256_policy``, else the external section's ``default``."""
    policy = raw.get("sha256_policy", default)
    if policy not in SHA256_POLICIES:
        raise ExternalError(f"{where}: sha256_policy {policy!r} unknown; accepted: {', '.join(SHA256_POLICIES)}")
    return policy


def url_filename(url: str, where: str) -> str:
    """The file name a URL ends in (percent-decoded): the cached copy keeps it."""
    path = unquote(urlsplit(url).path)
    name = path.rstrip("/").rsplit("/", 1)[-1]
    if not name or name in (".", ".."):
        raise ExternalError(f"{where}: url {url!r} does not end in a file name")
    return name


def check_remote(raw: dict[str, Any], kind: str, policy: str, where: str) -> None:
    """Static checks of a url or hub entry: scheme, repo id, pins. Touches neither the network nor the cache."""
    hashes = expected_hashes(raw.get("sha256"), where)
    if kind == "url":
        url = raw["url"]
        scheme = urlsplit(url).scheme if isinstance(url, str) else None
        if scheme not in URL_SCHEMES:
            raise ExternalError(f"{where}: url {url!r} has scheme {scheme!r}; accepted: {', '.join(URL_SCHEMES)}")
        url_filename(url, where)
        if "model" not in hashes and policy == "require":
            raise ExternalError(f"{where}: url {url} has no sha256; give `sha256: <64 hex digits>` of the file, or set "
                                "`sha256_policy: trust-on-first-use` (on the entry or under `external`) to record the "
                                "hash seen at the first download and enforce it afterwards")
        extra = set(hashes) - {"model", "normalization"}
        if extra:
            raise ExternalError(f"{where}: sha256.{sorted(extra)[0]} given, but a url entry opens only its model "
                                "(and a local normalization file)")
        return
    repo, revision = raw["hub"], raw.get("revision")
    if not isinstance(repo, str) or not HUB_REPO.fullmatch(repo):
        raise ExternalError(f"{where}: hub {repo!r} is not a Hugging Face repo id; accepted: owner/name, "
                            "e.g. sb3/ppo-AntBulletEnv-v0")
    if not isinstance(revision, str) or not revision:
        raise ExternalError(f"{where}: hub {repo} needs `revision:`, the repo commit to fetch (40 hex digits)")
    if policy == "require" and not COMMIT.fullmatch(revision):
        raise ExternalError(f"{where}: revision {revision!r} of hub {repo} is not a commit (40 lowercase hex digits); "
                            "pin the commit, or set `sha256_policy: trust-on-first-use` to record the commit "
                            "a branch or tag resolves to at the first fetch and use it from then on")


def check_entries(external: dict[str, Any] | None) -> None:
    """Config-time checks of every ``external.subpolicies`` entry: one source, valid pins, unique names.

    Runs in ``check_config`` (before any job) and opens no file: local paths are checked when the DAG
    is built, remote sources by the fetch job.
    """
    external = external or {}
    default = external.get("sha256_policy") or schema_default("external.sha256_policy")
    if default not in SHA256_POLICIES:
        raise ExternalError(f"external.sha256_policy {default!r} unknown; accepted: {', '.join(SHA256_POLICIES)}")
    seen: dict[str, int] = {}
    for index, raw in enumerate(external.get("subpolicies") or []):
        where = entry_where(raw, index)
        kind = source_kind(raw, where)
        policy = sha256_policy(raw, default, where)
        if kind in REMOTE_KINDS:
            check_remote(raw, kind, policy, where)
        name = raw.get("name")
        if name in seen:
            raise ExternalError(f"{where}: name {name!r} is already used by external.subpolicies[{seen[name]}]; "
                                "names must be unique (they become folder names)")
        seen[name] = index


def parse_entry(raw: dict[str, Any], index: int, env_id: str, fetched: dict[str, Any] | None = None) -> Entry:
    """Check one config entry and name the files it opens (for env id ``env_id``); opens nothing yet.

    ``fetched`` is the fetch job's receipt of a url or hub entry (:func:`picker.imports.fetch.fetch_entry`):
    the cached files and their verified sha256, which the import checks again before parsing anything.
    """
    name = raw.get("name")
    where = entry_where(raw, index)
    if not isinstance(name, str) or not re.fullmatch(r"[A-Za-z0-9][A-Za-z0-9_.-]*", name):
        raise ExternalError(f"{where}: name {name!r} must be letters, digits, '_', '.', '-' (it becomes a folder name)")
    algo = raw.get("algo")
    if algo not in ALGOS:
        raise ExternalError(f"{where}: algo {algo!r} unknown; accepted: {', '.join(ALGOS)}")
    kind = source_kind(raw, where)
    expected = expected_hashes(raw.get("sha256"), where)
    common = dict(name=name, algo=algo, where=where, policy_kwargs=raw.get("policy_kwargs"),
                  expected_return=raw.get("expected_return"), tolerance=raw.get("tolerance"), env=raw.get("env"))
    if kind == "zip":
        entry = _zip_entry(raw, Path(raw["zip"]), {"model": Path(raw["zip"])}, expected, common)
    elif kind == "zoo":
        entry = _zoo_entry(raw, env_id, where, expected, common)
    else:
        files, expected = _fetched_files(fetched, kind, name, where, expected)
        if kind == "url":
            entry = _zip_entry(raw, raw["url"], files, expected, common)
            entry.kind = "url"
        else:
            entry = Entry(source=f"hub:{raw['hub']}@{fetched['commit']}", kind="hub", files=files,
                          expected_sha256=expected, **common)
    for role in expected:
        if role not in entry.files and not (role == "normalization" and entry.kind in ("zoo", "hub")):
            raise ExternalError(f"{where}: sha256.{role} given, but this entry opens no {role} file")
    return entry


def _zip_entry(raw: dict[str, Any], source: Path | str, files: dict[str, Path], expected: dict[str, str],
               common: dict[str, Any]) -> Entry:
    """A model zip (local or fetched), optionally with a local normalization file and zoo-style wrappers."""
    files = dict(files)
    if raw.get("normalization"):
        files["normalization"] = Path(raw["normalization"])
    return Entry(source=source, kind="zip", files=files, expected_sha256=expected, wrappers=raw.get("wrappers") or [],
                 normalize="normalization" in files, **common)


def _zoo_entry(raw: dict[str, Any], env_id: str, where: str, expected: dict[str, str], common: dict[str, Any]) -> Entry:
    """An rl-zoo run folder: ``<model>`` and ``<env id>/config.yml`` (vecnormalize.pkl added by :func:`resolve_zoo`)."""
    folder = Path(raw["zoo"])
    if not folder.is_dir():
        raise ExternalError(f"{where}: zoo folder {folder} does not exist (or is not a folder)")
    if raw.get("model"):
        model = folder / raw["model"]
    else:
        candidates = [folder / f"{env_id}.zip", folder / "best_model.zip"]
        model = next((c for c in candidates if c.is_file()), candidates[0])
    files = {"model": model, "config": folder / env_id / "config.yml"}
    return Entry(source=folder, kind="zoo", files=files, expected_sha256=expected, **common)


def _fetched_files(fetched: dict[str, Any] | None, kind: str, name: str, where: str,
                   expected: dict[str, str]) -> tuple[dict[str, Path], dict[str, str]]:
    """Files and hashes of a fetch receipt; the config's own sha256 values take precedence over the receipt's."""
    if fetched is None:
        raise ExternalError(f"{where}: a `{kind}` entry is imported from the receipt of its fetch job "
                            "(python -m picker imports fetch, rule imports_fetch); none was given (--fetched)")
    if fetched.get("name") != name or fetched.get("kind") != kind:
        raise ExternalError(f"{where}: the fetch receipt is for {fetched.get('kind')} entry {fetched.get('name')!r}, "
                            f"not {kind} entry {name!r}; rerun the fetch step")
    files = {role: Path(info["path"]) for role, info in fetched["files"].items()}
    hashes = {role: info["sha256"] for role, info in fetched["files"].items()}
    return files, hashes | expected


def check_files(entry: Entry) -> dict[str, str]:
    """sha256 of every file the entry opens; raise before anything is parsed if one is missing or differs."""
    digests = {}
    for role, path in entry.files.items():
        if not path.is_file():
            refetch = (f" (fetched earlier into the cache; delete results/external-sources/{entry.name}.json to fetch it "
                       "again)" if entry.kind in ("url", "hub") else "")
            raise ExternalError(f"{entry.where}: {role} file {path} does not exist{refetch}")
        digests[role] = sha256_file(path)
        want = entry.expected_sha256.get(role)
        if want is not None and digests[role] != want:
            raise ExternalError(f"{entry.where}: sha256 of {path} is {digests[role]}, but the config expects {want}; "
                                "refusing to load it (the file changed, or the config names the wrong file)")
    return digests


def resolve_zoo(entry: Entry, env_id: str) -> None:
    """Read a zoo folder's or hub repo's ``config.yml`` (safe YAML): wrappers, and whether it normalises observations.

    A zoo folder then adds ``<env id>/vecnormalize.pkl``; a hub entry must have fetched ``vec_normalize.pkl``.
    """
    if entry.kind not in ("zoo", "hub"):
        return
    config = read_zoo_config(entry.files["config"])
    where = f"{entry.where}: {entry.files['config']}"
    entry.wrappers = config.get("env_wrapper") or []
    entry.normalize = zoo_normalize(config.get("normalize"), where)
    if entry.normalize and entry.kind == "zoo":
        entry.files["normalization"] = entry.source / env_id / "vecnormalize.pkl"
    elif entry.normalize and "normalization" not in entry.files:
        raise ExternalError(f"{where} normalises observations, but no vec_normalize.pkl was fetched from {entry.source}; "
                            "rerun the fetch step")
    elif not entry.normalize and "normalization" in entry.expected_sha256:
        raise ExternalError(f"{entry.where}: sha256.normalization given, but {entry.files['config']} does not normalise observations")
