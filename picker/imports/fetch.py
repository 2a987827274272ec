"""Fetch external sub-policies named by ``url:`` or ``hub:`` into a cache, pinned and verified (issue 15).

``python -m picker imports fetch --entry-json '{"name": ..., "url": ...}' --index 2 --cache ~/.cache/picker-bench
--out results/external-sources/NAME.json``

The fetch job (rule ``imports_fetch``) is the only place that reaches the network, so the DAG builds
and dry-runs offline. It writes a *receipt*: the cached files and their sha256, from which the import
job builds its entry (and hashes the files again before parsing anything).

* ``url:`` (http, https, file): downloaded to ``<cache>/url/<sha256(url)[:16]>/<file name>`` through a
  temporary file in the same folder, renamed only once complete and verified. The expected hash is
  the config's ``sha256`` or, with ``sha256_policy: trust-on-first-use``, the one recorded beside the
  file (``trust.json``) at the first download. A cached file whose hash matches is used without any
  network access; one that does not is downloaded again and must then match.
* ``hub:`` (rl-baselines3-zoo agents on the Hugging Face Hub): ``<repo name>.zip``, ``config.yml`` and,
  when that config normalises observations, ``vec_normalize.pkl``, fetched by ``huggingface_hub`` into
  its own cache (``HF_HUB_CACHE``) at ``revision`` (a commit; with trust-on-first-use also a branch or
  tag, whose commit is then recorded and used from then on). A file already in the hub cache at that
  commit is used without network access (``HF_HUB_OFFLINE=1`` works). Each file's sha256 is checked
  against the config's ``sha256`` or else recorded at the first fetch (``<cache>/hub/...json``) and
  enforced afterwards, so a changed cache is refused like a changed download.

Nothing here unpickles anything; ``config.yml`` is read with the importer's safe YAML loader, after
its hash has been checked.
"""

from __future__ import annotations

import hashlib
import http.client
import os
import socket
import sys
import tempfile
import time
import urllib.error
import urllib.request
import zipfile
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from picker.imports.sources import (COMMIT, REMOTE_KINDS, ExternalError, check_remote,
                                     entry_where, expected_hashes, read_zoo_config, sha256_policy, source_kind,
                                     url_filename, zoo_normalize)
from picker.io import read_json, sha256_file, write_json
from picker.layout import EXTERNAL_SOURCE_JSON

#: Default cache of url downloads and trust records (config ``external.cache`` replaces it).
DEFAULT_CACHE = "~/.cache/picker-bench"
#: Receipt of one fetched entry, the fetch rule's output and the import rule's input.
FETCHED_JSON = EXTERNAL_SOURCE_JSON  # the receipt's path (picker/layout.py)
CHUNK = 1 << 16
#: HTTP statuses worth retrying (server trouble, rate limits); any other 4xx is final.
RETRY_STATUS = {408, 429, 500, 502, 503, 504}
LFS_POINTER = b"version https://git-lfs"


class FetchError(ExternalError):
    """A source that could not be fetched or verified; the message names the entry, the URL or repo and what to do."""


@dataclass(frozen=True)
class Retry:
    """How often a failed download is tried again: ``attempts`` in all, waiting ``delay_s * 2**i`` in between."""

    attempts: int = 4
    delay_s: float = 2.0
    timeout_s: float = 60.0


@dataclass
class Fetched:
    """One verified file: where it is, its sha256, what pinned that hash, and whether this job downloaded it."""

    path: Path
    sha256: str
    pinned_by: str  # "config" | "first use" | "recorded at first use"
    downloaded: bool

    def as_json(self) -> dict[str, Any]:
        return {"path": str(self.path), "sha256": self.sha256, "pinned_by": self.pinned_by, "downloaded": self.downloaded}


def offline_advice(dest: Path, expected: str | None) -> str:
    """What to do without network: the same words for every url failure."""
    pin = f" (sha256 {expected})" if expected else ""
    return (f"Offline, or behind a firewall: download the file on a machine with network access and put it at "
            f"{dest}{pin}, where it is used once its hash matches; or name a local copy with `zip:` instead of `url:`")


# ---------------------------------------------------------------- url sources


def url_cache_dir(cache: Path, url: str) -> Path:
    """``<cache>/url/<first 16 hex of sha256(url)>``: one folder per URL, so concurrent jobs never share a file."""
    return cache / "url" / hashlib.sha256(url.encode()).hexdigest()[:16]


class _Truncated(Exception):
    """The body ended before its Content-Length."""


def _http_status(exc: BaseException) -> str:
    if isinstance(exc, urllib.error.HTTPError):
        return f"HTTP {exc.code} {exc.reason}"
    if isinstance(exc, urllib.error.URLError) and isinstance(exc.reason, FileNotFoundError):
        return f"no such file ({exc.reason.filename})"
    if isinstance(exc, urllib.error.URLError):
        return f"cannot reach it ({exc.reason})"
    if isinstance(exc, _Truncated):
        return str(exc)
    return f"{type(exc).__name__}: {exc}"


def _retryable(exc: BaseException) -> bool:
    if isinstance(exc, urllib.error.HTTPError):
        return exc.code in RETRY_STATUS
    if isinstance(exc, urllib.error.URLError):
        # file:// errors (no such file) are final; network errors may pass
        return not isinstance(exc.reason, (FileNotFoundError, IsADirectoryError, PermissionError))
    return isinstance(exc, (TimeoutError, socket.timeout, ConnectionError, http.client.HTTPException, _Truncated))


def _stream(url: str, tmp: Path, timeout_s: float, opener: Callable[..., Any]) -> tuple[str, int]:
    """GET ``url`` into ``tmp``, hashing on the way; raise :class:`_Truncated` if fewer bytes than announced arrive."""
    digest, size = hashlib.sha256(), 0
    request = urllib.request.Request(url, headers={"User-Agent": "picker-bench"})
    with opener(request, timeout=timeout_s) as response, open(tmp, "wb") as out:
        announced = response.headers.get("Content-Length")
        while block := response.read(CHUNK):
            digest.update(block)
            out.write(block)
            size += len(block)
    if announced is not None and announced.isdigit() and size != int(announced):
        raise _Truncated(f"truncated download: received {size} of {announced} bytes")
    return digest.hexdigest(), size


def download(url: str, dest: Path, where: str, expected: str | None, retry: Retry = Retry(),
             opener: Callable[..., Any] = urllib.request.urlopen) -> tuple[Path, str]:
    """Download ``url`` to a temporary file beside ``dest``; return it and its sha256. The caller renames it.

    Transient failures (connection errors, timeouts, 5xx, 429, truncated bodies) are retried; others fail
    at once. The error names the entry, the URL, the HTTP status and what to do offline.
    """
    dest.parent.mkdir(parents=True, exist_ok=True)
    last: BaseException | None = None
    for attempt in range(retry.attempts):
        if attempt:
            time.sleep(retry.delay_s * 2 ** (attempt - 1))
        fd, name = tempfile.mkstemp(dir=dest.parent, prefix=f".{dest.name}.", suffix=".part")
        os.close(fd)
        tmp = Path(name)
        try:
            digest, _ = _stream(url, tmp, retry.timeout_s, opener)
            return tmp, digest
        except (OSError, http.client.HTTPException, _Truncated) as exc:
            tmp.unlink(missing_ok=True)
            last = exc
            print(f"[fetch] {url}: attempt {attempt + 1}/{retry.attempts} failed: {_http_status(exc)}", file=sys.stderr)
            if not _retryable(exc):
                break
        except BaseException:
            tmp.unlink(missing_ok=True)
            raise
    tries = f"{attempt + 1} attempt{'s' if attempt else ''}"
    raise FetchError(f"{where}: download of {url} failed: {_http_status(last)} (after {tries}). "
                     f"{'Check the URL. ' if not _retryable(last) else ''}{offline_advice(dest, expected)}")


def _check_model_bytes(path: Path, url: str, where: str) -> None:
    """Refuse a download that is not a zip (an HTML error page, a Git LFS pointer) before it is trusted or cached.

    Reads only the zip's end-of-central-directory record (``zipfile.is_zipfile``); nothing is extracted.
    """
    if zipfile.is_zipfile(path):
        return
    head = path.read_bytes()[:64]
    hint = ("it is a Git LFS pointer: the repository stores the file in LFS, so use its media (LFS) URL"
            if head.startswith(LFS_POINTER) else f"it starts with {head[:32]!r}")
    raise FetchError(f"{where}: {url} did not deliver a zip ({path.stat().st_size} bytes; {hint}); nothing was cached")


def _trusted(record: Path) -> dict[str, Any] | None:
    return read_json(record) if record.is_file() else None


def fetch_url(url: str, cache: Path, where: str, expected: str | None, trust_on_first_use: bool,
              retry: Retry = Retry(), opener: Callable[..., Any] = urllib.request.urlopen) -> Fetched:
    """The verified cached copy of ``url``: reused when its hash matches, else downloaded (once) and checked.

    ``expected`` is the config's sha256 (None: trust on first use, which ``trust_on_first_use`` must allow).
    """
    folder = url_cache_dir(cache, url)
    dest = folder / url_filename(url, where)
    record_path = folder / "trust.json"
    record = _trusted(record_path) if expected is None else None
    if expected is None and not trust_on_first_use:
        raise FetchError(f"{where}: url {url} has no sha256 and sha256_policy is require")
    want = expected or (record or {}).get("sha256")
    pinned_by = "config" if expected else "recorded at first use"
    if dest.is_file():
        have = sha256_file(dest)
        if have == want:
            print(f"[fetch] {url}: cached at {dest}, sha256 {have} verified; nothing downloaded")
            return Fetched(dest, have, pinned_by, downloaded=False)
        print(f"[fetch] {url}: cached copy {dest} has sha256 {have}, expected {want}; downloading again")
    tmp, digest = download(url, dest, where, want, retry, opener)
    try:
        _check_model_bytes(tmp, url, where)  # first, so an LFS pointer or error page is named as such
        if want is not None and digest != want:
            source = "the config expects" if expected else f"was recorded at first use ({record_path})"
            raise FetchError(f"{where}: sha256 of {url} is {digest}, but {source} {want}; refusing it (the file "
                             "changed upstream, or the config names the wrong file). Nothing was cached")
        if want is None:  # first use: record before the file appears, so a crash in between only means a refetch
            write_json(record_path, {"url": url, "sha256": digest, "recorded": time.strftime("%Y-%m-%dT%H:%M:%S%z")})
            print(f"[fetch] {url}: trusted on first use, sha256 {digest} recorded in {record_path}; "
                  f"pin it in the config with `sha256: {digest}`")
            pinned_by = "first use"
        os.replace(tmp, dest)
    finally:
        tmp.unlink(missing_ok=True)
    print(f"[fetch] {url}: downloaded to {dest}, sha256 {digest}")
    return Fetched(dest, digest, pinned_by, downloaded=True)


# ---------------------------------------------------------------- hub sources


def hub_record_path(cache: Path, repo: str, revision: str) -> Path:
    """Trust record of a hub entry: the commit its revision resolved to and each file's sha256."""
    return cache / "hub" / f"{repo.replace('/', '--')}@{revision}.json"


def _hub_error(exc: BaseException, repo: str, revision: str, filename: str, where: str) -> FetchError:
    """One line for every way the hub client can fail, naming repo, revision, file and what to do."""
    from huggingface_hub import errors

    place = f"{filename} of hub {repo} at revision {revision}"
    if isinstance(exc, errors.LocalEntryNotFoundError):
        return FetchError(f"{where}: {place} is not in the hub cache and the hub cannot be reached "
                          f"({'HF_HUB_OFFLINE is set' if _hub_offline() else 'no network?'}). Offline: fetch it once on a "
                          "machine with network access and copy the hub cache folder (HF_HUB_CACHE) here")
    if isinstance(exc, errors.RevisionNotFoundError):
        return FetchError(f"{where}: hub {repo} has no revision {revision}; pin an existing commit")
    if isinstance(exc, errors.RepositoryNotFoundError):
        return FetchError(f"{where}: hub repo {repo} does not exist (or is private or gated)")
    if isinstance(exc, errors.EntryNotFoundError):
        return FetchError(f"{where}: {place} does not exist; name the model file with `model:`")
    if isinstance(exc, errors.HfHubHTTPError) and exc.response is not None:
        return FetchError(f"{where}: fetching {place} failed: HTTP {exc.response.status_code} ({exc})")
    return FetchError(f"{where}: fetching {place} failed: {type(exc).__name__}: {exc}")


def _hub_offline() -> bool:
    from huggingface_hub import constants

    return bool(constants.HF_HUB_OFFLINE)


def hub_file(repo: str, filename: str, revision: str, where: str, hub_cache: Path | None) -> tuple[Path, bool]:
    """Path of ``filename`` at ``revision`` in the hub cache, downloading it only if it is not there yet.

    Returns ``(path, downloaded)``. The cache is asked first with ``local_files_only``, so a cached file
    costs no network request even for a branch revision.
    """
    from huggingface_hub import errors, hf_hub_download

    kwargs = dict(repo_id=repo, filename=filename, revision=revision, cache_dir=str(hub_cache) if hub_cache else None)
    try:
        return Path(hf_hub_download(**kwargs, local_files_only=True)), False
    except errors.LocalEntryNotFoundError:
        pass
    except Exception as exc:  # noqa: BLE001 - the hub client raises many kinds; each becomes one FetchError line
        raise _hub_error(exc, repo, revision, filename, where) from exc
    try:
        return Path(hf_hub_download(**kwargs)), True
    except Exception as exc:  # noqa: BLE001
        raise _hub_error(exc, repo, revision, filename, where) from exc


def _commit_of(path: Path, filename: str) -> str:
    """The commit a hub cache path belongs to: ``.../snapshots/<commit>/<filename>``."""
    return path.parents[len(Path(filename).parts) - 1].name


def _verify_hub(role: str, path: Path, expected: dict[str, str], recorded: dict[str, str], where: str,
                source: str) -> tuple[str, str]:
    """sha256 of a hub file checked against the config's pin or the first-use record; returns (digest, pinned_by)."""
    digest = sha256_file(path)
    if role in expected:
        want, pinned_by, what = expected[role], "config", "the config expects"
    elif role in recorded:
        want, pinned_by, what = recorded[role], "recorded at first use", "was recorded at its first fetch"
    else:
        return digest, "first use"
    if digest != want:
        raise FetchError(f"{where}: sha256 of {role} file {path} ({source}) is {digest}, but {what} {want}; "
                         "refusing it (the hub cache was changed, or the config names another revision)")
    return digest, pinned_by


def fetch_hub(raw: dict[str, Any], where: str, cache: Path, trust_on_first_use: bool,
              hub_cache: Path | None = None) -> tuple[str, dict[str, Fetched]]:
    """Fetch a hub entry's model zip, ``config.yml`` and (if it normalises) ``vec_normalize.pkl``; verify each.

    Returns the commit and the files by role. A branch or tag revision (trust on first use) is resolved
    once; its commit is recorded and used from then on, so later runs fetch exactly the same files.
    """
    repo, revision = raw["hub"], raw["revision"]
    expected = expected_hashes(raw.get("sha256"), where)
    record_path = hub_record_path(cache, repo, revision)
    record = _trusted(record_path) or {}
    pinned = record.get("commit") or revision
    if not COMMIT.fullmatch(pinned) and not trust_on_first_use:
        raise FetchError(f"{where}: revision {revision!r} of hub {repo} is not a commit and sha256_policy is require")
    names = {"model": raw.get("model") or f"{repo.split('/', 1)[1]}.zip", "config": "config.yml"}
    files: dict[str, Fetched] = {}
    commit = pinned
    for role in ("model", "config", "normalization"):
        if role == "normalization":
            config = read_zoo_config(files["config"].path)  # its hash is verified above; safe YAML
            if not zoo_normalize(config.get("normalize"), f"{where}: {files['config'].path}"):
                break
            names[role] = "vec_normalize.pkl"
        path, downloaded = hub_file(repo, names[role], commit, where, hub_cache)
        commit = _commit_of(path, names[role])
        source = f"hub {repo}@{commit}"
        digest, pinned_by = _verify_hub(role, path, expected, record.get("sha256", {}), where, source)
        files[role] = Fetched(path, digest, pinned_by, downloaded)
        print(f"[fetch] {source} {names[role]}: {'downloaded' if downloaded else 'cached'} at {path}, sha256 {digest} "
              f"({pinned_by})")
    if not record or any(f.pinned_by == "first use" for f in files.values()):
        write_json(record_path, {"repo": repo, "revision": revision, "commit": commit,
                                 "sha256": record.get("sha256", {}) | {r: f.sha256 for r, f in files.items()},
                                 "recorded": time.strftime("%Y-%m-%dT%H:%M:%S%z")})
        if not COMMIT.fullmatch(revision):
            print(f"[fetch] hub {repo}: revision {revision!r} resolved to commit {commit}, recorded in {record_path}; "
                  f"pin it in the config with `revision: {commit}`")
    return commit, files


# ---------------------------------------------------------------- one entry


def fetch_entry(raw: dict[str, Any], index: int, cache: Path, default_policy: str = "require",
                retry: Retry = Retry(), hub_cache: Path | None = None) -> dict[str, Any]:
    """Fetch and verify one url/hub entry; return its receipt (what :func:`parse_entry` reads)."""
    where = entry_where(raw, index)
    kind = source_kind(raw, where)
    if kind not in REMOTE_KINDS:
        raise FetchError(f"{where}: a `{kind}` entry names local files; only url and hub entries are fetched")
    policy = sha256_policy(raw, default_policy, where)
    check_remote(raw, kind, policy, where)
    tofu = policy == "trust-on-first-use"
    cache = Path(os.path.expanduser(str(cache)))
    receipt: dict[str, Any] = {"name": raw["name"], "kind": kind, "sha256_policy": policy, "cache": str(cache)}
    if kind == "url":
        expected = expected_hashes(raw.get("sha256"), where).get("model")
        files = {"model": fetch_url(raw["url"], cache, where, expected, tofu, retry)}
        receipt |= {"url": raw["url"]}
    else:
        commit, files = fetch_hub(raw, where, cache, tofu, hub_cache)
        receipt |= {"repo": raw["hub"], "revision": raw["revision"], "commit": commit}
    receipt["files"] = {role: f.as_json() for role, f in files.items()}
    return receipt
