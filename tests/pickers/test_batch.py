"""``python -m picker baselines batch``: the baselines of one scenario and seed in one process write, byte for
byte, the final.json each one's own command writes (picker/baselines/batch.py), and refuse bad input before any
episode."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import pytest

from picker.baselines import cli as baseline_cli
from picker.subpolicy import algo_class


def picker(*args: str) -> None:
    """``python -m picker ...`` in a process of its own, as a Snakemake job runs it."""
    subprocess.run([sys.executable, "-m", "picker", *args], check=True, capture_output=True, text=True)


def singles_and_batch(tmp_path: Path, env: str, scenario: Path, members: list[str], terms: list[int], episodes: int):
    common = ["--env", env, "--scenario", str(scenario), "--seed", "2", "--final-episodes", str(episodes)]
    single, batch = tmp_path / "single", tmp_path / "batch"
    for m in members:
        picker("baselines", "member", "--member", m, *common, "--out", str(single / f"member-{m}.json"))
    for k in terms:
        picker("baselines", "random-picker", "--term", str(k), *common, "--out", str(single / f"random-k{k}.json"))
    picker("baselines", "batch", *common, "--members", *members,
           "--member-outs", *(str(batch / f"member-{m}.json") for m in members),
           "--terms", *map(str, terms), "--term-outs", *(str(batch / f"random-k{k}.json") for k in terms))
    names = [f"member-{m}.json" for m in members] + [f"random-k{k}.json" for k in terms]
    return [(single / n).read_bytes() for n in names], [(batch / n).read_bytes() for n in names]


@pytest.mark.slow
def test_batch_writes_the_bytes_of_the_single_commands(tmp_path, scenario_json):
    single, batch = singles_and_batch(tmp_path, "Pendulum-v1", scenario_json, ["ppo", "sac"], [1, 6], 3)
    assert batch == single


@pytest.fixture
def ant_scenario(tmp_path) -> Path:
    """A scenario of two untrained SB3 models on the ant: a bullet env, whose first reset in a client differs from
    its later ones, so each baseline of the batch must start from a fresh env as its own command does."""
    import json

    import pybullet_envs_gymnasium  # noqa: F401 - registers the id

    env = gym.make("AntBulletEnv-v0")
    members = []
    for algo in ("ppo", "sac"):
        path = tmp_path / f"{algo}.zip"
        algo_class(algo)("MlpPolicy", env, seed=0, device="cpu").save(path)
        members.append({"name": algo, "algo": algo, "checkpoint": str(path)})
    env.close()
    scenario = tmp_path / "ant.json"
    scenario.write_text(json.dumps({"name": "similar", "members": members}))
    return scenario


@pytest.mark.slow
def test_batch_on_a_bullet_env(tmp_path, ant_scenario):
    single, batch = singles_and_batch(tmp_path, "AntBulletEnv-v0", ant_scenario, ["ppo", "sac"], [3], 2)
    assert batch == single


@pytest.mark.parametrize("extra, message", [
    (["--members", "ppo", "trpo", "--member-outs", "a.json"], "--members gives 2 values"),
    (["--terms", "1", "--term-outs", "a.json", "b.json"], "--terms gives 1 values"),
    ([], "nothing to run"),
    (["--members", "dqn", "--member-outs", "a.json"], "'dqn' is not in scenario"),
    (["--terms", "0", "--term-outs", "a.json"], "--terms 0"),
])
def test_bad_input_is_named_before_any_episode(tmp_path, scenario_json, capsys, extra, message):
    code = baseline_cli.main(["batch", "--env", "Pendulum-v1", "--scenario", str(scenario_json), "--seed", "0",
                              *extra])
    assert code == 1 and message in capsys.readouterr().err
    assert not list(tmp_path.glob("*.json"))  # nothing written
