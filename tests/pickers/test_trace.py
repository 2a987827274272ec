"""trace.npz (picker/pickers/train.py, learner.evaluate): the traced final episodes agree with final.json, a replay of
the recorded decisions reproduces them step for step, and recording them changes nothing the run computes."""

from __future__ import annotations

import json

import numpy as np
import pytest

from picker.pickers import cli
from picker.pickers import train as run
from picker.pickers.learner import TRACE_ARRAYS, evaluate, replay_env_warm_up


def pick(scenario_json, out, *extra: str, term: str = "6") -> tuple[dict, dict]:
    argv = ["--env", "Pendulum-v1", "--scenario", str(scenario_json), "--term", term, "--seed", "1", "--budget", "smoke",
            "--timesteps", "400", "--eval-every", "200", "--eval-episodes", "1", "--final-episodes", "3",
            "--final-seed", "2000000", "--out", str(out), *extra]
    assert cli.main(argv) == 0
    with np.load(out / "trace.npz", allow_pickle=False) as npz:
        trace = {name: npz[name] for name in npz.files}
    return json.loads((out / "final.json").read_text()), trace


@pytest.mark.parametrize("term", ["1", "6"])
def test_traced_steps_sum_to_the_final_evaluation(tmp_path, scenario_json, term):
    final, trace = pick(scenario_json, tmp_path / "p", "--trace-episodes", "2", term=term)
    names = trace["members"].tolist()
    assert set(TRACE_ARRAYS) <= set(trace) and int(trace["term"]) == int(term) and int(trace["eval_seed"]) == 2_001_000
    assert sorted(set(trace["step_episode"].tolist())) == [0, 1]  # 2 of the 3 final episodes
    for episode in (0, 1):
        at = trace["step_episode"] == episode
        members = trace["step_member"][at]
        counts = {name: int((members == i).sum()) for i, name in enumerate(names)}
        assert counts == final["episode_selections"][episode]
        assert at.sum() == final["lengths"][episode]
        assert trace["step_reward"][at].sum() == pytest.approx(final["returns"][episode], rel=1e-12)
        assert (trace["step_condition"][at] == -1).all()  # Pendulum reports no condition
        # decisions begin every `term` steps, at the recorded steps, with the member the Q-values rank first
        starts = np.flatnonzero(trace["step_decision"][at])
        assert starts.tolist() == list(range(0, int(at.sum()), int(term)))
        dec = trace["decision_episode"] == episode
        assert trace["decision_step"][dec].tolist() == starts.tolist()
        assert trace["decision_q"][dec].argmax(axis=1).tolist() == members[starts].tolist()
        assert all((members[s:s + int(term)] == members[s]).all() for s in starts)  # held for the term


def test_a_replay_of_the_recorded_decisions_equals_the_trace(tmp_path, scenario_json):
    final, trace = pick(scenario_json, tmp_path / "p", "--trace-episodes", "2")
    spec = run.load_spec("Pendulum-v1")
    _, members = run.load_members(scenario_json, spec)
    env = run.make_picker_env(spec, members, term=6)
    assert int(trace["env_reset_before"]) > 0  # the curve evaluations reset the eval env before the final one
    replay_env_warm_up(env, int(trace["env_reset_before"]), int(trace["eval_seed"]))
    recorded = iter(trace["step_member"][trace["step_decision"]].tolist())
    replay = evaluate(env, lambda obs: next(recorded), 2, int(trace["eval_seed"]), trace_episodes=2).trace
    for name in ("step_episode", "step_member", "step_reward", "step_condition", "step_decision", "decision_step"):
        assert np.array_equal(replay[name], trace[name]), name  # bit for bit, rewards included
    assert np.isnan(replay["decision_q"]).all()  # the replaying chooser has no Q-values
    # and a replay that departs once departs in the record: the comparison can fail
    altered = trace["step_member"][trace["step_decision"]].copy()
    altered[3] = (altered[3] + 1) % len(trace["members"])
    recorded = iter(altered.tolist())
    other = evaluate(env, lambda obs: next(recorded), 2, int(trace["eval_seed"]), trace_episodes=2).trace
    assert not np.array_equal(other["step_member"], trace["step_member"])


def test_tracing_changes_nothing_the_run_computes(tmp_path, scenario_json):
    untraced, empty = pick(scenario_json, tmp_path / "a", "--trace-episodes", "0")
    traced, _ = pick(scenario_json, tmp_path / "b", "--trace-episodes", "3")
    assert untraced == traced
    for name in ("selections.csv", "evaluations.csv", "qnet.pt"):
        assert (tmp_path / "a" / name).read_bytes() == (tmp_path / "b" / name).read_bytes(), name
    assert all(empty[name].shape[0] == 0 for name in TRACE_ARRAYS if name != "env_reset_before")
    assert empty["decision_q"].shape == (0, 3)


def test_a_negative_trace_count_is_refused_naming_it(tmp_path, scenario_json, capsys):
    argv = ["--env", "Pendulum-v1", "--scenario", str(scenario_json), "--term", "6", "--seed", "1", "--budget", "smoke",
            "--timesteps", "400", "--out", str(tmp_path / "p"), "--trace-episodes", "-1"]
    assert cli.main(argv) != 0
    assert "--trace-episodes -1 must be >= 0" in capsys.readouterr().err


def test_retrace_writes_a_run_made_without_traces_the_trace_it_would_have_recorded(tmp_path, scenario_json):
    from tools import retrace

    _, traced = pick(scenario_json, tmp_path / "traced", "--trace-episodes", "2")
    folder = tmp_path / "runs" / "pickers" / "similar" / "paper" / "k6" / "seed1"
    pick(scenario_json, folder, "--trace-episodes", "0")
    summary = json.loads((folder / "summary.json").read_text())
    (folder / "trace.npz").unlink()  # as a run made before traces: no file
    (tmp_path / "runs" / "scenarios").mkdir()
    (tmp_path / "runs" / "scenarios" / "similar.json").write_bytes(scenario_json.read_bytes())
    assert summary["scenario"] == "similar"
    assert "replay equals final.json (3 episodes); wrote trace.npz" in retrace.retrace(folder, 2)
    with np.load(folder / "trace.npz", allow_pickle=False) as npz:
        assert [name for name in traced if not np.array_equal(npz[name], traced[name])] == []
    assert "left as it is" in retrace.retrace(folder, 2)
    # a run that does not reproduce is refused and gets no trace
    (folder / "trace.npz").unlink()
    final = json.loads((folder / "final.json").read_text())
    final["returns"][1] += 1e-9
    (folder / "final.json").write_text(json.dumps(final))
    with pytest.raises(ValueError, match=r"differs from final.json \(episode 1"):
        retrace.retrace(folder, 2)
    assert not (folder / "trace.npz").exists()
