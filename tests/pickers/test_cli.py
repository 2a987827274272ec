"""The pick and baseline commands end to end on Pendulum-v1 with untrained members (seconds)."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest
import torch

from picker.baselines import cli as baselines
from picker.pickers import cli
from picker.pickers import train as run


def _pick(argv: list[str]) -> int:
    """The pickers command (python -m picker pickers ...)."""
    return cli.main(argv)


def _baseline(argv: list[str]) -> int:
    """The baselines command (python -m picker baselines ...)."""
    return baselines.main(argv)


def _pick_args(scenario_json, out, term="6", seed="1"):
    return ["--env", "Pendulum-v1", "--scenario", str(scenario_json), "--term", term, "--seed", seed,
            "--budget", "smoke", "--timesteps", "400", "--eval-every", "200", "--eval-episodes", "1",
            "--final-episodes", "2", "--final-seed", "2000000", "--out", str(out)]


def test_pick_writes_every_output(tmp_path, scenario_json):
    out = tmp_path / "picker"
    assert _pick(_pick_args(scenario_json, out)) == 0
    final = json.loads((out / "final.json").read_text())
    assert final["episodes"] == 2 and final["eval_seed"] == 2_001_000
    assert final["lengths"] == [200, 200] and sum(final["selections"].values()) == 400
    assert final["mean"] == pytest.approx(np.mean(final["returns"]))
    with np.load(out / "evaluations.npz") as npz:
        assert npz["timesteps"].tolist() == [200, 400]  # 200-step episodes: 33 terms of 6, one of 2
        assert npz["results"].shape == (2, 1) and npz["decisions"].tolist() == [34, 68]
    curve = pd.read_csv(out / "evaluations.csv")
    assert list(curve.columns) == ["step", "eval_index", "episode", "return", "length"] and len(curve) == 2
    sel = pd.read_csv(out / "selections.csv")
    assert set(sel["phase"]) == {"train", "eval", "final"}
    assert sel[(sel.phase == "train") & (sel.step == 400)]["env_steps"].sum() == 400
    summary = json.loads((out / "summary.json").read_text())
    assert summary["term"] == 6 and summary["variant"] == {"update": "paper", "observe": "current"}
    assert (out / "qnet.pt").is_file()


def test_no_curve_skips_curve_evaluations_but_keeps_the_final_one(tmp_path, scenario_json):
    # a seed past picker.curve_seeds: the same training (same seed) and final evaluation, no curve points
    with_curve, without = tmp_path / "curve", tmp_path / "none"
    assert _pick(_pick_args(scenario_json, with_curve)) == 0
    assert _pick(_pick_args(scenario_json, without) + ["--no-curve"]) == 0
    with np.load(without / "evaluations.npz") as npz:
        assert npz["timesteps"].tolist() == [] and npz["results"].shape == (0, 1)
    assert len(pd.read_csv(without / "evaluations.csv")) == 0
    sel = pd.read_csv(without / "selections.csv")
    assert set(sel["phase"]) == {"train", "final"}
    assert sel[(sel.phase == "train") & (sel.step == 400)]["env_steps"].sum() == 400
    # curve evaluations use their own env and seeds: training and the final evaluation are unchanged by them
    a, b = (json.loads((d / "final.json").read_text()) for d in (with_curve, without))
    assert a["returns"] == b["returns"] and a["selections"] == b["selections"]
    assert json.loads((without / "summary.json").read_text())["curve"] is False


def test_member_baseline_plays_the_pickers_final_episodes(tmp_path, scenario_json):
    out = tmp_path / "member.json"
    args = ["--env", "Pendulum-v1", "--scenario", str(scenario_json), "--seed", "1", "--final-episodes", "2",
            "--out", str(out)]
    assert _baseline(["member", "--member", "trpo", *args]) == 0
    member = json.loads(out.read_text())
    assert member["eval_seed"] == 2_001_000 and member["episodes"] == 2
    # a random picker that always draws trpo... is the member itself: same episodes, same returns
    spec = run.load_spec("Pendulum-v1")
    _, members = run.load_members(scenario_json, spec)
    env = run.make_picker_env(spec, members, term=1)
    again = run.evaluate(env, lambda obs: 1, 2, 2_001_000)
    assert again.returns.tolist() == pytest.approx(member["returns"])

    rp = tmp_path / "random.json"
    assert _baseline(["random-picker", "--term", "6", *args[:-1], str(rp)]) == 0
    random_picker = json.loads(rp.read_text())
    assert sum(random_picker["selections"].values()) == 400 and len(set(random_picker["selections"].values())) > 1


def test_pick_seed_decides_the_run(tmp_path, scenario_json):
    """Same seed: the same run, byte for byte in its tables and its Q-net file (a sha256 can stand for it); another
    seed: another Q-net and other exploration."""
    runs = {}
    for name, seed in [("a", "1"), ("b", "1"), ("c", "2")]:
        assert _pick(_pick_args(scenario_json, tmp_path / name, seed=seed)) == 0
        runs[name] = tmp_path / name
    files = ("selections.csv", "evaluations.csv", "final.json", "qnet.pt")
    assert [f for f in files if (runs["a"] / f).read_bytes() != (runs["b"] / f).read_bytes()] == []
    qnets = {name: torch.load(folder / "qnet.pt") for name, folder in runs.items()}
    assert all(torch.equal(qnets["a"][k], qnets["b"][k]) for k in qnets["a"])
    assert any(not torch.equal(qnets["a"][k], qnets["c"][k]) for k in qnets["a"])  # Q-net init and updates
    train = {name: pd.read_csv(folder / "selections.csv").query("phase == 'train'") for name, folder in runs.items()}
    assert train["a"]["decisions"].tolist() != train["c"]["decisions"].tolist()  # exploration draws


def test_random_actions_seed_decides_the_episodes(tmp_path):
    """Same seed, same episodes; another seed, other episodes (resets and action draws both follow it)."""
    outs = {}
    for name, seed in [("a", "0"), ("b", "0"), ("c", "1")]:
        outs[name] = tmp_path / f"{name}.json"
        assert _baseline(["random-actions", "--env", "Pendulum-v1", "--seed", seed, "--final-episodes", "2",
                          "--out", str(outs[name])]) == 0
    a, b, c = (json.loads(o.read_text()) for o in outs.values())
    assert a["returns"] == b["returns"] and a["lengths"] == [200, 200] and "selections" not in a
    assert c["eval_seed"] == a["eval_seed"] + 1000
    assert c["returns"] != a["returns"]


def test_bad_inputs_fail_before_training(tmp_path, scenario_json, capsys):
    assert _pick(_pick_args(scenario_json, tmp_path / "a", term="0")) == 1
    assert "picking term 0" in capsys.readouterr().err
    record = json.loads(scenario_json.read_text())
    record["members"][1]["checkpoint"] = str(tmp_path / "gone.zip")
    broken = tmp_path / "broken.json"
    broken.write_text(json.dumps(record))
    assert _pick(_pick_args(broken, tmp_path / "b")) == 1
    err = capsys.readouterr().err
    assert "member 'trpo' names checkpoint" in err and "gone.zip" in err
    assert not (tmp_path / "b").exists()
    assert _baseline(["member", "--member", "dqn", "--env", "Pendulum-v1", "--scenario", str(scenario_json),
                      "--seed", "0", "--out", str(tmp_path / "m.json")]) == 1
    assert "--member 'dqn' is not in scenario 'similar'" in capsys.readouterr().err
