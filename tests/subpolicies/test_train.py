"""A tiny real training run per algorithm: outputs in the documented layout, deterministic."""

import json
from pathlib import Path

import numpy as np
import pytest
import torch
import yaml
from stable_baselines3.common.noise import NormalActionNoise, OrnsteinUhlenbeckActionNoise

from picker.envspec import SpecError, load_spec
from picker.subpolicy import ALGO_CLASSES, SubPolicy, _as_chain, algo_class
from picker.subpolicies.train import TrainArgs, algo_kwargs, train

ENVS = Path(__file__).resolve().parents[2] / "envs"

TINY = {
    "ppo": {"n_steps": 64, "batch_size": 32, "n_epochs": 2},
    "trpo": {"n_steps": 64, "batch_size": 32, "n_critic_updates": 2, "cg_max_steps": 3},
    "sac": {"learning_starts": 32, "batch_size": 32, "buffer_size": 1000},
    "a2c": {"n_steps": 16},
    "ddpg": {"learning_starts": 32, "batch_size": 32, "buffer_size": 1000},
    "td3": {"learning_starts": 32, "batch_size": 32, "buffer_size": 1000},
    "tqc": {"learning_starts": 32, "batch_size": 32, "buffer_size": 1000},
}
NEW_ALGOS = ["a2c", "ddpg", "td3", "tqc"]


def tiny_run(tmp_path, algo, arch="mlp", seed=0, name="run", preset="paper", timesteps=128, hyperparams=None):
    args = TrainArgs(env="Pendulum-v1", algo=algo, arch=arch, seed=seed, out=tmp_path / name, preset=preset,
                     budget="smoke", timesteps=timesteps, checkpoint_every=timesteps // 2, eval_episodes=2,
                     hyperparams=TINY[algo] | (hyperparams or {}))
    return args, train(args)


@pytest.mark.slow
@pytest.mark.parametrize("algo", ["ppo", "trpo", "sac"] + NEW_ALGOS)
def test_training_writes_the_documented_layout(tmp_path, algo):
    args, summary = tiny_run(tmp_path, algo, arch="leaky")
    data = np.load(args.out / "evaluations.npz")
    assert data["results"].shape == (len(summary["checkpoints"]), 2)
    assert data["ep_lengths"].shape == data["results"].shape
    assert list(data["timesteps"]) == [c["step"] for c in summary["checkpoints"]]
    assert data["timesteps"][0] >= 64 and data["timesteps"][-1] >= 128
    rows = (args.out / "evaluations.csv").read_text().splitlines()
    assert rows[0] == "step,eval_index,episode,return,length" and len(rows) == 1 + data["results"].size
    on_disk = json.loads((args.out / "summary.json").read_text())
    assert on_disk["best"]["mean"] == max(c["mean"] for c in on_disk["checkpoints"])
    for checkpoint, returns in zip(on_disk["checkpoints"], data["results"]):
        assert checkpoint["mean"] == pytest.approx(returns.mean())
        algo_class(algo).load(checkpoint["path"], device="cpu")


@pytest.mark.slow
@pytest.mark.parametrize("algo", ["ppo", "sac", "td3"])
def test_same_seed_same_weights_and_returns(tmp_path, algo):
    a_args, a = tiny_run(tmp_path, algo, seed=3, name="a")
    b_args, b = tiny_run(tmp_path, algo, seed=3, name="b")
    _, c = tiny_run(tmp_path, algo, seed=4, name="c")
    assert [x["mean"] for x in a["checkpoints"]] == [x["mean"] for x in b["checkpoints"]]
    wa = algo_class(algo).load(a["checkpoints"][-1]["path"]).policy.state_dict()
    wb = algo_class(algo).load(b["checkpoints"][-1]["path"]).policy.state_dict()
    wc = algo_class(algo).load(c["checkpoints"][-1]["path"]).policy.state_dict()
    assert all(torch.equal(wa[k], wb[k]) for k in wa)
    assert not all(torch.equal(wa[k], wc[k]) for k in wa)  # the seed matters
    assert (a_args.out / "evaluations.csv").read_bytes() == (b_args.out / "evaluations.csv").read_bytes()
    # byte-stable checkpoints (picker.io.stable_zip): the same seed gives the same zip, byte for byte, though the
    # runs were made at different times; and SB3 loads it (above)
    for x, y in zip(a["checkpoints"], b["checkpoints"]):
        assert Path(x["path"]).read_bytes() == Path(y["path"]).read_bytes()


@pytest.mark.slow
@pytest.mark.parametrize("algo, arch", [("ppo", "leaky"), ("ppo", "mlp"), ("trpo", "leaky"), ("sac", "leaky"), ("sac", "mlp")])
def test_subpolicy_forward_matches_model_predict(tmp_path, algo, arch):
    """The picker's direct torch path gives exactly SB3's deterministic predict."""
    _, summary = tiny_run(tmp_path, algo, arch=arch)
    checkpoint = summary["checkpoints"][-1]
    model = algo_class(algo).load(checkpoint["path"], device="cpu")
    env = load_spec("Pendulum-v1").make()
    member = SubPolicy.from_record({"name": algo, "algo": algo, "checkpoint": checkpoint["path"]}, env.action_space)
    obs, _ = env.reset(seed=0)
    for t in range(50):
        expected, _ = model.predict(obs, deterministic=True)
        action = member.act(obs, t)
        np.testing.assert_allclose(action, expected, rtol=1e-6, atol=1e-6)
        obs, *_ = env.step(action)


@pytest.mark.slow
@pytest.mark.parametrize("algo, arch", [(a, r) for a in NEW_ALGOS for r in ("mlp", "leaky")])
def test_new_algorithm_trains_saves_and_acts_as_model_predict(tmp_path, algo, arch):
    """A2C, DDPG, TD3, TQC: a few hundred steps, saved, loaded as a member whose fast forward equals predict.

    Pendulum's actions lie in [-2, 2], so a squashed actor's [-1, 1] output must be mapped onto them
    (DDPG, TD3, TQC) and A2C's Gaussian mean clipped to them, as SB3's predict does.
    """
    _, summary = tiny_run(tmp_path, algo, arch=arch, timesteps=300)
    assert summary["timesteps"] >= 300 and summary["algo"] == algo
    checkpoint = summary["checkpoints"][-1]
    model = algo_class(algo).load(checkpoint["path"], device="cpu")
    assert type(model).__name__ == ALGO_CLASSES[algo][1]
    env = load_spec("Pendulum-v1").make()
    member = SubPolicy.from_record({"name": algo, "algo": algo, "checkpoint": checkpoint["path"]}, env.action_space)
    # the fast path replays the network as tensor functions; it is not SB3's own _predict
    modules = ([member.policy.pi_features_extractor, member.policy.mlp_extractor.policy_net, member.policy.action_net]
               if algo == "a2c" else [member.policy.actor.features_extractor, member.policy.actor.mu])
    assert _as_chain(modules) is not None
    obs, _ = env.reset(seed=0)
    actions = []
    for t in range(100):
        expected, _ = model.predict(obs, deterministic=True)
        action = member.act(obs, t)
        np.testing.assert_allclose(action, expected, rtol=1e-6, atol=1e-6)
        actions.append(action)
        obs, *_ = env.step(action)
    assert np.ptp(np.stack(actions)) > 0  # the policy answers its observations, not a constant


@pytest.mark.slow
def test_zoo_noise_becomes_action_noise_and_train_freq_a_tuple(tmp_path):
    """Pendulum's zoo preset for TD3 (noise_type normal, noise_std 0.1, train_freq [1, episode]) trains."""
    spec = load_spec("Pendulum-v1")
    env = spec.make()
    kwargs = algo_kwargs("td3", spec.preset("zoo", "td3")["hyperparams"], env.action_space, "test")
    assert isinstance(kwargs["action_noise"], NormalActionNoise)
    np.testing.assert_array_equal(kwargs["action_noise"]._sigma, [0.1])
    np.testing.assert_array_equal(kwargs["action_noise"]._mu, [0.0])
    assert kwargs["train_freq"] == (1, "episode") and "noise_type" not in kwargs and "noise_std" not in kwargs
    ou = algo_kwargs("ddpg", {"noise_type": "ornstein-uhlenbeck", "noise_std": 0.5}, env.action_space, "test")
    assert isinstance(ou["action_noise"], OrnsteinUhlenbeckActionNoise)
    # a short run on the zoo preset: learning starts early enough to update, one episode per update
    _, summary = tiny_run(tmp_path, "td3", preset="zoo", timesteps=400,
                          hyperparams={"learning_starts": 200, "buffer_size": 1000})
    assert summary["hyperparams"]["noise_type"] == "normal" and summary["hyperparams"]["train_freq"] == [1, "episode"]
    assert summary["timesteps"] >= 400


@pytest.mark.parametrize("algo, hyperparams, message", [
    ("ppo", {"noise_type": "normal", "noise_std": 0.1}, r"noise_type/noise_std given for 'ppo', which takes no action noise; "
                                                         r"only the off-policy algos do: sac, ddpg, td3, tqc"),
    ("td3", {"noise_type": "adaptive-param", "noise_std": 0.2}, r"noise_type 'adaptive-param' unknown; accepted: normal, ornstein-uhlenbeck"),
    ("ddpg", {"noise_type": "normal"}, r"noise_std None must be a positive number \(the sigma of normal noise\)"),
    ("ddpg", {"noise_type": "normal", "noise_std": -0.1}, r"noise_std -0.1 must be a positive number"),
    ("td3", {"noise_type": "normal", "noise_std": 0.1, "noise_std_final": 0.05}, r"noise_std_final .* is not supported"),
])
def test_bad_zoo_noise_is_named(tmp_path, algo, hyperparams, message):
    args = TrainArgs(env="Pendulum-v1", algo=algo, arch="mlp", seed=0, out=tmp_path / "x", budget="smoke",
                     timesteps=64, checkpoint_every=32, hyperparams=hyperparams)
    with pytest.raises(ValueError, match=r"Pendulum-v1.yaml: presets\.paper\." + algo + r"\.hyperparams with --hyperparams: " + message):
        train(args)
    assert not (tmp_path / "x").exists()


def test_bad_zoo_noise_in_a_spec_is_refused_when_the_spec_loads(tmp_path):
    spec = yaml.safe_load((ENVS / "Pendulum-v1.yaml").read_text())
    spec["presets"]["zoo"]["td3"]["hyperparams"]["noise_type"] = "pink"
    (tmp_path / "Pendulum-v1.yaml").write_text(yaml.safe_dump(spec))
    with pytest.raises(SpecError, match=r"Pendulum-v1.yaml: presets\.zoo\.td3\.hyperparams: noise_type 'pink' unknown"):
        load_spec("Pendulum-v1", envs_dir=tmp_path)


def test_bad_budget_is_refused_before_training(tmp_path):
    args = TrainArgs(env="Pendulum-v1", algo="ppo", arch="mlp", seed=0, out=tmp_path / "x", budget="smoke",
                     timesteps=-5)
    with pytest.raises(ValueError, match="timesteps = -5; must be a positive integer"):
        train(args)
    assert not (tmp_path / "x").exists()


@pytest.mark.slow
def test_checkpoint_bytes_equal_across_processes(tmp_path):
    """Two processes train the same seed: their checkpoint zips are byte-identical (picker.io.stable_zip).

    Run in separate processes, with whole episodes in the buffer, so that what differs between runs of the
    same content can differ here: class reprs hold memory addresses, Monitor's episode info holds wall-clock
    times. (Two runs in one process share addresses, and a run shorter than an episode has no episode info.)"""
    import subprocess
    import sys
    import zipfile

    outs = []
    for name in ("a", "b"):
        out = tmp_path / name
        subprocess.run([sys.executable, "-m", "picker", "subpolicies", "--env", "Pendulum-v1", "--algo", "ppo",
                        "--arch", "mlp", "--seed", "0", "--out", str(out), "--preset", "paper", "--budget", "smoke",
                        "--timesteps", "1024", "--checkpoint-every", "512", "--eval-episodes", "1",
                        "--eval-seed", "1000000", "--threads", "1"], check=True, capture_output=True)
        outs.append(sorted((out / "checkpoints").glob("*.zip")))
    assert outs[0] and [p.name for p in outs[0]] == [p.name for p in outs[1]]
    data = json.loads(zipfile.ZipFile(outs[0][-1]).read("data"))
    assert data["ep_info_buffer"][":serialized:"]  # whole episodes were recorded, so their times were there
    assert " at 0x0>" in json.dumps(data["policy_class"])  # and the reprs held addresses
    for x, y in zip(*outs):
        assert x.read_bytes() == y.read_bytes(), f"{x.name}: the two processes' zips differ"
    episodes = algo_class("ppo").load(outs[0][-1]).ep_info_buffer
    assert episodes and all(e["t"] == 0.0 for e in episodes)


def test_checkpoint_bytes_do_not_hold_the_machines_kernel(tmp_path):
    """SB3's system_info.txt names the kernel's release and build: the same training on another machine would
    give other bytes (the golden digests of tests/portable/ are recorded on one machine and checked on others).
    stable_zip keeps the system's name and the versions, not the machine's details."""
    import zipfile

    from picker.io import stable_zip

    lines = "- OS: {os}\n- Python: 3.11.7\n- Stable-Baselines3: 2.9.2\n- PyTorch: 2.13.0+cpu\n"
    paths = []
    for i, os_line in enumerate(["Linux-6.18.44-fc-v5701-x86_64-with-glibc2.36 # 1 SMP PREEMPT_DYNAMIC @0",
                                 "Linux-6.1.0-28-cloud-amd64-x86_64-with-glibc2.36 # 1 SMP Debian 6.1.119-1"]):
        path = tmp_path / f"{i}.zip"
        with zipfile.ZipFile(path, "w") as z:
            z.writestr("data", "{}")
            z.writestr("system_info.txt", lines.format(os=os_line))
        stable_zip(path)
        paths.append(path)
    assert paths[0].read_bytes() == paths[1].read_bytes()
    with zipfile.ZipFile(paths[0]) as z:
        assert z.read("system_info.txt").decode() == lines.format(os="Linux")
