"""Loading what is really out there: SB3 2.x zips, SB3 1.x zips pickled under old gym, rl-zoo folders."""

from __future__ import annotations

import pickle

import numpy as np
import pytest
from stable_baselines3.common.evaluation import evaluate_policy
from stable_baselines3.common.vec_env import DummyVecEnv

from picker.imports.convert import import_subpolicy
from picker.imports.sources import read_zoo_config, time_feature_steps, zoo_normalize
from picker.subpolicy import ObsNormalization, SubPolicy, algo_class
from tools.fixtures import as_sb3_1x, fake_gym, train_tiny, write_zoo_folder

ENV = "Pendulum-v1"
SEED = 1_000_000


@pytest.mark.parametrize("algo", ["ppo", "sac"])
def test_sb3_1x_zip_under_old_gym(tmp_path, spec, spaces, observations, algo):
    """A plain SB3 2.x load fails on the fixture (as on real 1.x zips); the import acts like the original."""
    env = spec.make()
    model = train_tiny(algo, env, 256 if algo == "ppo" else 150, seed=1)
    env.close()
    model.save(tmp_path / "today.zip")
    as_sb3_1x(tmp_path / "today.zip", tmp_path / "old.zip")
    with pytest.raises(ModuleNotFoundError, match="gym"):
        algo_class(algo).load(tmp_path / "old.zip", device="cpu")
    summary = import_subpolicy({"name": "old", "algo": algo, "zip": str(tmp_path / "old.zip")}, 0, ENV,
                               tmp_path / "out", episodes=2, eval_seed=SEED)
    assert summary["sb3_version"] == "1.6.2" and summary["arch"] == "external" and summary["seed"] is None
    imported = SubPolicy.from_checkpoint("old", algo, tmp_path / "out" / "policy.zip", spaces[1])
    expected, _ = model.predict(observations, deterministic=True)
    np.testing.assert_allclose(np.stack([imported.act(o) for o in observations]), expected, rtol=1e-5, atol=1e-6)


def test_sb3_2x_zip_evaluation_equals_evaluate_policy(tmp_path, spec):
    """The 10-episode re-evaluation follows the trained sub-policies' seed convention (SB3's evaluate_policy)."""
    env = spec.make()
    model = train_tiny("ppo", env, 256, seed=2)
    env.close()
    model.save(tmp_path / "ppo.zip")
    summary = import_subpolicy({"name": "ppo", "algo": "ppo", "zip": str(tmp_path / "ppo.zip")}, 0, ENV,
                               tmp_path / "out", episodes=3, eval_seed=SEED)
    eval_env = DummyVecEnv([spec.make])
    eval_env.seed(SEED)
    returns, lengths = evaluate_policy(model, eval_env, n_eval_episodes=3, deterministic=True,
                                       return_episode_rewards=True, warn=False)
    npz = np.load(tmp_path / "out" / "evaluations.npz")
    np.testing.assert_allclose(npz["results"][0], returns, rtol=1e-6)
    assert npz["ep_lengths"][0].tolist() == lengths and npz["timesteps"].tolist() == [0]
    assert summary["final"]["mean"] == pytest.approx(np.mean(returns))
    assert summary["checkpoints"][0]["normalization"] is None and summary["time_feature"] is None
    rows = (tmp_path / "out" / "evaluations.csv").read_text().splitlines()
    assert rows[0] == "step,eval_index,episode,return,length" and len(rows) == 4


def test_zoo_folder_with_vecnormalize_and_time_feature(tmp_path, spec, spaces, observations):
    folder = write_zoo_folder(tmp_path / "zoo", ENV, steps=256, seed=0)
    pkl = folder / spec.id / "vecnormalize.pkl"
    with pytest.raises(ModuleNotFoundError, match="gym"):
        pickle.loads(pkl.read_bytes())  # realistic: the pickle names old gym's Box
    with fake_gym():
        vec = pickle.loads(pkl.read_bytes())  # the true statistics, read the unsafe way for comparison
    summary = import_subpolicy({"name": "zoo", "algo": "ppo", "zoo": str(folder), "expected_return": -1.0e6,
                                "tolerance": 1.0}, 0, ENV, tmp_path / "out", episodes=2, eval_seed=SEED)
    assert summary["time_feature"] == spec.max_episode_steps
    assert summary["within_tolerance"] is False  # a return of -1e6 +- 1 is far off: the report flags it
    assert set(summary["files"]) == {"model", "config", "normalization"}
    norm = ObsNormalization.load(tmp_path / "out" / "normalization.npz")
    np.testing.assert_allclose(norm.mean, vec.obs_rms.mean)
    np.testing.assert_allclose(norm.var, vec.obs_rms.var)
    assert norm.clip == vec.clip_obs and norm.epsilon == vec.epsilon
    # the imported member acts as the zoo agent would on VecNormalize(TimeFeatureWrapper(env)) observations
    checkpoint = summary["checkpoints"][0]
    member = SubPolicy.from_record({"name": "zoo", "algo": "ppo", "checkpoint": checkpoint["path"],
                                    "normalization": checkpoint["normalization"],
                                    "time_feature": summary["time_feature"]}, spaces[1])
    for t, obs in enumerate(observations):
        featured = np.append(obs, 1.0 - t / spec.max_episode_steps).astype(np.float32)
        scaled = np.clip((featured - vec.obs_rms.mean) / np.sqrt(vec.obs_rms.var + vec.epsilon), -vec.clip_obs, vec.clip_obs)
        want = member.policy.predict(scaled.astype(np.float32), deterministic=True)[0]
        np.testing.assert_allclose(member.act(obs, t), want, rtol=1e-5, atol=1e-6)


def test_zoo_config_is_read_safely(tmp_path):
    config = tmp_path / "config.yml"
    config.write_text("!!python/object/apply:collections.OrderedDict\n- - - env_wrapper\n"
                      "    - sb3_contrib.common.wrappers.TimeFeatureWrapper\n  - - normalize\n"
                      "    - '{''norm_obs'': True, ''norm_reward'': False}'\n")
    loaded = read_zoo_config(config)
    assert loaded["env_wrapper"] == "sb3_contrib.common.wrappers.TimeFeatureWrapper"
    assert zoo_normalize(loaded["normalize"], "x") is True
    assert time_feature_steps(loaded["env_wrapper"], "x") == 1000
    evil = tmp_path / "evil.yml"
    evil.write_text("!!python/object/apply:os.system ['touch pwned']\n")
    from picker.imports.sources import ExternalError

    with pytest.raises(ExternalError, match="not a readable rl-zoo config.yml"):
        read_zoo_config(evil)
    assert not (tmp_path / "pwned").exists()


def test_wrapper_forms():
    assert time_feature_steps([{"sb3_contrib.common.wrappers.TimeFeatureWrapper": {"max_steps": 500}}], "x") == 500
    assert time_feature_steps(["utils.wrappers.TimeFeatureWrapper"], "x") == 1000
    assert time_feature_steps(None, "x") is None
    assert zoo_normalize("{'norm_obs': False}", "x") is False
    from picker.imports.sources import ExternalError

    with pytest.raises(ExternalError, match="cannot be reproduced by the picker"):
        time_feature_steps(["rl_zoo3.wrappers.ActionSmoothingWrapper"], "entry 0")


@pytest.mark.parametrize("algo, net_arch, old", [
    ("ppo", {"pi": [32], "vf": [16]}, True),   # zoo agents use gSDE
    ("sac", [32, 32], True),
    ("ppo", [32, 32], False),                  # in SB3 2.x a list is per head, not shared layers
])
def test_gsde_and_custom_net_arch(tmp_path, spec, spaces, observations, algo, net_arch, old):
    env = spec.make()
    model = train_tiny(algo, env, 256 if algo == "ppo" else 150, seed=4, use_sde=True,
                       policy_kwargs={"log_std_init": -2, "net_arch": net_arch})
    env.close()
    model.save(tmp_path / "src.zip")
    source = tmp_path / "src.zip"
    if old:
        as_sb3_1x(source, tmp_path / "old.zip")
        source = tmp_path / "old.zip"
    summary = import_subpolicy({"name": "m", "algo": algo, "zip": str(source)}, 0, ENV, tmp_path / "out", 1, SEED)
    assert summary["use_sde"] is True and summary["converted_shared_layers"] is False
    imported = SubPolicy.from_checkpoint("m", algo, tmp_path / "out" / "policy.zip", spaces[1])
    expected, _ = model.predict(observations, deterministic=True)
    np.testing.assert_allclose(np.stack([imported.act(o) for o in observations]), expected, rtol=1e-5, atol=1e-6)
