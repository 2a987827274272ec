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
from picker.report.data import ReportError

#: Snakemake's benchmark columns the report reads: wall seconds and CPU seconds (user + system).
BENCHMARK_COLUMNS = ("s", "cpu_time")


@dataclass
class StageTime:
    """Time one rule spent over all its jobs: ``wall_s`` summed wall seconds, ``cpu_h`` summed CPU-hours."""

    rule: str
    jobs: int
    wall_s: float
    cpu_h: float
    max_rss_mb: float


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
    def total_cpu_h(self) -> float:
        return sum(s.cpu_h for s in self.stages)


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


def stage_times(benchmarks: list[Path]) -> list[StageTime]:
    """Sum Snakemake benchmark TSVs by rule. A file without ``s``/``cpu_time`` is an error naming it."""
    per_rule: dict[str, list[pd.DataFrame]] = {}
    for path in benchmarks:
        frame = pd.read_csv(path, sep="\t")
        missing = [c for c in BENCHMARK_COLUMNS if c not in frame.columns]
        if missing:
            raise ReportError(f"{path}: benchmark file lacks columns {missing}; Snakemake's benchmark format has "
                              f"s, h:m:s, max_rss, ..., cpu_time (found {list(frame.columns)})")
        per_rule.setdefault(rule_of(path), []).append(frame)
    out = []
    for rule, frames in sorted(per_rule.items()):
        frame = pd.concat(frames)
        cpu = pd.to_numeric(frame["cpu_time"], errors="coerce").fillna(0)
        rss = pd.to_numeric(frame.get("max_rss", pd.Series([0.0])), errors="coerce").fillna(0)
        out.append(StageTime(rule, len(frames), float(pd.to_numeric(frame["s"], errors="coerce").fillna(0).sum()),
                             float(cpu.sum()) / 3600.0, float(rss.max())))
    return out


def collect(config_json: str | Path, benchmarks: list[Path], inputs: list[Path], repo: str | Path = ".") -> Provenance:
    """Gather provenance; ``inputs`` are hashed (sha256) in the order given."""
    config_json = Path(config_json)
    if not config_json.exists():
        raise ReportError(f"{config_json} does not exist; it is written by the config rule "
                          f"(snakemake results/config.json)")
    resolved = read_json(config_json)
    for key in ("config", "sha256"):
        if key not in resolved:
            raise ReportError(f"{config_json}: missing key {key!r}; expected {{config, sha256, versions}}")
    commit, dirty = git_state(repo)
    hashed = [(str(p), sha256_file(p)) for p in [config_json, *inputs, *benchmarks]]
    return Provenance(config=resolved["config"], config_sha256=resolved["sha256"],
                      versions=dict(resolved.get("versions") or {}), git_commit=commit, git_dirty=dirty,
                      machine=machine_info(), stages=stage_times(benchmarks), inputs=hashed,
                      resolved=dict(resolved.get("resolved") or {}),
                      reproducibility=dict(resolved.get("reproducibility") or {}))
