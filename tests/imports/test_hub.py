"""hub: sources (issue 15) from a hub cache laid out by a fixture, in the hub client's offline mode.

The fixture is the cache huggingface_hub itself would have written for an rl-zoo agent repo
(``models--<owner>--<name>/{blobs,snapshots/<commit>,refs/main}``); with ``HF_HUB_OFFLINE`` no test
can reach the network, so every file must come from that cache.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from picker.imports.fetch import FetchError, fetch_entry, hub_record_path
from picker.imports.convert import import_subpolicy
from picker.imports.sources import ExternalError
from picker.io import sha256_file
from tools.fixtures import write_hub_cache, write_zoo_folder

ENV = "Pendulum-v1"
REPO = "sb3/ppo-Pendulum-v1"
COMMIT = "0123456789abcdef0123456789abcdef01234567"
ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def zoo_folder(tmp_path_factory) -> Path:
    """A tiny rl-zoo run folder (PPO + TimeFeatureWrapper + VecNormalize), trained once for this module."""
    return write_zoo_folder(tmp_path_factory.mktemp("zoo"), ENV, steps=256)


@pytest.fixture
def hub_cache(tmp_path, zoo_folder) -> Path:
    cache = tmp_path / "hub"
    write_hub_cache(cache, REPO, zoo_folder, ENV, commit=COMMIT)
    return cache


@pytest.fixture(autouse=True)
def offline(monkeypatch):
    """The hub client's offline mode, as HF_HUB_OFFLINE=1 sets it (read by the library at import)."""
    from huggingface_hub import constants

    monkeypatch.setattr(constants, "HF_HUB_OFFLINE", True)
    monkeypatch.setenv("HF_HUB_OFFLINE", "1")


def _entry(**extra) -> dict:
    return {"name": "ppo-zoo", "algo": "ppo", "hub": REPO, "revision": COMMIT, **extra}


def test_hub_entry_is_read_from_the_cache_and_imported_as_a_zoo_folder(tmp_path, hub_cache, zoo_folder):
    receipt = fetch_entry(_entry(), 1, tmp_path / "cache", hub_cache=hub_cache)
    assert receipt["commit"] == COMMIT and sorted(receipt["files"]) == ["config", "model", "normalization"]
    snapshot = hub_cache / "models--sb3--ppo-Pendulum-v1" / "snapshots" / COMMIT
    assert receipt["files"]["model"]["path"] == str(snapshot / "ppo-Pendulum-v1.zip")
    assert receipt["files"]["normalization"]["sha256"] == sha256_file(zoo_folder / ENV / "vecnormalize.pkl")
    assert not any(f["downloaded"] for f in receipt["files"].values())
    summary = import_subpolicy(_entry(), 1, ENV, tmp_path / "out", episodes=1, eval_seed=1_000_000, fetched=receipt)
    assert summary["source"] == f"hub:{REPO}@{COMMIT}" and summary["source_kind"] == "hub"
    assert summary["time_feature"] == 200  # TimeFeatureWrapper from the repo's config.yml
    assert sorted(summary["sha256_verified"]) == ["config", "model", "normalization"]
    assert (tmp_path / "out" / "normalization.npz").is_file()  # vec_normalize.pkl through the restricted unpickler


def test_first_fetch_records_hashes_and_a_changed_cache_is_refused(tmp_path, hub_cache):
    fetch_entry(_entry(), 0, tmp_path / "cache", hub_cache=hub_cache)
    record = json.loads(hub_record_path(tmp_path / "cache", REPO, COMMIT).read_text())
    assert record["commit"] == COMMIT and sorted(record["sha256"]) == ["config", "model", "normalization"]
    again = fetch_entry(_entry(), 0, tmp_path / "cache", hub_cache=hub_cache)
    assert {f["pinned_by"] for f in again["files"].values()} == {"recorded at first use"}
    blob = (hub_cache / "models--sb3--ppo-Pendulum-v1" / "snapshots" / COMMIT / "config.yml").resolve()
    blob.write_text(blob.read_text() + "\n# changed\n")
    with pytest.raises(FetchError, match=r"external.subpolicies\[0\] \('ppo-zoo'\): sha256 of config file .*config.yml "
                                         rf"\(hub {REPO}@{COMMIT}\) is [0-9a-f]{{64}}, but was recorded at its first fetch"):
        fetch_entry(_entry(), 0, tmp_path / "cache", hub_cache=hub_cache)


def test_config_sha256_is_checked(tmp_path, hub_cache):
    with pytest.raises(FetchError, match=r"sha256 of model file .*ppo-Pendulum-v1.zip .* but the config expects a{64}"):
        fetch_entry(_entry(sha256="a" * 64), 0, tmp_path / "cache", hub_cache=hub_cache)


def test_normalization_hash_for_a_config_that_does_not_normalise_is_refused(tmp_path, hub_cache):
    snapshot = hub_cache / "models--sb3--ppo-Pendulum-v1" / "snapshots" / COMMIT
    config = snapshot / "config.yml"
    text = config.read_text().replace("- normalize\n    - true", "- normalize\n    - false")
    assert text != config.read_text()
    config.unlink()
    config.write_text(text)
    receipt = fetch_entry(_entry(), 0, tmp_path / "cache", hub_cache=hub_cache)
    assert sorted(receipt["files"]) == ["config", "model"]  # vec_normalize.pkl is not fetched
    with pytest.raises(ExternalError, match=r"sha256.normalization given, but .*config.yml does not normalise"):
        import_subpolicy(_entry(sha256={"normalization": "a" * 64}), 0, ENV, tmp_path / "o", 1, 1_000_000, fetched=receipt)


def test_file_missing_from_the_cache_offline_says_what_to_do(tmp_path, hub_cache):
    with pytest.raises(FetchError, match=rf"best.zip of hub {REPO} at revision {COMMIT} is not in the hub cache and the "
                                         r"hub cannot be reached \(HF_HUB_OFFLINE is set\)\. Offline: fetch it once"):
        fetch_entry(_entry(model="best.zip"), 0, tmp_path / "cache", hub_cache=hub_cache)
    other = "f" * 40
    with pytest.raises(FetchError, match=rf"ppo-Pendulum-v1.zip of hub {REPO} at revision {other} is not in the hub cache"):
        fetch_entry(_entry(revision=other), 0, tmp_path / "cache", hub_cache=hub_cache)


def test_branch_revision_is_resolved_once_and_pinned(tmp_path, hub_cache, zoo_folder):
    entry = _entry(revision="main", sha256_policy="trust-on-first-use")
    receipt = fetch_entry(entry, 0, tmp_path / "cache", hub_cache=hub_cache)
    assert receipt["commit"] == COMMIT
    assert json.loads(hub_record_path(tmp_path / "cache", REPO, "main").read_text())["commit"] == COMMIT
    # main moves on to a commit with other files: the recorded commit keeps being used
    write_hub_cache(hub_cache, REPO, zoo_folder, ENV, commit="e" * 40)
    assert fetch_entry(entry, 0, tmp_path / "cache", hub_cache=hub_cache)["commit"] == COMMIT
    with pytest.raises(ExternalError, match=r"revision 'main' of hub .* is not a commit \(40 lowercase hex digits\)"):
        fetch_entry(_entry(revision="main"), 0, tmp_path / "cache", hub_cache=hub_cache)


def test_fetch_command_with_hf_hub_offline_env(tmp_path, hub_cache):
    """The fetch job as the DAG runs it: a fresh process where HF_HUB_OFFLINE=1 and HF_HUB_CACHE point at the fixture."""
    env = {**os.environ, "HF_HUB_OFFLINE": "1", "HF_HUB_CACHE": str(hub_cache)}
    out = tmp_path / "receipt.json"
    result = subprocess.run([sys.executable, "-m", "picker", "imports", "fetch", "--entry-json", json.dumps(_entry()), "--index", "2",
                             "--cache", str(tmp_path / "cache"), "--out", str(out)],
                            capture_output=True, text=True, env=env, cwd=ROOT, timeout=120)
    assert result.returncode == 0, result.stderr + result.stdout
    assert "model, config, normalization verified; nothing downloaded" in result.stdout
    assert json.loads(out.read_text())["commit"] == COMMIT
    missing = subprocess.run([sys.executable, "-m", "picker", "imports", "fetch", "--entry-json", json.dumps(_entry(model="x.zip")),
                              "--index", "2", "--cache", str(tmp_path / "cache"), "--out", str(tmp_path / "r2.json")],
                             capture_output=True, text=True, env=env, cwd=ROOT, timeout=120)
    assert missing.returncode == 1 and not (tmp_path / "r2.json").exists()
    assert (f"fetch failed: external.subpolicies[2] ('ppo-zoo'): x.zip of hub {REPO} at revision {COMMIT} is not in the "
            "hub cache and the hub cannot be reached (HF_HUB_OFFLINE is set)") in missing.stderr
