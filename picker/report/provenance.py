"""Where the report's numbers came from: config, code version, machine, time spent, input hashes."""

from __future__ import annotations

import os
import platform
import subprocess
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pandas as pd

from picker.config import Config
from picker.io import read_json, sha256_file
from picker.jobcpu import last_cpu_record
from picker.layout import benchmark_log
from picker.report.data import ReportError

#: Snakemake's benchmark columns the report reads: wall seconds and CPU seconds (user + system).
BENCHMARK_COLUMNS = ("s", "cpu_time")

#: the time-per-stage table's caption, in both templates: what each column is over, and why the benchmark's
#: cpu_time reads long jobs low (snakemake/benchmark.py, 9.27)
STAGES_CAPTION = (
    "Per rule, each column summed over the rule's jobs. Wall: the jobs' wall seconds (Snakemake's benchmark s). "
    "Own CPU: the jobs' own CPU-seconds (user + system, children they waited for included), from the "
    "'picker cpu:' line each job's command ends its log with; a job whose log has none (a log of an older run) "
    "counts its benchmark cpu_time instead, and the cell says for how many jobs. Start-up: the part of the own "
    "CPU spent before the command's code ran (the interpreter, the imports), over the jobs with that line. "
    "CPU per wall: own CPU over wall (1.00 is one core busy throughout; a multi-threaded job can exceed it). "
    "Benchmark cpu_time: Snakemake's own figure, beside it for comparison. It under-reads every job longer than "
    "15 s: Snakemake samples a job's CPU every 0.5 s for its first 15 s and every 30 s after, and cpu_time is the "
    "last sample, so the CPU spent after it (up to 30 s of it per job) is missing. Max RSS: the largest job's "
    "peak resident memory (benchmark)."
)


@dataclass
class StageTime:
    """Time one rule spent, each figure summed over its jobs.

    ``wall_s``: wall seconds (the benchmarks' ``s``). ``cpu_s``: the jobs' own CPU-seconds (user + system,
    children waited for included), from the ``picker cpu:`` line each job's command ends its log with
    (picker/jobcpu.py); for the ``from_benchmark`` jobs without one (logs of older runs) their benchmark's
    ``cpu_time`` stands in. ``startup_cpu_s``: of the jobs with a line, the CPU before the command's own code ran
    (interpreter, imports); None when no job has one. ``bench_cpu_s``: Snakemake's benchmark ``cpu_time``,
    sampled, so low for jobs longer than 15 s. ``max_rss_mb``: the largest job's peak memory."""

    rule: str
    jobs: int
    wall_s: float
    cpu_s: float
    startup_cpu_s: float | None
    bench_cpu_s: float
    max_rss_mb: float
    from_benchmark: int = 0

    @property
    def cpu_h(self) -> float:
        return self.cpu_s / 3600.0

    @property
    def cpu_per_wall(self) -> float | None:
        """CPU-seconds per wall second: 1.0 is one core busy all the while (above 1: more than one thread)."""
        return self.cpu_s / self.wall_s if self.wall_s > 0 else None


@dataclass
class Provenance:
    config: dict[str, Any]
    config_sha256: str
    versions: dict[str, str]
    git_commit: str
    git_dirty: bool | None
    machine: dict[str, str]
    stages: list[StageTime]
    inputs: list[tuple[str, str]] = field(default_factory=list)  # (path, sha256)
    #: what the run resolved from the config and env specs (config.json ``resolved``: budgets per env, ...)
    resolved: dict[str, Any] = field(default_factory=dict)
    #: config.json ``reproducibility``: the mode and settings the jobs ran with (picker/reproducibility.py)
    reproducibility: dict[str, Any] = field(default_factory=dict)

    @property
    def determinism(self) -> str:
        """The report's one line on reproducibility: mode and determinism class, e.g. ``portable: bitwise on
        any x86-64 CPU with these versions``; a results tree from before the mode existed says so."""
        if not self.reproducibility:
            return "not recorded (results made before the reproducibility mode): on this CPU only"
        line = f"{self.reproducibility['mode']}: {self.reproducibility['determinism']}"
        if self.reproducibility.get("not_pinned"):
            line += f" (not in effect: {', '.join(self.reproducibility['not_pinned'])})"
        elif self.reproducibility.get("checked_on"):  # a promise holds only as far as it was checked
            line += f"; checked on {'; '.join(self.reproducibility['checked_on'])}"
        return line

    @property
    def typed_config(self) -> Config:
        """The recorded config as the typed view, every default applied."""
        return Config.from_dict(self.config)

    @property
    def total_wall_s(self) -> float:
        return sum(s.wall_s for s in self.stages)

    @property
    def total_cpu_s(self) -> float:
        return sum(s.cpu_s for s in self.stages)

    @property
    def total_cpu_h(self) -> float:
        return self.total_cpu_s / 3600.0

    @property
    def total_startup_cpu_s(self) -> float | None:
        known = [s.startup_cpu_s for s in self.stages if s.startup_cpu_s is not None]
        return sum(known) if known else None

    @property
    def total_bench_cpu_s(self) -> float:
        return sum(s.bench_cpu_s for s in self.stages)

    @property
    def total_from_benchmark(self) -> int:
        return sum(s.from_benchmark for s in self.stages)

    @property
    def total_cpu_per_wall(self) -> float | None:
        return self.total_cpu_s / self.total_wall_s if self.total_wall_s > 0 else None


def git_state(cwd: str | Path = ".") -> tuple[str, bool | None]:
    """(commit, dirty) of the repository at ``cwd``; ("unknown", None) without git or outside a repository."""
    try:
        commit = subprocess.run(["git", "rev-parse", "HEAD"], cwd=cwd, capture_output=True, text=True, timeout=20)
        if commit.returncode != 0:
            return "unknown", None
        status = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=cwd,
                                capture_output=True, text=True, timeout=60)
        return commit.stdout.strip(), (bool(status.stdout.strip()) if status.returncode == 0 else None)
    except (OSError, subprocess.SubprocessError):
        return "unknown", None


def machine_info() -> dict[str, str]:
    """CPU model, core count and OS of the machine that rendered the report."""
    cpu = platform.processor() or "unknown"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    os_name = platform.platform()
    try:
        for line in Path("/etc/os-release").read_text().splitlines():
            if line.startswith("PRETTY_NAME="):
                os_name = f"{line.split('=', 1)[1].strip(chr(34))} ({platform.release()})"
    except OSError:
        pass
    return {"cpu": cpu, "cores": str(os.cpu_count() or "?"), "os": os_name, "python": platform.python_version()}


def rule_of(path: Path) -> str:
    """Rule name of a benchmark file: ``benchmarks/<rule>/...tsv`` -> rule; ``benchmarks/<rule>.tsv`` -> rule."""
    parts = path.parts
    if "benchmarks" in parts:
        i = len(parts) - 1 - parts[::-1].index("benchmarks")
        rest = parts[i + 1:]
        return rest[0] if len(rest) > 1 else Path(rest[0]).stem
    return path.parent.name


def job_log(benchmark: str | Path) -> str | None:
    """The normalised log path of a benchmark file's job (:func:`picker.layout.benchmark_log`); None for a file
    outside a benchmarks/ folder."""
    try:
        return os.path.normpath(benchmark_log(benchmark))
    except ValueError:
        return None


def stage_times(benchmarks: list[Path], logs: list[Path] = ()) -> list[StageTime]:
    """Sum Snakemake benchmark TSVs by rule, each job's own CPU beside them from its log (``logs``: the job of
    ``benchmarks/<x>.tsv`` logs to ``logs/<x>.log``, :func:`picker.layout.benchmark_log`). A benchmark file without
    ``s``/``cpu_time``, or a log that is no benchmarked job's, is an error naming it."""
    by_log = {os.path.normpath(p): Path(p) for p in logs}
    paired = {job_log(p) for p in benchmarks}
    unpaired = sorted(str(p) for key, p in by_log.items() if key not in paired)
    if unpaired:
        raise ReportError(f"--logs: {', '.join(unpaired[:3])} is no benchmarked job's log (the log of "
                          f"benchmarks/<x>.tsv is logs/<x>.log)")
    per_rule: dict[str, list[tuple[pd.DataFrame, tuple[float, float] | None]]] = {}
    for path in benchmarks:
        frame = pd.read_csv(path, sep="\t")
        missing = [c for c in BENCHMARK_COLUMNS if c not in frame.columns]
        if missing:
            raise ReportError(f"{path}: benchmark file lacks columns {missing}; Snakemake's benchmark format has "
                              f"s, h:m:s, max_rss, ..., cpu_time (found {list(frame.columns)})")
        log = by_log.get(job_log(path))
        record = last_cpu_record(log.read_text(errors="replace")) if log is not None else None
        per_rule.setdefault(rule_of(path), []).append((frame, record))
    out = []
    for rule, jobs in sorted(per_rule.items()):
        wall = cpu = bench = rss = 0.0
        startup: float | None = None
        fallback = 0
        for frame, record in jobs:
            job_bench = float(pd.to_numeric(frame["cpu_time"], errors="coerce").fillna(0).sum())
            wall += float(pd.to_numeric(frame["s"], errors="coerce").fillna(0).sum())
            bench += job_bench
            rss = max(rss, float(pd.to_numeric(frame.get("max_rss", pd.Series([0.0])), errors="coerce").fillna(0).max()))
            if record is None:
                cpu += job_bench
                fallback += 1
            else:
                cpu += record[0]
                startup = (startup or 0.0) + record[1]
        out.append(StageTime(rule, len(jobs), wall, cpu, startup, bench, rss, fallback))
    return out


def collect(config_json: str | Path, benchmarks: list[Path], inputs: list[Path], repo: str | Path = ".",
            logs: list[Path] = ()) -> Provenance:
    """Gather provenance; ``inputs`` are hashed (sha256) in the order given, then the benchmarks and ``logs`` (the
    jobs' logs, read for their own CPU: :func:`stage_times`)."""
    config_json = Path(config_json)
    if not config_json.exists():
        raise ReportError(f"{config_json} does not exist; it is written by the config rule "
                          f"(snakemake results/config.json)")
    resolved = read_json(config_json)
    for key in ("config", "sha256"):
        if key not in resolved:
            raise ReportError(f"{config_json}: missing key {key!r}; expected {{config, sha256, versions}}")
    commit, dirty = git_state(repo)
    hashed = [(str(p), sha256_file(p)) for p in [config_json, *inputs, *benchmarks, *logs]]
    return Provenance(config=resolved["config"], config_sha256=resolved["sha256"],
                      versions=dict(resolved.get("versions") or {}), git_commit=commit, git_dirty=dirty,
                      machine=machine_info(), stages=stage_times(benchmarks, logs), inputs=hashed,
                      resolved=dict(resolved.get("resolved") or {}),
                      reproducibility=dict(resolved.get("reproducibility") or {}))
