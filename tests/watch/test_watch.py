"""``python -m picker watch`` (picker/watch/cli.py): a traced picker episode on AntBulletEnv-v0 rendered headless (pybullet's
TinyRenderer) into an mp4 with the expected frames, each frame's banner in the recorded member's colour and naming
it; bad input refused before any rendering. Untrained members and a 60-step picker: seconds."""

from __future__ import annotations

import json
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

from picker.envspec import load_spec
from picker.pickers import cli as pickers_cli
from picker.subpolicy import algo_class
from picker.watch import cli as watch

ENV = "AntBulletEnv-v0"


def write_scenario(results: Path, env_name: str) -> Path:
    """results/{env}/scenarios/similar.json over two untrained members (ppo, trpo) built on the env's spaces."""
    env = load_spec(env_name).make()
    members = []
    for algo in ("ppo", "trpo"):
        path = results / "subpolicies" / f"{algo}.zip"
        path.parent.mkdir(parents=True, exist_ok=True)
        algo_class(algo)("MlpPolicy", env, seed=0, device="cpu").save(path)
        members.append({"source": "trained", "algo": algo, "arch": "mlp", "seed": 0, "step": 0, "checkpoint": str(path),
                        "normalization": None, "time_feature": None, "returns": [0.0], "mean": 0.0, "std": 0.0,
                        "name": algo, "target": 0.0})
    env.close()
    scenario = results / "scenarios" / "similar.json"
    scenario.parent.mkdir(parents=True)
    scenario.write_text(json.dumps({"name": "similar", "rule": "similar", "target": 0.0, "members": members}))
    return scenario


@pytest.fixture(scope="module")
def ant_run(tmp_path_factory) -> Path:
    """results/AntBulletEnv-v0/{scenarios/similar.json, pickers/similar/paper/k3/seed0}: two untrained members."""
    results = tmp_path_factory.mktemp("antrun") / "results" / ENV
    scenario = write_scenario(results, ENV)
    run = results / "pickers" / "similar" / "paper" / "k3" / "seed0"
    assert pickers_cli.main(["--env", ENV, "--scenario", str(scenario), "--term", "3", "--seed", "0", "--budget", "smoke",
                             "--timesteps", "60", "--eval-every", "30", "--eval-episodes", "1", "--final-episodes", "2",
                             "--trace-episodes", "2", "--out", str(run)]) == 0
    return run


def frames_of(path: Path) -> list[np.ndarray]:
    import imageio.v2 as imageio

    with imageio.get_reader(path) as reader:
        return [np.asarray(frame) for frame in reader]


def test_a_traced_episode_renders_headless_with_each_frame_naming_its_member(ant_run, tmp_path, capsys):
    out = tmp_path / "ep1.mp4"
    assert watch.main([str(ant_run), "--episode", "1", "--steps", "24", "--out", str(out)]) == 0
    assert "wrote" in capsys.readouterr().out
    frames = frames_of(out)
    with np.load(ant_run / "trace.npz") as npz:
        recorded = npz["step_member"][npz["step_episode"] == 1][:24]  # an untrained ant may fall before step 24
        names = [str(n) for n in npz["members"]]
    assert len(frames) == len(recorded) >= 10 and frames[0].shape == (240 + watch.BANNER, 320, 3)
    colours = np.array([watch.member_colour(names, n) for n in names], dtype=float)
    for frame, member in zip(frames, recorded):
        banner = frame[2:watch.BANNER - 2, 150:310].reshape(-1, 3).astype(float)  # right of the text
        nearest = np.argmin(np.abs(colours - np.median(banner, axis=0)).sum(axis=1))
        assert nearest == member  # the banner's colour is the recorded member's (after H.264)
    loaded = watch.load_run(ant_run)
    recorded_actor = watch.actor_of("", loaded, names)  # the run's own decisions
    replayed = watch.replay(loaded, watch.read_trace(ant_run), 1, recorded_actor, 24)
    texts = watch.banner_texts(replayed, names, recorded_actor)
    assert [t.split()[0] for t in texts] == [names[m] for m in recorded] and texts[5].split()[1:3] == ["step", "5"]


def test_a_member_alone_on_the_same_episode(ant_run, tmp_path):
    out = tmp_path / "trpo.mp4"
    assert watch.main([str(ant_run), "--actor", "member:trpo", "--steps", "6", "--out", str(out)]) == 0
    assert len(frames_of(out)) == 6  # (an untrained ant alone lasts longer than 6 steps)


def test_poster_and_stills_beside_the_video_and_the_random_picker(ant_run, tmp_path, capsys):
    from PIL import Image

    out = tmp_path / "random.mp4"
    assert watch.main([str(ant_run), "--actor", "random", "--steps", "9", "--stills", "3", "--out", str(out)]) == 0
    assert "(random)" in capsys.readouterr().out
    frames = frames_of(out)
    assert len(frames) == 9
    poster = np.asarray(Image.open(out.with_suffix(".poster.png")))
    stills = np.asarray(Image.open(out.with_suffix(".stills.png")))
    height = 240 + watch.BANNER
    assert poster.shape == (height, 320, 3) and stills.shape == (height, 3 * 320 + 2 * 4, 3)
    # the random picker draws a member at each decision of the run's term (3): held for 3 steps, seeded by the run
    loaded, trace = watch.load_run(ant_run), watch.read_trace(ant_run)
    first = watch.replay(loaded, trace, 0, watch.actor_of("random", loaded, ["ppo", "trpo"]), 9)
    again = watch.replay(loaded, trace, 0, watch.actor_of("random", loaded, ["ppo", "trpo"]), 9)
    assert first.members == again.members and all(first.members[i] == first.members[i - i % 3] for i in range(9))
    assert watch.banner_texts(first, ["ppo", "trpo"], watch.actor_of("random", loaded, ["ppo", "trpo"]))[0].endswith(
        "k=3  (random)")


@pytest.mark.slow
def test_an_oracle_run_replays_its_record_and_names_the_conditions_member(tmp_path, capsys):
    """The oracle baseline on the switching ant writes trace.npz; watch replays the oracle folder bit for bit and
    each frame's banner names the member of the recorded condition."""
    from picker.baselines import cli as baselines_cli

    env_name = "AntSwitchingLame-v0"
    results = tmp_path / "results" / env_name
    scenario = write_scenario(results, env_name)
    folder = results / "baselines" / "similar" / "oracle" / "seed0"
    assert baselines_cli.main(["oracle", "--env", env_name, "--scenario", str(scenario), "--seed", "0",
                               "--final-episodes", "2", "--trace-episodes", "1", "--out", str(folder / "final.json")]) == 0
    final = json.loads((folder / "final.json").read_text())
    with np.load(folder / "trace.npz") as npz:
        assert sorted(set(npz["step_episode"].tolist())) == [0]
        at = npz["step_episode"] == 0
        counts = {str(n): int((npz["step_member"][at] == i).sum()) for i, n in enumerate(npz["members"])}
        assert counts == final["episode_selections"][0]
        assert (npz["step_member"][at] == npz["step_condition"][at]).all()  # members[i] in condition i
    out = tmp_path / "oracle.mp4"
    assert watch.main([str(folder), "--steps", "12", "--out", str(out)]) == 0  # the recorded oracle, checked
    assert "(oracle)" in capsys.readouterr().out and len(frames_of(out)) == 12
    loaded = watch.load_run(folder)
    recorded_actor = watch.actor_of("", loaded, ["ppo", "trpo"])
    replayed = watch.replay(loaded, watch.read_trace(folder), 0, recorded_actor, 12)
    texts = watch.banner_texts(replayed, ["ppo", "trpo"], recorded_actor)
    assert all(t.startswith(f"{['ppo', 'trpo'][c]}  step {i}  k=1  condition {c}") for i, (t, c) in
               enumerate(zip(texts, replayed.conditions)))
    assert watch.main([str(folder), "--actor", "picker", "--out", str(tmp_path / "x.mp4")]) == 2
    assert "accepted on this oracle run: oracle, random, member:ppo" in capsys.readouterr().err


@pytest.mark.parametrize("argv, message", [
    (["--episode", "2"], r"--episode 2: the trace holds episodes \[0, 1\]"),
    (["--actor", "member:sac"], r"--actor .member:sac.: accepted on this picker run: picker, random, member:ppo, member:trpo"),
    (["--actor", "oracle"], r"--actor .oracle.: accepted on this picker run: picker, random, member:ppo"),
    (["--steps", "0"], r"--steps 0, --fps 30 and --stills 6 must be >= 1"),
])
def test_bad_options_are_refused_naming_them(ant_run, tmp_path, capsys, argv, message):
    assert watch.main([str(ant_run), *argv, "--out", str(tmp_path / "x.mp4")]) == 2
    import re

    assert re.search(message, capsys.readouterr().err)
    assert not (tmp_path / "x.mp4").exists()


def test_a_run_without_a_trace_says_how_to_get_one(tmp_path, capsys):
    assert watch.main([str(tmp_path)]) == 2
    assert "no final.json" in capsys.readouterr().err
