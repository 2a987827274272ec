"""``python -m picker verify`` (picker/verify/cli.py): what it reruns, what it refuses before any compute, and how it
reads a comparison ("bitwise equal" / "differs from step N"). The rerun itself runs in .ci/run on the smoke DAG."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import numpy as np
import pytest

from picker.verify import cli as verify
from picker.config import cli as config_cli

ROOT = Path(__file__).resolve().parents[1]
SUB = "results/Pendulum-v1/subpolicies/ppo-mlp/seed0"
PICK = "results/Pendulum-v1/pickers/differ/paper/k6/seed0"


def recorded_run(root: Path) -> Path:
    """A record of the smoke config: results/config.json, one sub-policy (two checkpoints), one picker."""
    (root / "results").mkdir(parents=True)
    assert config_cli.main([str(ROOT / "config" / "smoke.yaml"), "--out", str(root / "results" / "config.json")]) == 0
    sub = root / SUB
    (sub / "checkpoints").mkdir(parents=True)
    (sub / "summary.json").write_text(json.dumps({"seed": 0, "wall_s": 3.0, "final": {"mean": -900.5}}))
    np.savez(sub / "evaluations.npz", timesteps=np.array([512, 2048]), results=np.array([[-1200.0], [-900.5]]),
             ep_lengths=np.array([[200], [200]]))
    for step in (512, 2048):
        (sub / "checkpoints" / f"step{step:08d}.zip").write_bytes(f"weights at {step}".encode())
    pick = root / PICK
    pick.mkdir(parents=True)
    (pick / "final.json").write_text(json.dumps({"mean": -800.0, "returns": [-800.0]}))
    (pick / "qnet.pt").write_bytes(b"q-net")
    return root


def test_the_record_is_found_from_a_root_its_results_or_its_report(tmp_path):
    root = recorded_run(tmp_path / "run")
    (root / "results" / "report").mkdir()
    for given in (root, root / "results", root / "results" / "report"):
        assert verify.project_root(given) == given if given == root else verify.project_root(given).resolve() == root.resolve()
    with pytest.raises(verify.VerifyError, match=r"elsewhere: no results/config\.json found there; give a project root"):
        verify.project_root(tmp_path / "elsewhere")
    with pytest.raises(verify.VerifyError, match="no results/config.json"):
        verify.project_root(root / "results" / "Pendulum-v1")  # inside results/, but not results/ itself


def test_the_default_sample_is_the_cheapest_subpolicy_and_picker_of_the_config(tmp_path):
    root = recorded_run(tmp_path / "run")
    raw, config, _ = verify.recorded_config(root)
    sub, pick = verify.default_jobs(config)
    # the smoke config: ppo, trpo, sac x mlp, leaky; TRPO is the cheapest by picker/resources.py's model
    assert sub == "results/Pendulum-v1/subpolicies/trpo-mlp/seed0"
    assert pick.startswith("results/Pendulum-v1/pickers/similar/paper/k") and pick.endswith("/seed0")
    assert pick == "results/Pendulum-v1/pickers/similar/paper/k6/seed0"  # k=6 costs less than k=1 (fewer decisions)


def test_a_named_job_must_be_of_its_kind_and_in_the_record(tmp_path):
    root = recorded_run(tmp_path / "run")
    _, config, _ = verify.recorded_config(root)
    jobs = verify.plan(root, config, SUB, PICK)
    assert [(j.kind, j.folder, j.rule) for j in jobs] == [("subpolicy", SUB, "subpolicies"), ("picker", PICK, "pickers")]
    assert jobs[0].upstream == ["results/config.json"]
    # the picker's scratch tree gets the recorded scenario and every recorded sub-policy, so that nothing upstream reruns
    assert "results/Pendulum-v1/scenarios/differ.json" in jobs[1].upstream and SUB in jobs[1].upstream
    with pytest.raises(verify.VerifyError, match=r"--picker 'results/Pendulum-v1/subpolicies/ppo-mlp/seed0': a subpolicy "
                                                 r"folder; expected results/\{env\}/pickers/"):
        verify.plan(root, config, "", SUB)
    with pytest.raises(verify.VerifyError, match=r"seed1/summary\.json is not in the record"):
        verify.plan(root, config, SUB.replace("seed0", "seed1"), "")
    with pytest.raises(verify.VerifyError, match="nothing to rerun"):
        verify.plan(root, config, "", "")


def test_bad_input_is_refused_before_any_rerun(tmp_path, capsys):
    assert verify.main([str(tmp_path / "nowhere")]) == 2
    assert "nowhere: no results/config.json" in capsys.readouterr().err
    root = recorded_run(tmp_path / "run")
    assert verify.main([str(root), "--subpolicy", "", "--picker", "results/Pendulum-v1/pickers/differ/paper/k6"]) == 2
    assert "not a results folder" in capsys.readouterr().err
    assert not (tmp_path / "run" / "results" / "Pendulum-v1" / "pickers" / "differ" / "paper" / "k1").exists()


def rerun_of(root: Path, dest: Path) -> Path:
    shutil.copytree(root, dest)
    return dest


def test_equal_outputs_read_bitwise_equal_whatever_the_wall_time(tmp_path):
    root = recorded_run(tmp_path / "run")
    rerun = rerun_of(root, tmp_path / "rerun")
    (rerun / SUB / "summary.json").write_text(json.dumps({"seed": 0, "wall_s": 99.0, "final": {"mean": -900.5}}))
    answer = verify.compare_job(root, rerun, "subpolicy", SUB)
    assert answer.equal and answer.verdict == "bitwise equal (4 files)"


def test_a_changed_curve_point_reads_differs_from_its_step(tmp_path):
    root = recorded_run(tmp_path / "run")
    rerun = rerun_of(root, tmp_path / "rerun")
    np.savez(rerun / SUB / "evaluations.npz", timesteps=np.array([512, 2048]), results=np.array([[-1200.0], [-900.25]]),
             ep_lengths=np.array([[200], [200]]))
    (rerun / SUB / "checkpoints" / "step00002048.zip").write_bytes(b"other weights")
    answer = verify.compare_job(root, rerun, "subpolicy", SUB)
    assert not answer.equal and answer.first_step == 2048
    assert answer.verdict == "differs from step 2048 (2 of 4 files)"
    assert set(answer.differences) == {"evaluations.npz", "checkpoints/step00002048.zip"}


def test_model_bytes_alone_are_named_as_such(tmp_path):
    root = recorded_run(tmp_path / "run")
    rerun = rerun_of(root, tmp_path / "rerun")
    (rerun / SUB / "checkpoints" / "step00000512.zip").write_bytes(b"same weights, other archive")
    assert verify.compare_job(root, rerun, "subpolicy", SUB).verdict == (
        "differs in its model files' bytes only, from step 512 (every evaluation table is equal) (1 of 4 files)")
    (rerun / PICK / "final.json").write_text(json.dumps({"mean": -800.0, "returns": [-801.0]}))
    (rerun / PICK / "qnet.pt").unlink()
    answer = verify.compare_job(root, rerun, "picker", PICK)
    assert answer.missing == ["qnet.pt"] and answer.verdict == "differs: the rerun lacks qnet.pt"
    (rerun / PICK / "qnet.pt").write_bytes(b"q-net")
    assert verify.compare_job(root, rerun, "picker", PICK).verdict == "differs at the final evaluation (1 of 2 files)"


# ---- --digest: one sha256 for a run's results, and the golden check CI runs (picker/verify/digest.py) ----
from picker.verify import digest as digest_mod  # noqa: E402


def _digest_lines(capsys) -> list[str]:
    """The digest's own lines (``<sha256>  <path>`` and ``digest ...``) of what was printed since the last call."""
    return [line for line in capsys.readouterr().out.splitlines()
            if line.startswith("digest ") or (len(line) > 66 and line[64:66] == "  ")]


def test_the_digest_ignores_wall_times_and_where_the_run_lives_and_follows_every_result(tmp_path, capsys):
    first, second = recorded_run(tmp_path / "a"), recorded_run(tmp_path / "b")
    summary = second / SUB / "summary.json"
    summary.write_text(json.dumps({"seed": 0, "wall_s": 99.0, "final": {"mean": -900.5}}))  # another wall time
    assert verify.main([str(first), "--digest"]) == 0
    lines = _digest_lines(capsys)
    assert verify.main([str(second / "results"), "--digest"]) == 0  # from results/ too
    assert _digest_lines(capsys) == lines
    assert lines[-1].startswith("digest ") and lines[-1].endswith("(6 files)")  # config.json is not in it
    assert not any("config.json" in line for line in lines)
    summary.write_text(json.dumps({"seed": 0, "wall_s": 99.0, "final": {"mean": -900.50000000001}}))
    assert verify.main([str(second), "--digest"]) == 0
    assert _digest_lines(capsys)[-1] != lines[-1]


def test_an_altered_checkpoint_fails_the_golden_check_and_is_named_with_the_machine(tmp_path, capsys):
    root = recorded_run(tmp_path / "run")
    golden = tmp_path / "golden.txt"
    assert verify.main([str(root), "--digest"]) == 0
    golden.write_text("# a comment line\n" + "\n".join(_digest_lines(capsys)) + "\n")
    assert verify.main([str(root), "--digest", "--against", str(golden)]) == 0
    assert "the digest equals" in capsys.readouterr().out
    captured = tmp_path / "captured.txt"  # the command's whole output, its own verify: notes included
    assert verify.main([str(root), "--digest"]) == 0
    captured.write_text(capsys.readouterr().out)
    assert "verify: results/config.json's sha256" in captured.read_text()
    assert verify.main([str(root), "--digest", "--against", str(captured)]) == 0
    assert "the digest equals" in capsys.readouterr().out
    checkpoint = root / SUB / "checkpoints" / "step00000512.zip"
    checkpoint.write_bytes(checkpoint.read_bytes() + b"altered")
    assert verify.main([str(root), "--digest", "--against", str(golden)]) == 1
    out = capsys.readouterr().out
    assert f"DIFFERS from {golden}: 1 file(s); the first: {SUB}/checkpoints/step00000512.zip: sha256" in out
    assert "verify: ran on CPU " in out and "torch 2." in out and "numpy 2." in out
    (root / PICK / "qnet.pt").unlink()
    assert verify.main([str(root), "--digest", "--against", str(golden)]) == 1
    assert f"{PICK}/qnet.pt: in the golden file, not in this run" in capsys.readouterr().out


def test_the_digest_refuses_a_bad_golden_file_or_a_root_without_results(tmp_path, capsys):
    root = recorded_run(tmp_path / "run")
    bad = tmp_path / "bad.txt"
    bad.write_text("not a digest line\n")
    assert verify.main([str(root), "--digest", "--against", str(bad)]) == 2
    assert f"--against {bad}, line 1: 'not a digest line' is not '<sha256>  <path>'" in capsys.readouterr().err
    assert verify.main([str(root), "--digest", "--against", str(tmp_path / "absent.txt")]) == 2
    assert "absent.txt: cannot be read" in capsys.readouterr().err
    assert verify.main([str(tmp_path / "elsewhere"), "--digest"]) == 2
    assert "elsewhere: no results/ folder there" in capsys.readouterr().err
    assert verify.main([str(root), "--against", str(bad)]) == 2
    assert "--under and --against go with --digest" in capsys.readouterr().err


def test_a_digest_agrees_with_compare_runs(tmp_path):
    from picker.compare import compare_runs, run_digest

    first, second = recorded_run(tmp_path / "a"), recorded_run(tmp_path / "b")
    assert compare_runs(first, second, models=True).ok and run_digest(first)[0] == run_digest(second)[0]
    np.savez(second / SUB / "evaluations.npz", timesteps=np.array([512, 2048]), results=np.array([[-1200.0], [-900.25]]),
             ep_lengths=np.array([[200], [200]]))
    assert not compare_runs(first, second, models=True).ok and run_digest(first)[0] != run_digest(second)[0]
    assert digest_mod.compare(run_digest(first), *run_digest(second))[0].startswith(f"{SUB}/evaluations.npz: sha256")


def test_the_stage_of_each_kind_of_result_path():
    from picker import layout

    env = {"env": "Pendulum-v1"}
    paths = {
        layout.run_file("subpolicy", **env, algo="ppo", arch="mlp", seed=0): "sub-policies",
        f"{SUB}/checkpoints/step00000512.zip": "sub-policies",
        layout.SCENARIO_JSON.format(**env, scenario="differ"): "scenarios",
        f"{PICK}/qnet.pt": "pickers",
        layout.run_file("member", **env, scenario="differ", member=0, seed=0): "baselines",
        layout.run_file("random_actions", **env, seed=0): "baselines",
        layout.run_file("external", **env, name="zoo-sac"): "external",
        layout.AUDIT_WAVE_JSON.format(wave=1): "audit",
        layout.table_path("runs"): "stats",
        layout.STATS_JSON: "stats",
        layout.CONFIG_JSON: "other",
        layout.EXTERNAL_SOURCE_JSON.format(name="zoo-sac"): "other",
        layout.PICKER_VIDEO.format(**env, scenario="differ", variant="paper", term=6, seed=0): "other",
        "results/Pendulum-v1/pickers": "other",  # the folder itself, no file in it
        "elsewhere/Pendulum-v1/pickers/x.json": "other",  # not under results/
    }
    assert {path: layout.stage(path) for path in paths} == paths
    assert layout.stage(Path(f"{PICK}/final.json")) == "pickers"
    assert layout.STAGES == ("sub-policies", "scenarios", "pickers", "baselines", "external", "audit", "stats", "other")


def test_a_golden_check_counts_equal_differing_and_one_sided_files_per_stage(tmp_path, capsys):
    root = recorded_run(tmp_path / "run")  # 4 sub-policy files, 2 picker files
    stats = root / "results" / "stats"
    stats.mkdir()
    (stats / "runs.csv").write_text("env,final_mean\nPendulum-v1,-800.0\n")
    (stats / "curves.csv").write_text("env,mean\nPendulum-v1,-850.0\n")
    golden = tmp_path / "golden.txt"
    assert verify.main([str(root), "--digest"]) == 0
    golden.write_text("\n".join(_digest_lines(capsys)) + "\n")
    (stats / "runs.csv").write_text("env,final_mean\nPendulum-v1,-799.0\n")  # one stats file differs
    (root / PICK / "qnet.pt").unlink()  # one picker file only in the golden file
    baseline = root / "results/Pendulum-v1/baselines/differ/member-0/seed0"
    baseline.mkdir(parents=True)
    (baseline / "final.json").write_text(json.dumps({"mean": -700.0}))  # one baseline file only in this run
    assert verify.main([str(root), "--digest", "--against", str(golden)]) == 1
    out = capsys.readouterr().out.splitlines()
    start = out.index("verify: stage         equal  differ  only in run  only in golden")
    assert out[start:start + 5] == [  # no row for the stages neither side has a file of
        "verify: stage         equal  differ  only in run  only in golden",
        "verify: sub-policies      4       0            0               0",
        "verify: pickers           1       0            0               1",
        "verify: baselines         0       0            1               0",
        "verify: stats             1       1            0               0",
    ]
    # then the first-difference lines, as before
    assert out[start + 5].startswith(f"verify: the digest DIFFERS from {golden}: 3 file(s); the first: "
                                     "results/stats/runs.csv: sha256 ")
    assert out[start + 6:start + 8] == [f"verify:     {PICK}/qnet.pt: in the golden file, not in this run",
                                        "verify:     results/Pendulum-v1/baselines/differ/member-0/seed0/final.json: "
                                        "in this run, not in the golden file"]
    from picker.compare import run_digest

    assert digest_mod.stage_counts(digest_mod.parse_digest(golden)[1], run_digest(root)[1]) == {
        "sub-policies": (4, 0, 0, 0), "pickers": (1, 0, 0, 1), "baselines": (0, 0, 1, 0), "stats": (1, 1, 0, 0)}
