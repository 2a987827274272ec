"""A tiny real training run per algorithm: outputs in the documented layout, deterministic."""

import json

import numpy as np
import pytest
import torch

from picker.envspec import load_spec
from picker.subpolicy import SubPolicy, algo_class
from picker.train.run import TrainArgs, train

TINY = {
    "ppo": {"n_steps": 64, "batch_size": 32, "n_epochs": 2},
    "trpo": {"n_steps": 64, "batch_size": 32, "n_critic_updates": 2, "cg_max_steps": 3},
    "sac": {"learning_starts": 32, "batch_size": 32, "buffer_size": 1000},
}


def tiny_run(tmp_path, algo, arch="mlp", seed=0, name="run", preset="paper"):
    args = TrainArgs(env="Pendulum-v1", algo=algo, arch=arch, seed=seed, out=tmp_path / name, preset=preset,
                     budget="smoke", timesteps=128, checkpoint_every=64, eval_episodes=2, hyperparams=TINY[algo])
    return args, train(args)


@pytest.mark.slow
@pytest.mark.parametrize("algo", ["ppo", "trpo", "sac"])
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
@pytest.mark.parametrize("algo", ["ppo", "sac"])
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


def test_bad_budget_is_refused_before_training(tmp_path):
    args = TrainArgs(env="Pendulum-v1", algo="ppo", arch="mlp", seed=0, out=tmp_path / "x", budget="smoke",
                     timesteps=-5)
    with pytest.raises(ValueError, match="timesteps = -5; must be a positive integer"):
        train(args)
    assert not (tmp_path / "x").exists()
