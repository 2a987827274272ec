"""url: sources (issue 15): file:// URLs and a localhost HTTP server; pinned and trust-on-first-use hashes,
hash mismatch, 404, truncated bodies, retries, and no download at all when the cache already verifies."""

from __future__ import annotations

import hashlib
import http.server
import re
import threading
import zipfile
from collections import Counter
from pathlib import Path

import pytest

import picker.imports.convert as run
from picker.config import ConfigError, check_config
from picker.imports.fetch import FetchError, Retry, fetch_entry, url_cache_dir
from picker.imports.convert import import_subpolicy
from picker.imports.sources import ExternalError
from picker.io import sha256_file
from tools.fixtures import write_shared_1x_zip

ENV = "Pendulum-v1"
FAST = Retry(attempts=3, delay_s=0.0, timeout_s=10.0)


class _Handler(http.server.SimpleHTTPRequestHandler):
    """``python -m http.server`` over ``server.root``, plus ``/truncated/<f>`` (half the announced bytes) and
    ``/flaky/<f>`` (503 on the first request of each path); counts requests by path."""

    def __init__(self, *args, **kwargs):
        super().__init__(*args, directory=str(args[2].root), **kwargs)  # args: request, client address, server

    def do_GET(self):  # noqa: N802 - http.server's naming
        self.server.hits[self.path] += 1
        if self.path.startswith("/truncated/"):
            body = (self.server.root / self.path.split("/", 2)[2]).read_bytes()
            self.send_response(200)
            self.send_header("Content-Length", str(len(body)))
            self.end_headers()
            self.wfile.write(body[: len(body) // 2])
            return
        if self.path.startswith("/flaky/"):
            if self.server.hits[self.path] == 1:
                self.send_error(503, "try again")
                return
            self.path = "/" + self.path.split("/", 2)[2]
        super().do_GET()

    def log_message(self, *args):
        pass


@pytest.fixture
def server(tmp_path):
    """A localhost HTTP server on a free port, serving ``tmp_path / 'www'``; stopped after the test."""
    root = tmp_path / "www"
    root.mkdir()
    httpd = http.server.ThreadingHTTPServer(("127.0.0.1", 0), _Handler)
    httpd.root, httpd.hits = root, Counter()
    thread = threading.Thread(target=httpd.serve_forever, daemon=True)
    thread.start()
    httpd.url = f"http://127.0.0.1:{httpd.server_address[1]}"
    yield httpd
    httpd.shutdown()
    httpd.server_close()
    thread.join()


@pytest.fixture
def model_zip(tmp_path, spaces) -> Path:
    """A small real SB3 (1.x-layout) PPO zip on Pendulum's spaces, named like the paper's files."""
    path = tmp_path / "www" / "ppo_Mlp+30.zip"
    path.parent.mkdir(exist_ok=True)
    write_shared_1x_zip(path, *spaces)
    return path


def _entry(url: str, **extra) -> dict:
    return {"name": "ppo-paper", "algo": "ppo", "url": url, **extra}


def _leftovers(cache: Path) -> list[Path]:
    """Files of the cache other than a completed download or trust record (half-written .part files)."""
    return [p for p in cache.rglob("*") if p.is_file() and p.suffix == ".part"]


def test_file_url_is_cached_then_used_without_its_source(tmp_path, model_zip):
    digest = sha256_file(model_zip)
    url = model_zip.as_uri()  # file:///.../ppo_Mlp%2B30.zip
    cache = tmp_path / "cache"
    receipt = fetch_entry(_entry(url, sha256=digest), 2, cache, retry=FAST)
    cached = Path(receipt["files"]["model"]["path"])
    assert cached == url_cache_dir(cache, url) / "ppo_Mlp+30.zip"
    assert receipt["files"]["model"] == {"path": str(cached), "sha256": digest, "pinned_by": "config", "downloaded": True}
    model_zip.unlink()  # the source is gone (as the network would be): the verified cache suffices
    again = fetch_entry(_entry(url, sha256=digest), 2, cache, retry=FAST)
    assert again["files"]["model"]["downloaded"] is False and sha256_file(cached) == digest


def test_http_download_then_nothing_downloaded_when_cached(tmp_path, server, model_zip):
    digest = sha256_file(model_zip)
    url = f"{server.url}/ppo_Mlp%2B30.zip"
    receipt = fetch_entry(_entry(url, sha256=digest), 0, tmp_path / "cache", retry=FAST)
    assert receipt["files"]["model"]["downloaded"] and server.hits["/ppo_Mlp%2B30.zip"] == 1
    again = fetch_entry(_entry(url, sha256=digest), 0, tmp_path / "cache", retry=FAST)
    assert not again["files"]["model"]["downloaded"]
    assert sum(server.hits.values()) == 1  # the second fetch sent no request at all


def test_hash_mismatch_is_refused_and_nothing_cached(tmp_path, server, model_zip):
    url = f"{server.url}/ppo_Mlp%2B30.zip"
    with pytest.raises(FetchError) as err:
        fetch_entry(_entry(url, sha256="ab" * 32), 2, tmp_path / "cache", retry=FAST)
    message = str(err.value)
    assert message.startswith("external.subpolicies[2] ('ppo-paper'): sha256 of " + url)
    assert f"is {sha256_file(model_zip)}, but the config expects {'ab' * 32}; refusing it" in message
    assert not (url_cache_dir(tmp_path / "cache", url) / "ppo_Mlp+30.zip").exists()
    assert _leftovers(tmp_path / "cache") == []


def test_404_names_url_status_entry_and_offline_route_without_retrying(tmp_path, server):
    url = f"{server.url}/missing.zip"
    with pytest.raises(FetchError) as err:
        fetch_entry(_entry(url, sha256="ab" * 32), 4, tmp_path / "cache", retry=FAST)
    message = str(err.value)
    assert message.startswith(f"external.subpolicies[4] ('ppo-paper'): download of {url} failed: HTTP 404 File not found "
                              "(after 1 attempt). Check the URL. Offline, or behind a firewall: download the file")
    assert str(url_cache_dir(tmp_path / "cache", url) / "missing.zip") in message
    assert server.hits["/missing.zip"] == 1  # a 404 is final


def test_truncated_download_is_retried_then_refused(tmp_path, server, model_zip):
    size = model_zip.stat().st_size
    url = f"{server.url}/truncated/ppo_Mlp+30.zip"
    with pytest.raises(FetchError, match=rf"download of {re.escape(url)} failed: truncated download: received {size // 2} of "
                                         rf"{size} bytes \(after 3 attempts\)\. Offline"):
        fetch_entry(_entry(url, sha256=sha256_file(model_zip)), 0, tmp_path / "cache", retry=FAST)
    assert server.hits["/truncated/ppo_Mlp+30.zip"] == 3
    assert list((tmp_path / "cache").rglob("*.zip")) == [] and _leftovers(tmp_path / "cache") == []


def test_a_503_is_retried(tmp_path, server, model_zip):
    url = f"{server.url}/flaky/ppo_Mlp+30.zip"
    receipt = fetch_entry(_entry(url, sha256=sha256_file(model_zip)), 0, tmp_path / "cache", retry=FAST)
    assert receipt["files"]["model"]["downloaded"] and server.hits["/flaky/ppo_Mlp+30.zip"] == 2


def test_missing_file_url(tmp_path):
    url = (tmp_path / "nope.zip").as_uri()
    with pytest.raises(FetchError, match=rf"download of {re.escape(url)} failed: no such file \(.*nope.zip\) \(after 1 attempt\)"):
        fetch_entry(_entry(url, sha256="ab" * 32), 0, tmp_path / "cache", retry=FAST)


def test_damaged_cached_copy_is_downloaded_again(tmp_path, model_zip):
    digest, url, cache = sha256_file(model_zip), model_zip.as_uri(), tmp_path / "cache"
    cached = Path(fetch_entry(_entry(url, sha256=digest), 0, cache, retry=FAST)["files"]["model"]["path"])
    cached.write_bytes(cached.read_bytes()[:100])
    receipt = fetch_entry(_entry(url, sha256=digest), 0, cache, retry=FAST)
    assert receipt["files"]["model"]["downloaded"] and sha256_file(cached) == digest


def test_trust_on_first_use_records_then_enforces(tmp_path, server, model_zip, spaces):
    url, cache = f"{server.url}/ppo_Mlp%2B30.zip", tmp_path / "cache"
    entry = _entry(url, sha256_policy="trust-on-first-use")
    first = fetch_entry(entry, 1, cache, retry=FAST)["files"]["model"]
    assert first["pinned_by"] == "first use" and first["sha256"] == sha256_file(model_zip)
    record = url_cache_dir(cache, url) / "trust.json"
    assert first["sha256"] in record.read_text()
    assert fetch_entry(entry, 1, cache, retry=FAST)["files"]["model"] == {**first, "pinned_by": "recorded at first use",
                                                                          "downloaded": False}
    write_shared_1x_zip(model_zip, *spaces, seed=7)  # the file changes upstream
    Path(first["path"]).unlink()  # and the cache is lost: the refetch must match the first hash
    with pytest.raises(FetchError, match=rf"sha256 of {re.escape(url)} is [0-9a-f]{{64}}, but was recorded at first use "
                                         rf"\(.*trust.json\) {first['sha256']}; refusing it"):
        fetch_entry(entry, 1, cache, retry=FAST)


@pytest.mark.parametrize("pinned", [False, True])
def test_a_non_zip_is_never_cached_nor_trusted(tmp_path, server, pinned):
    """A Git LFS pointer (what a raw URL of an LFS-stored file serves) is named as such, pinned or not."""
    (server.root / "pointer.zip").write_text("version https://git-lfs.github.com/spec/v1\noid sha256:abc\nsize 12\n")
    url, cache = f"{server.url}/pointer.zip", tmp_path / "cache"
    entry = _entry(url, sha256="ab" * 32) if pinned else _entry(url, sha256_policy="trust-on-first-use")
    with pytest.raises(FetchError, match=r"did not deliver a zip \(\d+ bytes; it is a Git LFS pointer: .*use its media"):
        fetch_entry(entry, 0, cache, retry=FAST)
    assert [p.name for p in cache.rglob("*") if p.is_file()] == []


def test_imported_from_the_receipt_and_hashed_again_before_parsing(tmp_path, model_zip, monkeypatch):
    digest, url = sha256_file(model_zip), model_zip.as_uri()
    entry = _entry(url, sha256=digest)
    receipt = fetch_entry(entry, 0, tmp_path / "cache", retry=FAST)
    summary = import_subpolicy(entry, 0, ENV, tmp_path / "out", episodes=1, eval_seed=1_000_000, fetched=receipt)
    assert summary["source"] == url and summary["source_kind"] == "url" and summary["source_sha256"] == digest
    assert summary["sha256_verified"] == ["model"] and summary["fetched"]["url"] == url
    # the cached file changes between the fetch job and the import job: refused before anything parses it
    cached = Path(receipt["files"]["model"]["path"])
    with zipfile.ZipFile(cached, "a") as z:
        z.writestr("extra", b"x")

    def boom(*args, **kwargs):
        raise AssertionError("parsed a file whose sha256 did not match")

    monkeypatch.setattr(run, "read_zip", boom)
    with pytest.raises(ExternalError, match=rf"sha256 of {re.escape(str(cached))} is [0-9a-f]{{64}}, but the config expects {digest}"):
        import_subpolicy(entry, 0, ENV, tmp_path / "out2", episodes=1, eval_seed=1_000_000, fetched=receipt)


def test_cache_lost_after_the_fetch_says_how_to_refetch(tmp_path, model_zip):
    entry = _entry(model_zip.as_uri(), sha256=sha256_file(model_zip))
    receipt = fetch_entry(entry, 0, tmp_path / "cache", retry=FAST)
    Path(receipt["files"]["model"]["path"]).unlink()
    with pytest.raises(ExternalError, match=r"model file .*ppo_Mlp\+30.zip does not exist \(fetched earlier into the "
                                            r"cache; delete results/external-sources/ppo-paper.json to fetch it again\)"):
        import_subpolicy(entry, 0, ENV, tmp_path / "out", episodes=1, eval_seed=1_000_000, fetched=receipt)


def test_url_entry_without_receipt_is_named(tmp_path):
    with pytest.raises(ExternalError, match=r"external.subpolicies\[3\] \('ppo-paper'\): a `url` entry is imported from "
                                            r"the receipt of its fetch job"):
        import_subpolicy(_entry("file:///x.zip", sha256="ab" * 32), 3, ENV, tmp_path / "o", 1, 1_000_000)


def _config_with(*entries, **external) -> dict:
    return {"envs": [ENV], "budget": "smoke", "seeds": [0], "subpolicies": {"algos": [], "archs": []},
            "evaluation": {"episodes": 1, "final_episodes": 1}, "picker": {"terms": [1]},
            "external": {"subpolicies": list(entries), **external}}


@pytest.mark.parametrize("entries, external, expected", [
    ([_entry("https://example.org/m.zip")], {},
     r"external.subpolicies\[0\] \('ppo-paper'\): url https://example.org/m.zip has no sha256; give `sha256: <64 hex "
     r"digits>` of the file, or set `sha256_policy: trust-on-first-use`"),
    ([_entry("ftp://example.org/m.zip", sha256="ab" * 32)], {},
     r"url 'ftp://example.org/m.zip' has scheme 'ftp'; accepted: http, https, file"),
    ([_entry("https://example.org/", sha256="ab" * 32)], {}, r"url 'https://example.org/' does not end in a file name"),
    ([_entry("https://example.org/m.zip", sha256="ab" * 32, zip="m.zip")], {},
     r"give exactly one of `zip` \(an SB3 model zip\); .*`hub` \(.*\); found zip, url"),
    ([{"name": "z", "algo": "ppo", "hub": "sb3/ppo-AntBulletEnv-v0"}], {},
     r"\('z'\): hub sb3/ppo-AntBulletEnv-v0 needs `revision:`, the repo commit to fetch"),
    ([{"name": "z", "algo": "ppo", "hub": "sb3/ppo-AntBulletEnv-v0", "revision": "main"}], {},
     r"revision 'main' of hub sb3/ppo-AntBulletEnv-v0 is not a commit \(40 lowercase hex digits\); pin the commit, or "
     r"set `sha256_policy: trust-on-first-use`"),
    ([{"name": "z", "algo": "ppo", "hub": "ppo-AntBulletEnv-v0", "revision": "a" * 40}], {},
     r"hub 'ppo-AntBulletEnv-v0' is not a Hugging Face repo id; accepted: owner/name"),
    ([_entry("https://example.org/m.zip", sha256="ab" * 32, revision="a" * 40)], {},
     r"`revision` is read only with `hub`, not with `url`"),
    ([_entry("https://example.org/m.zip", sha256="ab" * 32), _entry("https://example.org/n.zip", sha256="cd" * 32)], {},
     r"external.subpolicies\[1\] \('ppo-paper'\): name 'ppo-paper' is already used by external.subpolicies\[0\]"),
    ([{"name": "n", "algo": "ppo"}], {}, r"\('n'\): give exactly one of .*; found none"),
])
def test_bad_remote_entries_fail_config_check_naming_the_entry(entries, external, expected):
    with pytest.raises(ConfigError, match=expected):
        check_config(_config_with(*entries, **external), "cfg.yaml")


def test_trust_on_first_use_is_chosen_by_the_config():
    check_config(_config_with(_entry("https://example.org/m.zip"), sha256_policy="trust-on-first-use"))
    check_config(_config_with(_entry("https://example.org/m.zip", sha256_policy="trust-on-first-use")))
    check_config(_config_with({"name": "z", "algo": "ppo", "hub": "sb3/ppo-AntBulletEnv-v0", "revision": "main",
                               "sha256_policy": "trust-on-first-use"}))
    with pytest.raises(ConfigError, match=r"external.sha256_policy: 'sometimes' is not one of"):
        check_config(_config_with(_entry("https://example.org/m.zip"), sha256_policy="sometimes"))


def test_cache_folders_are_per_url():
    a, b = url_cache_dir(Path("c"), "https://x/a.zip"), url_cache_dir(Path("c"), "https://x/b/a.zip")
    assert a != b and a.name == hashlib.sha256(b"https://x/a.zip").hexdigest()[:16]
