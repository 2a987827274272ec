"""Security and bad input: sha256 checked before anything is parsed; missing files, wrong spaces, foreign pickles."""

from __future__ import annotations

import json
import os
import pickle

import gymnasium as gym
import numpy as np
import pytest

import picker.imports.convert as run
from picker.imports import cli
from picker.config import ConfigError, check_config
from picker.imports.convert import import_subpolicy
from picker.imports.safe_pickle import RestrictedUnpickler, load_vecnormalize
from picker.imports.sources import ExternalError
from picker.io import sha256_file
from tools.fixtures import write_shared_1x_zip

ENV = "Pendulum-v1"


@pytest.fixture
def shared_zip(tmp_path, spaces):
    path = tmp_path / "shared.zip"
    write_shared_1x_zip(path, *spaces)
    return path


def _forbid(monkeypatch, *names):
    def boom(*args, **kwargs):
        raise AssertionError("parsed a file whose sha256 did not match")

    for name in names:
        monkeypatch.setattr(run, name, boom)


def test_sha256_mismatch_is_refused_before_anything_is_read(tmp_path, shared_zip, monkeypatch):
    _forbid(monkeypatch, "read_zip", "normalization_from_vecnormalize", "rebuild")
    entry = {"name": "x", "algo": "ppo", "zip": str(shared_zip), "sha256": "0" * 64}
    with pytest.raises(ExternalError, match=r"sha256 of .*shared.zip is [0-9a-f]{64}, but the config expects 0{64}; refusing"):
        import_subpolicy(entry, 3, ENV, tmp_path / "out", episodes=1, eval_seed=1_000_000)
    assert not (tmp_path / "out").exists()


def test_matching_sha256_is_recorded(tmp_path, shared_zip):
    digest = sha256_file(shared_zip)
    summary = import_subpolicy({"name": "x", "algo": "ppo", "zip": str(shared_zip), "sha256": digest.upper()}, 0, ENV,
                               tmp_path / "out", episodes=1, eval_seed=1_000_000)
    assert summary["source_sha256"] == digest and summary["sha256_verified"] == ["model"]


def test_zoo_normalization_hash_is_checked_before_unpickling(tmp_path, monkeypatch):
    from tools.fixtures import write_zoo_folder

    folder = write_zoo_folder(tmp_path / "zoo", ENV, steps=256)
    _forbid(monkeypatch, "read_zip", "normalization_from_vecnormalize", "rebuild")
    entry = {"name": "z", "algo": "ppo", "zoo": str(folder), "sha256": {"normalization": "a" * 64}}
    with pytest.raises(ExternalError, match=r"vecnormalize.pkl is [0-9a-f]{64}, but the config expects a{64}"):
        import_subpolicy(entry, 0, ENV, tmp_path / "out", episodes=1, eval_seed=1_000_000)


def test_missing_files(tmp_path):
    with pytest.raises(ExternalError, match=r"external.subpolicies\[2\] \('gone'\): model file .*nope.zip does not exist"):
        import_subpolicy({"name": "gone", "algo": "ppo", "zip": str(tmp_path / "nope.zip")}, 2, ENV, tmp_path / "o", 1, 1_000_000)
    with pytest.raises(ExternalError, match="zoo folder .* does not exist"):
        import_subpolicy({"name": "gone", "algo": "ppo", "zoo": str(tmp_path / "nozoo")}, 0, ENV, tmp_path / "o", 1, 1_000_000)
    (tmp_path / "emptyzoo").mkdir()
    with pytest.raises(ExternalError, match=r"model file .*Pendulum-v1.zip does not exist"):
        import_subpolicy({"name": "gone", "algo": "ppo", "zoo": str(tmp_path / "emptyzoo")}, 0, ENV, tmp_path / "o", 1, 1_000_000)


def test_action_space_mismatch_is_refused_before_rebuilding(tmp_path, spaces, monkeypatch):
    wrong = gym.spaces.Box(-1.0, 1.0, (2,), np.float32)
    write_shared_1x_zip(tmp_path / "two.zip", spaces[0], wrong)
    _forbid(monkeypatch, "rebuild")
    with pytest.raises(ExternalError, match=r"action space has shape \(2,\) but env Pendulum-v1's is Box\(-2.0, 2.0, \(1,\)"):
        import_subpolicy({"name": "two", "algo": "ppo", "zip": str(tmp_path / "two.zip")}, 0, ENV, tmp_path / "o", 1, 1_000_000)
    bounds = gym.spaces.Box(-1.0, 1.0, (1,), np.float32)
    write_shared_1x_zip(tmp_path / "bounds.zip", spaces[0], bounds)
    with pytest.raises(ExternalError, match=r"action space low \[-1.0\] differs from env Pendulum-v1's \[-2.0\]"):
        import_subpolicy({"name": "b", "algo": "ppo", "zip": str(tmp_path / "bounds.zip")}, 0, ENV, tmp_path / "o", 1, 1_000_000)


def test_observation_shape_mismatch_names_the_time_feature(tmp_path, shared_zip):
    entry = {"name": "tf", "algo": "ppo", "zip": str(shared_zip), "wrappers": ["sb3_contrib.common.wrappers.TimeFeatureWrapper"]}
    with pytest.raises(ExternalError, match=r"observation space has shape \(3,\) but the policy would see \(4,\) \(env 3 \+ time feature\)"):
        import_subpolicy(entry, 0, ENV, tmp_path / "o", 1, 1_000_000)


def test_algo_and_source_are_checked(tmp_path, shared_zip):
    with pytest.raises(ExternalError, match="algo 'dqn' unknown; accepted: ppo, trpo, sac, a2c, ddpg, td3, tqc"):
        import_subpolicy({"name": "x", "algo": "dqn", "zip": str(shared_zip)}, 0, ENV, tmp_path / "o", 1, 1_000_000)
    with pytest.raises(ExternalError, match="exactly one of `zip`"):
        import_subpolicy({"name": "x", "algo": "ppo"}, 0, ENV, tmp_path / "o", 1, 1_000_000)
    with pytest.raises(ExternalError, match="expected_return given without tolerance"):
        import_subpolicy({"name": "x", "algo": "ppo", "zip": str(shared_zip), "expected_return": 1.0}, 0, ENV, tmp_path / "o", 1, 1_000_000)
    with pytest.raises(ExternalError, match="cannot build a sac MlpPolicy with policy_kwargs"):
        import_subpolicy({"name": "x", "algo": "sac", "zip": str(shared_zip)}, 0, ENV, tmp_path / "o", 1, 1_000_000)


class _Evil:
    def __init__(self, marker: str) -> None:
        self.marker = marker

    def __reduce__(self):
        return (os.system, (f"touch {self.marker}",))


def test_restricted_unpickler_refuses_foreign_callables(tmp_path):
    marker = tmp_path / "pwned"
    path = tmp_path / "vecnormalize.pkl"
    path.write_bytes(pickle.dumps(_Evil(str(marker))))
    with pytest.raises(pickle.UnpicklingError, match=r"refusing to unpickle global (posix|os)\.system"):
        load_vecnormalize(path)
    assert not marker.exists()
    with pytest.raises(pickle.UnpicklingError, match="builtins.eval"):
        import io

        RestrictedUnpickler(io.BytesIO(b"cbuiltins\neval\n(S'1'\ntR."), "inline").load()


def test_cli_reports_errors(tmp_path, capsys):
    code = cli.main(["convert", "--env", ENV, "--entry-json", json.dumps({"name": "g", "algo": "ppo", "zip": str(tmp_path / "no.zip")}),
                     "--out", str(tmp_path / "o")])
    assert code == 1 and "does not exist" in capsys.readouterr().err


def _config(**external):
    return {"envs": [ENV], "budget": "smoke", "seeds": [0], "subpolicies": {"algos": [], "archs": []},
            "evaluation": {"episodes": 2, "final_episodes": 2}, "picker": {"terms": [1]}, "external": external}


def test_schema_accepts_entries_and_names_bad_ones():
    check_config(_config(subpolicies=[{"name": "a", "algo": "ppo", "zip": "a.zip", "sha256": {"model": "f" * 64}},
                                      {"name": "b", "algo": "sac", "zoo": "runs/b", "expected_return": 3.0, "tolerance": 1}]))
    with pytest.raises(ConfigError, match=r"external.subpolicies.0"):
        check_config(_config(subpolicies=[{"name": "a", "algo": "ppo", "zip": "a.zip", "zoo": "b"}]))
    with pytest.raises(ConfigError, match=r"external.subpolicies.0"):
        check_config(_config(subpolicies=[{"name": "a", "algo": "ppo", "zip": "a.zip", "sha256": "xyz"}]))
    with pytest.raises(ConfigError, match=r"'dqn' is not one of"):
        check_config(_config(subpolicies=[{"name": "a", "algo": "dqn", "zip": "a.zip"}]))


def test_workflow_helpers_name_the_entry_files(tmp_path, spec, shared_zip):
    from types import SimpleNamespace

    from picker.config import Config
    from picker.workflow import Stages

    entries = [{"name": "a", "algo": "ppo", "zip": str(shared_zip)},
               {"name": "b", "algo": "ppo", "zip": str(tmp_path / "x.zip"), "normalization": "n.npz"}]
    config = {"envs": [ENV], "budget": "smoke", "seeds": [0], "subpolicies": {"algos": [], "archs": []},
              "evaluation": {"episodes": 10, "final_episodes": 1}, "picker": {"terms": [1]},
              "external": {"tolerance": 50, "subpolicies": entries}}
    stage = Stages(Config.from_dict(config))
    wc = SimpleNamespace(env=ENV, name="b")
    assert stage.import_index(wc) == 1
    assert json.loads(stage.import_entry_json(wc))["name"] == "b"
    assert stage.import_source_files(wc) == [str(tmp_path / "x.zip"), "n.npz"]
    assert stage.import_tolerance_arg(wc) == "--tolerance 50.0"
    assert stage.import_runtime(wc) == 5
