"""Divergence is caught: a run whose numbers become NaN or inf fails its own job, naming the run, step and quantity."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from picker.io import Divergence
from picker.subpolicies import cli as train_cli
from picker.subpolicies import train as train_run


@pytest.mark.parametrize("algo, hyperparams", [
    ("ppo", {"learning_rate": 1e12, "n_steps": 64, "batch_size": 64}),
    ("sac", {"learning_rate": 1e12, "learning_starts": 50}),
])
def test_diverging_learning_rate_fails_the_subpolicy_run(tmp_path: Path, algo: str, hyperparams: dict) -> None:
    args = train_run.TrainArgs(env="Pendulum-v1", algo=algo, arch="mlp", seed=0, out=tmp_path, budget="smoke",
                               timesteps=1000, checkpoint_every=500, eval_episodes=1, hyperparams=hyperparams)
    with pytest.raises(Divergence) as exc:
        train_run.train(args)
    assert 0 < exc.value.step <= 200 and "diverged:" in str(exc.value)
    assert not (tmp_path / "summary.json").exists()  # nothing is written as if the run had succeeded


def test_cli_records_the_failure_and_exits_non_zero(tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    code = train_cli.main(["--env", "Pendulum-v1", "--algo", "sac", "--arch", "mlp", "--seed", "3", "--out",
                           str(tmp_path), "--budget", "smoke", "--timesteps", "400", "--checkpoint-every", "200",
                           "--eval-episodes", "1", "--hyperparams", json.dumps({"learning_rate": 1e12,
                                                                                 "learning_starts": 50})])
    assert code == 1
    err = capsys.readouterr().err
    assert "error: sub-policy Pendulum-v1 sac-mlp seed 3: diverged:" in err and "training env step" in err
    record = json.loads((tmp_path / "failed.json").read_text())
    assert record["kind"] == "subpolicy" and record["run"] == "sub-policy Pendulum-v1 sac-mlp seed 3"
    assert record["step"] > 0 and record["quantity"]
