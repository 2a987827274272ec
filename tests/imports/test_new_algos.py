"""A2C, DDPG, TD3 and TQC come in as the paper's three do: SB3 2.x zips and rl-baselines3-zoo run folders."""

from __future__ import annotations

import io
import pickle
import zipfile

import numpy as np
import pytest
import torch

from picker.envspec import ALGOS
from picker.imports.convert import import_subpolicy
from picker.imports.sources import ExternalError, read_zoo_config
from picker.subpolicy import SubPolicy
from tools.fixtures import NEW_ALGOS, ZOO_SETUPS, fake_gym, make_fixtures, train_tiny, write_zoo_folder

ENV = "Pendulum-v1"
SEED = 1_000_000
STEPS = {"a2c": 256, "ddpg": 200, "td3": 200, "tqc": 200}


def zip_state_dict(path) -> dict[str, torch.Tensor]:
    with zipfile.ZipFile(path) as archive:
        return torch.load(io.BytesIO(archive.read("policy.pth")), weights_only=True)


@pytest.mark.slow
@pytest.mark.parametrize("algo", NEW_ALGOS)
def test_sb3_2x_zip_imports_and_acts_as_the_original(tmp_path, spec, spaces, observations, algo):
    env = spec.make()
    model = train_tiny(algo, env, STEPS[algo], seed=5)
    env.close()
    model.save(tmp_path / f"{algo}.zip")
    summary = import_subpolicy({"name": algo, "algo": algo, "zip": str(tmp_path / f"{algo}.zip")}, 0, ENV,
                               tmp_path / "out", episodes=2, eval_seed=SEED)
    assert summary["algo"] == algo and summary["sb3_version"].startswith("2.") and summary["time_feature"] is None
    member = SubPolicy.from_checkpoint(algo, algo, tmp_path / "out" / "policy.zip", spaces[1])
    expected, _ = model.predict(observations, deterministic=True)
    acted = np.stack([member.act(o) for o in observations])
    np.testing.assert_allclose(acted, expected, rtol=1e-5, atol=1e-6)
    assert np.ptp(acted) > 0  # the observations spread over the box give different actions


@pytest.mark.slow
@pytest.mark.parametrize("algo", NEW_ALGOS)
def test_zoo_run_folder_imports(tmp_path, spec, spaces, observations, algo):
    """Set up as the zoo's AntBulletEnv-v0 agents: A2C normalised without wrapper, the others time-featured."""
    setup = ZOO_SETUPS[algo]
    folder = write_zoo_folder(tmp_path / "zoo", ENV, STEPS[algo], seed=0, algo=algo)
    assert folder == tmp_path / "zoo" / algo / f"{spec.id}_1"
    config = read_zoo_config(folder / spec.id / "config.yml")  # zoo spellings such as train_freq [1, episode] read safely
    assert config["normalize"] is setup["normalize"]
    summary = import_subpolicy({"name": f"{algo}-zoo", "algo": algo, "zoo": str(folder)}, 0, ENV, tmp_path / "out",
                               episodes=2, eval_seed=SEED)
    assert summary["sb3_version"] == "1.6.2"  # the folder's zip is rewritten as the zoo's published 1.x agents are
    assert summary["time_feature"] == (spec.max_episode_steps if setup["time_feature"] else None)
    assert set(summary["files"]) == {"model", "config"} | ({"normalization"} if setup["normalize"] else set())
    # the weights are the zip's, one to one
    imported = zip_state_dict(tmp_path / "out" / "policy.zip")
    source = zip_state_dict(folder / f"{spec.id}.zip")
    assert set(imported) == set(source) and all(torch.equal(imported[k], source[k]) for k in source)
    checkpoint = summary["checkpoints"][0]
    member = SubPolicy.from_record({"name": algo, "algo": algo, "checkpoint": checkpoint["path"],
                                    "normalization": checkpoint["normalization"],
                                    "time_feature": summary["time_feature"]}, spaces[1])
    vec = None
    if setup["normalize"]:
        with fake_gym():
            vec = pickle.loads((folder / spec.id / "vecnormalize.pkl").read_bytes())  # the true statistics, unsafely
    for t, obs in enumerate(observations):
        seen = np.append(obs, 1.0 - t / spec.max_episode_steps) if setup["time_feature"] else obs
        if vec is not None:
            seen = np.clip((seen - vec.obs_rms.mean) / np.sqrt(vec.obs_rms.var + vec.epsilon), -vec.clip_obs, vec.clip_obs)
        want = member.policy.predict(seen.astype(np.float32), deterministic=True)[0]
        np.testing.assert_allclose(member.act(obs, t), want, rtol=1e-5, atol=1e-6)


@pytest.mark.slow
def test_a_td3_zip_named_as_another_algo_is_refused(tmp_path, spec):
    env = spec.make()
    model = train_tiny("td3", env, 150, seed=1)
    env.close()
    model.save(tmp_path / "td3.zip")
    with pytest.raises(ExternalError, match=r"policy\.pth does not fit a sac policy .* missing \[.*\], unexpected \[.*actor\.mu"):
        import_subpolicy({"name": "x", "algo": "sac", "zip": str(tmp_path / "td3.zip")}, 0, ENV, tmp_path / "o", 1, SEED)
    with pytest.raises(ExternalError, match=r"algo 'dqn' unknown; accepted: " + ", ".join(ALGOS)):
        import_subpolicy({"name": "x", "algo": "dqn", "zip": str(tmp_path / "td3.zip")}, 0, ENV, tmp_path / "o", 1, SEED)


@pytest.mark.slow
def test_fixture_command_writes_every_new_algo(tmp_path):
    manifest = make_fixtures(tmp_path / "fx", ENV, steps=256)
    for algo in NEW_ALGOS:
        assert f"sb3-2x-{algo}.zip" in manifest["sha256"]
        assert f"zoo/{algo}/{ENV}_1/{ENV}.zip" in manifest["sha256"]
        assert manifest["zoo_folders"][algo] == str(tmp_path / "fx" / "zoo" / algo / f"{ENV}_1")


@pytest.mark.slow
def test_only_the_network_kwargs_are_resolved(tmp_path, spec):
    """A2C saves optimizer_class=RMSprop (outside the allowed packages): dropped unread, with a note. A class
    outside them where the network needs it (activation_fn) is still refused, never imported."""
    import json

    env = spec.make()
    model = train_tiny("a2c", env, 64, seed=0)
    env.close()
    model.save(tmp_path / "a2c.zip")
    summary = import_subpolicy({"name": "a", "algo": "a2c", "zip": str(tmp_path / "a2c.zip")}, 0, ENV, tmp_path / "out", 1, SEED)
    assert "dropped policy_kwargs 'optimizer_class' (not needed to act)" in summary["notes"]
    with zipfile.ZipFile(tmp_path / "a2c.zip") as archive:
        members = {name: archive.read(name) for name in archive.namelist()}
    data = json.loads(members["data"])
    data["policy_kwargs"]["activation_fn"] = "<class 'os.system'>"
    members["data"] = json.dumps(data).encode()
    with zipfile.ZipFile(tmp_path / "evil.zip", "w") as archive:
        for name, content in members.items():
            archive.writestr(name, content)
    with pytest.raises(ExternalError, match=r"activation_fn'\]: class os\.system is outside the allowed packages"):
        import_subpolicy({"name": "e", "algo": "a2c", "zip": str(tmp_path / "evil.zip")}, 0, ENV, tmp_path / "o", 1, SEED)
