"""compare_results: equal tables pass, any changed result fails, wall times are ignored (only they)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np

from picker import compare as compare_results


def make_run(root: Path, wall_s: float = 1.0, ret: float = -150.25, stats_wall: str = "3.5") -> Path:
    """A tiny results tree: one sub-policy (summary, curve csv+npz), one stats table, one report file."""
    run = root / "results" / "Pendulum-v1" / "subpolicies" / "ppo-mlp" / "seed0"
    run.mkdir(parents=True)
    (run / "summary.json").write_text(json.dumps(
        {"seed": 0, "timesteps": 1024, "wall_s": wall_s, "train_fps": 1024 / wall_s, "final": {"mean": ret, "std": 0.0}}))
    (run / "evaluations.csv").write_text(f"step,eval_index,episode,return,length\n512,0,0,{ret},200\n")
    np.savez(run / "evaluations.npz", timesteps=np.array([512]), results=np.array([[ret]]), ep_lengths=np.array([[200]]))
    stats = root / "results" / "stats"
    stats.mkdir(parents=True)
    (stats / "runtime.csv").write_text(f"rule,jobs,wall_s\ntrain,1,{stats_wall}\n")
    report = root / "results" / "report"
    report.mkdir(parents=True)
    (report / "meta.json").write_text(json.dumps({"rendered": str(root)}))  # differs between runs; not compared
    return root


def test_identical_runs_pass_ignoring_wall_time(tmp_path: Path) -> None:
    first = make_run(tmp_path / "a", wall_s=1.0, stats_wall="3.5")
    second = make_run(tmp_path / "b", wall_s=2.0, stats_wall="7.25")
    result = compare_results.compare_runs(first, second)
    assert result.ok, result.differences
    assert result.compared == 4 and result.by_kind == {"csv": 2, "json": 1, "npz": 1}
    assert result.stats_tables == 1
    assert result.ignored_keys == ["train_fps", "wall_s"]


def test_a_changed_return_fails_in_every_format(tmp_path: Path) -> None:
    first = make_run(tmp_path / "a", ret=-150.25)
    second = make_run(tmp_path / "b", ret=-150.2500001)
    result = compare_results.compare_runs(first, second)
    assert not result.ok
    assert sorted(result.differences) == [
        "results/Pendulum-v1/subpolicies/ppo-mlp/seed0/evaluations.csv",
        "results/Pendulum-v1/subpolicies/ppo-mlp/seed0/evaluations.npz",
        "results/Pendulum-v1/subpolicies/ppo-mlp/seed0/summary.json",
    ]
    assert result.differences["results/Pendulum-v1/subpolicies/ppo-mlp/seed0/summary.json"] == \
        "/final/mean: -150.25 != -150.2500001"


def test_a_missing_file_fails(tmp_path: Path) -> None:
    first = make_run(tmp_path / "a")
    second = make_run(tmp_path / "b")
    (second / "results" / "stats" / "runtime.csv").unlink()
    result = compare_results.compare_runs(first, second)
    assert not result.ok and result.only_first == ["results/stats/runtime.csv"]


def test_cli_exit_codes(tmp_path: Path) -> None:
    first, second = make_run(tmp_path / "a"), make_run(tmp_path / "b", ret=0.0)
    assert compare_results.main([str(first), str(first), "--json", str(tmp_path / "c.json")]) == 0
    assert json.loads((tmp_path / "c.json").read_text())["ok"] is True
    assert compare_results.main([str(first), str(second)]) == 1
    assert compare_results.main([str(first), str(tmp_path / "nowhere")]) == 2


def test_own_root_paths_are_normalised_but_other_paths_are_not(tmp_path: Path) -> None:
    first, second = make_run(tmp_path / "a"), make_run(tmp_path / "b")
    for root in (first, second):
        (root / "results" / "config.json").write_text(json.dumps({"constraints": {"path": f"{root.resolve()}/c.txt"}}))
    assert compare_results.compare_runs(first, second).ok
    (second / "results" / "config.json").write_text(json.dumps({"constraints": {"path": "/elsewhere/c.txt"}}))
    assert not compare_results.compare_runs(first, second).ok


def test_model_files_are_compared_byte_for_byte_only_with_models(tmp_path: Path) -> None:
    first, second = make_run(tmp_path / "a"), make_run(tmp_path / "b")
    for root, payload in ((first, b"weights-1"), (second, b"weights-2")):
        (root / "results" / "Pendulum-v1" / "subpolicies" / "ppo-mlp" / "seed0" / "step00000512.zip").write_bytes(payload)
    assert compare_results.compare_runs(first, second).ok  # tables only: the default
    result = compare_results.compare_runs(first, second, models=True)
    assert not result.ok and result.by_kind.get("zip") == 1
    assert list(result.differences) == ["results/Pendulum-v1/subpolicies/ppo-mlp/seed0/step00000512.zip"]
    assert compare_results.main([str(first), str(second), "--models"]) == 1
    (second / "results" / "Pendulum-v1" / "subpolicies" / "ppo-mlp" / "seed0" / "step00000512.zip").write_bytes(b"weights-1")
    assert compare_results.compare_runs(first, second, models=True).ok


def test_the_script_is_the_modules_command_line(tmp_path: Path) -> None:
    first = make_run(tmp_path / "a")
    script = Path(__file__).with_name("compare_results.py")
    out = subprocess.run([sys.executable, str(script), str(first), str(first)], capture_output=True, text=True)
    assert out.returncode == 0 and "4/4 result files identical" in out.stdout, out.stdout + out.stderr
