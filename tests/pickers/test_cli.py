"""The pick and baseline commands end to end on Pendulum-v1 with untrained members (seconds)."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from picker.baselines import cli as baselines
from picker.pickers import cli
from picker.pickers import train as run
from picker.scenarios import cli as scenario


@pytest.fixture
def scenario_json(tmp_path, pendulum_summaries):
    out = tmp_path / "scenarios" / "similar.json"
    assert scenario.main(["--name", "similar", "--rule", "similar", "--algos", "ppo", "trpo", "sac",
                          "--summaries", *map(str, pendulum_summaries), "--out", str(out)]) == 0
    return out


def _pick_args(scenario_json, out, term="6", seed="1"):
    return ["--env", "Pendulum-v1", "--scenario", str(scenario_json), "--term", term, "--seed", seed,
            "--budget", "smoke", "--timesteps", "400", "--eval-every", "200", "--eval-episodes", "1",
            "--final-episodes", "2", "--final-seed", "2000000", "--out", str(out)]


def test_pick_writes_every_output(tmp_path, scenario_json):
    out = tmp_path / "picker"
    assert cli.main(_pick_args(scenario_json, out)) == 0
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


def test_member_baseline_plays_the_pickers_final_episodes(tmp_path, scenario_json):
    out = tmp_path / "member.json"
    args = ["--env", "Pendulum-v1", "--scenario", str(scenario_json), "--seed", "1", "--final-episodes", "2",
            "--out", str(out)]
    assert baselines.main(["member", "--member", "trpo", *args]) == 0
    member = json.loads(out.read_text())
    assert member["eval_seed"] == 2_001_000 and member["episodes"] == 2
    # a random picker that always draws trpo... is the member itself: same episodes, same returns
    spec = run.load_spec("Pendulum-v1")
    _, members = run.load_members(scenario_json, spec)
    env = run.make_picker_env(spec, members, term=1)
    again = run.evaluate(env, lambda obs: 1, 2, 2_001_000)
    assert again.returns.tolist() == pytest.approx(member["returns"])

    rp = tmp_path / "random.json"
    assert baselines.main(["random-picker", "--term", "6", *args[:-1], str(rp)]) == 0
    random_picker = json.loads(rp.read_text())
    assert sum(random_picker["selections"].values()) == 400 and len(set(random_picker["selections"].values())) > 1


def test_random_actions_is_deterministic(tmp_path):
    outs = [tmp_path / f"r{i}.json" for i in range(2)]
    for out in outs:
        assert baselines.main(["random-actions", "--env", "Pendulum-v1", "--seed", "0", "--final-episodes", "2",
                               "--out", str(out)]) == 0
    a, b = (json.loads(o.read_text()) for o in outs)
    assert a["returns"] == b["returns"] and a["lengths"] == [200, 200] and "selections" not in a


def test_bad_inputs_fail_before_training(tmp_path, scenario_json, capsys):
    assert cli.main(_pick_args(scenario_json, tmp_path / "a", term="0")) == 1
    assert "picking term 0" in capsys.readouterr().err
    record = json.loads(scenario_json.read_text())
    record["members"][1]["checkpoint"] = str(tmp_path / "gone.zip")
    broken = tmp_path / "broken.json"
    broken.write_text(json.dumps(record))
    assert cli.main(_pick_args(broken, tmp_path / "b")) == 1
    err = capsys.readouterr().err
    assert "member 'trpo' names checkpoint" in err and "gone.zip" in err
    assert not (tmp_path / "b").exists()
    assert baselines.main(["member", "--member", "dqn", "--env", "Pendulum-v1", "--scenario", str(scenario_json),
                           "--seed", "0", "--out", str(tmp_path / "m.json")]) == 1
    assert "--member 'dqn' is not in scenario 'similar'" in capsys.readouterr().err
