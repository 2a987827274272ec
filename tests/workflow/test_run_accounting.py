"""The run's accounting (picker/runaccount.py, with tools/run_accounting.py its command line and the Snakefile's
onsuccess handler its printer) on a hand-written Snakemake log: jobs, their dependencies, the critical path, the
seconds at each concurrency, the core-seconds with no job, and what lies outside the jobs' benchmarks."""

from pathlib import Path

from picker.jobcpu import parse_cpu_line
from picker import runaccount as run_accounting
from tools import run_accounting as run_accounting_cli

# config (0-3 s) alone; then train A (3-103 s) beside train B (3-53 s); then B's evaluation (60-80 s) beside A;
# then the report (110-120 s), which reads A and the evaluation
LOG = """\
Building DAG of jobs...
[Tue Dec 22 02:00:00 2026]
localrule config:
    output: results/config.json
    jobid: 1
    benchmark: benchmarks/config.tsv
[Tue Dec 22 02:00:03 2026]
Finished jobid: 1 (Rule: config)
[Tue Dec 22 02:00:03 2026]
localrule train:
    input: results/config.json
    output: results/a/summary.json, results/a/checkpoints
    log: logs/train/a.log
    jobid: 2
    benchmark: benchmarks/train/a.tsv
    wildcards: name=a
[Tue Dec 22 02:00:03 2026]
localrule train:
    input: results/config.json
    output: results/b/summary.json, results/b/checkpoints
    log: logs/train/b.log
    jobid: 3
    benchmark: benchmarks/train/b.tsv
[Tue Dec 22 02:00:53 2026]
Finished jobid: 3 (Rule: train)
[Tue Dec 22 02:01:00 2026]
rule evaluate:
    input: results/b/checkpoints/last.zip
    output: results/b/final.json
    jobid: 4
    threads: 1
[Tue Dec 22 02:01:20 2026]
Finished jobid: 4 (Rule: evaluate)
[Tue Dec 22 02:01:43 2026]
Finished jobid: 2 (Rule: train)
[Tue Dec 22 02:01:50 2026]
localrule report:
    input: results/a/summary.json, results/b/final.json
    output: results/report.html
    jobid: 5
    threads: 2
[Tue Dec 22 02:02:00 2026]
Finished jobid: 5 (Rule: report)
"""


def _write_run(root: Path) -> Path:
    log = root / ".snakemake" / "log" / "2026-12-22T020000.snakemake.log"
    log.parent.mkdir(parents=True)
    log.write_text(LOG)
    for name, cpu in (("config", 2.5), ("train/a", 90.0), ("train/b", 45.0)):
        bench = root / "benchmarks" / f"{name}.tsv"
        bench.parent.mkdir(parents=True, exist_ok=True)
        bench.write_text(f"s\th:m:s\tmax_rss\tcpu_time\n1.0\t0:00:01\t10\t{cpu}\n")
    # the jobs' own records (picker/__main__.py): a's CPU beyond its benchmark's last sample; b without a record
    (root / "logs" / "train").mkdir(parents=True)
    (root / "logs" / "train" / "a.log").write_text(
        "argv[0]=\ntraining\npicker cpu: command=subpolicies user_s=97.000 system_s=1.000 wall_s=100.000 "
        "startup_user_s=2.250 startup_system_s=0.250\n")
    (root / "logs" / "train" / "b.log").write_text("training\n")
    return log


def test_the_log_gives_jobs_dependencies_and_the_critical_path(tmp_path):
    log = _write_run(tmp_path)
    jobs, span = run_accounting.parse_log(log.read_text().splitlines())
    assert span == 120
    assert [(j.jobid, j.rule, j.start, j.finish, j.threads) for j in jobs] == [
        (1, "config", 0, 3, 1), (2, "train", 3, 103, 1), (3, "train", 3, 53, 1), (4, "evaluate", 60, 80, 1),
        (5, "report", 110, 120, 2)]
    # an input inside an output directory (b/checkpoints/last.zip) depends on the job that made the directory
    assert run_accounting.dependencies(jobs) == {1: [], 2: [1], 3: [1], 4: [3], 5: [2, 4]}
    chain = run_accounting.critical_path(jobs)
    assert [(job.jobid, wait) for job, wait in chain] == [(1, 0), (2, 0), (5, 7)]
    assert run_accounting.concurrency(jobs, span) == {0: 7, 1: 3 + 7 + 23, 2: 50 + 20 + 10}


def test_the_accounting_adds_up_to_the_cores_and_names_the_cpu_outside_the_benchmarks(tmp_path):
    log = _write_run(tmp_path)
    time_file = tmp_path / "time.txt"
    time_file.write_text("\tUser time (seconds): 180.00\n\tSystem time (seconds): 12.50\n"
                         "\tElapsed (wall clock) time (h:mm:ss or m:ss): 2:01.00\n")
    result = run_accounting.account(tmp_path, log, 2, time_file)
    busy = 3 + 100 + 50 + 20 + 2 * 10
    assert result["busy_core_s"] == busy and result["idle_core_s"] == 2 * 120 - busy
    assert result["benchmarked_cpu_s"] == 2.5 + 90 + 45  # evaluate and report have no benchmark file
    assert result["outside_benchmarks_cpu_s"] == 192.5 - 137.5
    assert (result["recorded_jobs"], result["own_cpu_s"], result["startup_cpu_s"]) == (1, 98.0, 2.5)
    assert result["per_rule"]["train"]["recorded"] == 1 and result["outside_jobs_cpu_s"] == 192.5 - 98.0
    assert result["critical_path_s"] == 120
    text = run_accounting.render(result)
    assert "outside the jobs' benchmarks: 55 CPU-s" in text
    assert "critical path: 120 s (100% of the wall): 113 s in its jobs, 7 s waiting" in text


def test_a_job_ends_its_log_with_its_own_cpu_when_the_workflow_asks(tmp_path):
    """picker/__main__.py prints the line picker/runaccount.py reads, only under PICKER_CPU_RECORD=1 (which
    workflow/rules/common.smk sets for every job)."""
    import os
    import subprocess
    import sys

    command = [sys.executable, "-m", "picker", "config", "config/smoke.yaml"]
    root = Path(__file__).resolve().parents[2]
    env = {k: v for k, v in os.environ.items() if k != "PICKER_CPU_RECORD"}
    quiet = subprocess.run(command, cwd=root, env=env, capture_output=True, text=True, check=True)
    assert "picker cpu:" not in quiet.stderr
    loud = subprocess.run(command, cwd=root, env={**env, "PICKER_CPU_RECORD": "1"}, capture_output=True, text=True,
                          check=True)
    line = loud.stderr.strip().splitlines()[-1]
    assert parse_cpu_line(line)["command"] == "config", line
    log = tmp_path / "job.log"
    log.write_text(loud.stdout + loud.stderr)
    job = run_accounting.Job(1, "config", 0.0, log="job.log")
    run_accounting.read_cpu_lines([job], tmp_path)
    assert 0 < job.startup_cpu_s <= job.own_cpu_s


def test_the_workflow_asks_for_the_line_by_the_name_the_command_reads(monkeypatch):
    from picker.jobcpu import CPU_RECORD_VARIABLE
    from picker.workflow import record_job_cpu

    monkeypatch.delenv(CPU_RECORD_VARIABLE, raising=False)
    record_job_cpu()
    import os

    assert os.environ[CPU_RECORD_VARIABLE] == "1"


def test_the_command_line_prints_the_table_and_names_what_it_cannot_read(tmp_path, capsys):
    log = _write_run(tmp_path)
    assert run_accounting_cli.main([str(tmp_path), "--json", str(tmp_path / "a.json")]) == 0  # the newest log
    out = capsys.readouterr().out
    assert out.startswith("run: 5 jobs, 120 s wall (2.0 min) on 2 cores") and str(log) in out
    assert (tmp_path / "a.json").exists()
    bad = tmp_path / "time.txt"
    bad.write_text("not the output of time -v\n")
    assert run_accounting_cli.main([str(tmp_path), "--time", str(bad)]) == 2
    assert "lacks ['system_s', 'user_s', 'wall_s']" in capsys.readouterr().err
    assert run_accounting_cli.main([str(tmp_path / "elsewhere")]) == 2
    assert "no Snakemake log under" in capsys.readouterr().err


def test_the_onsuccess_handler_prints_the_runs_table(tmp_path, capsys):
    """What the Snakefile's onsuccess handler calls with Snakemake's ``log`` (a list of its log files)."""
    import io

    log = _write_run(tmp_path)
    out = io.StringIO()
    assert run_accounting.on_success([str(log)], cores=2, root=tmp_path, out=out)
    text = out.getvalue()
    assert "run: 5 jobs, 120 s wall (2.0 min) on 2 cores" in text
    assert "critical path: 120 s" in text
    assert run_accounting.on_success([str(log)], cores=None, root=tmp_path, out=io.StringIO())  # a cluster run
    assert capsys.readouterr().out == ""  # all of it went to ``out``


def test_the_onsuccess_handler_never_raises(tmp_path):
    """A log it cannot read, a log without jobs, no log at all: one line each, and the run stays successful."""
    import io

    def one_line(*args, **kwargs) -> str:
        out = io.StringIO()
        assert run_accounting.on_success(*args, out=out, **kwargs) is False
        assert len(out.getvalue().strip().splitlines()) == 1, out.getvalue()
        return out.getvalue()

    assert "FileNotFoundError" in one_line([str(tmp_path / "gone.snakemake.log")], cores=2, root=tmp_path)
    assert "run itself succeeded" in one_line([str(tmp_path / "gone.snakemake.log")], cores=2, root=tmp_path)
    quiet = tmp_path / "quiet.snakemake.log"
    quiet.write_text("Building DAG of jobs...\n")
    assert "names no job that ran" in one_line([str(quiet)], cores=2, root=tmp_path)
    assert "wrote no log" in one_line([], cores=2, root=tmp_path)
    garbled = tmp_path / "garbled.snakemake.log"
    garbled.write_text("[Tue Dec 22 02:00:00 2026]\nrule x:\n    jobid: not-a-number\n")
    assert "run accounting failed (ValueError" in one_line([str(garbled)], cores=2, root=tmp_path)
