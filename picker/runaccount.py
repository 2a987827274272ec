"""Where a finished run's wall time went: jobs' CPU against wall, what lies outside the jobs, idle cores, the
critical path. ``tools/run_accounting.py`` is its command line; the Snakefile's ``onsuccess`` handler prints
:func:`on_success`'s table when a run ends.

Read from a run's working directory:

- Snakemake's log (default the newest ``.snakemake/log/*.snakemake.log``): each job's rule, jobid, threads,
  inputs, outputs, benchmark, log, and the second it started and finished. A job's *busy core-seconds* are its
  wall seconds times its threads.
- each job's benchmark TSV: its ``cpu_time``. Snakemake samples it (every 0.5 s for the first 15 s, then every
  30 s: ``snakemake/benchmark.py``), so a job's last interval is missing, up to 30 s of CPU per long job.
- each job's log: its last ``picker cpu:`` line (picker/jobcpu.py), the command's own CPU and its start-up.
- optionally the output of ``/usr/bin/time -v snakemake ...``: the whole process tree's user + system CPU.
  Without it the CPU outside the jobs is not known and is not printed.

Rendered (:func:`render`): the run's wall time; per rule: jobs, wall, busy core-seconds, benchmarked CPU, own
CPU, start-up and own CPU per busy core-second; the core-seconds the run had (cores x wall), busy and idle; seconds
with 0, 1, 2, ... jobs' threads running; the critical path (the chain of dependent jobs that ends last, each job's
wait after its last input) and its length.
"""

from __future__ import annotations

import re
import sys
from collections import defaultdict
from dataclasses import dataclass, field
from datetime import datetime
from pathlib import Path
from typing import TextIO

from picker.jobcpu import last_cpu_record

STAMP = re.compile(r"^\[(\w{3} \w{3} +\d+ \d\d:\d\d:\d\d \d{4})\]$")
RULE = re.compile(r"^(?:local)?(?:rule|checkpoint) (\w+):$")
FINISHED = re.compile(r"^Finished jobid: (\d+)")
FIELD = re.compile(r"^\s+(input|output|jobid|threads|wildcards|benchmark|log): (.*)$")


@dataclass
class Job:
    """One job of the log: when it started and finished (seconds since the run's first event)."""

    jobid: int
    rule: str
    start: float
    finish: float | None = None
    threads: int = 1
    inputs: list[str] = field(default_factory=list)
    outputs: list[str] = field(default_factory=list)
    benchmark: str | None = None
    log: str | None = None
    cpu_s: float | None = None
    own_cpu_s: float | None = None
    startup_cpu_s: float | None = None

    @property
    def wall(self) -> float:
        return (self.finish or self.start) - self.start


def _time(text: str) -> datetime:
    return datetime.strptime(" ".join(text.split()), "%a %b %d %H:%M:%S %Y")


def parse_log(lines: list[str]) -> tuple[list[Job], float]:
    """Jobs of a Snakemake log (started and finished ones) and the seconds from the first to the last stamp."""
    jobs: dict[int, Job] = {}
    first = last = None
    stamp: datetime | None = None
    current: dict | None = None

    def close():
        if current is not None and "jobid" in current:
            jobs[current["jobid"]] = Job(current["jobid"], current["rule"], current["start"],
                                         threads=current.get("threads", 1), inputs=current.get("input", []),
                                         outputs=current.get("output", []), benchmark=current.get("benchmark"),
                                         log=current.get("log"))

    for line in lines:
        line = line.rstrip("\n")
        if match := STAMP.match(line):
            close()
            current = None
            stamp = _time(match.group(1))
            first = first or stamp
            last = stamp
            continue
        if stamp is None:
            continue
        seconds = (stamp - first).total_seconds()
        if match := RULE.match(line):
            close()
            current = {"rule": match.group(1), "start": seconds}
        elif match := FINISHED.match(line):
            close()
            current = None
            job = jobs.get(int(match.group(1)))
            if job is not None:
                job.finish = seconds
        elif current is not None and (match := FIELD.match(line)):
            key, value = match.groups()
            if key in ("input", "output"):
                current[key] = [part.strip() for part in value.split(",") if part.strip()]
            elif key in ("jobid", "threads"):
                current[key] = int(value)
            elif key in ("benchmark", "log"):
                current[key] = value.split(",")[0].strip()
    close()
    span = (last - first).total_seconds() if first else 0.0
    return sorted(jobs.values(), key=lambda job: (job.start, job.jobid)), span


def read_benchmarks(jobs: list[Job], root: Path) -> None:
    """Each job's ``cpu_time`` from its benchmark file (None when it has none)."""
    for job in jobs:
        if job.benchmark and (root / job.benchmark).exists():
            rows = (root / job.benchmark).read_text().splitlines()
            header, values = rows[0].split("\t"), rows[-1].split("\t")
            try:
                job.cpu_s = float(values[header.index("cpu_time")])
            except (ValueError, IndexError):
                job.cpu_s = None


def read_cpu_lines(jobs: list[Job], root: Path) -> None:
    """Each job's own CPU and start-up from the last ``picker cpu:`` line of its log (None without one)."""
    for job in jobs:
        if not job.log or not (root / job.log).is_file():
            continue
        record = last_cpu_record((root / job.log).read_text(errors="replace"))
        if record is not None:
            job.own_cpu_s, job.startup_cpu_s = record


def read_time(path: Path) -> dict[str, float]:
    """User, system CPU and wall seconds from ``/usr/bin/time -v`` output; ValueError naming what it lacks."""
    out = {}
    for line in path.read_text().splitlines():
        line = line.strip()
        if line.startswith("User time (seconds):"):
            out["user_s"] = float(line.split(":")[1])
        elif line.startswith("System time (seconds):"):
            out["system_s"] = float(line.split(":")[1])
        elif line.startswith("Elapsed (wall clock) time"):
            parts = [float(p) for p in line.rsplit(" ", 1)[1].split(":")]
            out["wall_s"] = sum(p * 60 ** i for i, p in enumerate(reversed(parts)))
    missing = {"user_s", "system_s", "wall_s"} - set(out)
    if missing:
        raise ValueError(f"{path} lacks {sorted(missing)}; expected the output of /usr/bin/time -v")
    return out


def dependencies(jobs: list[Job]) -> dict[int, list[int]]:
    """jobid -> jobids whose outputs it reads (an input equal to an output, or inside an output directory)."""
    producer = {}
    for job in jobs:
        for out in job.outputs:
            producer[out.rstrip("/")] = job.jobid
    deps = {}
    for job in jobs:
        found = set()
        for path in job.inputs:
            path = path.rstrip("/")
            parts = path.split("/")
            for i in range(len(parts), 0, -1):
                owner = producer.get("/".join(parts[:i]))
                if owner is not None and owner != job.jobid:
                    found.add(owner)
                    break
        deps[job.jobid] = sorted(found)
    return deps


def critical_path(jobs: list[Job]) -> list[tuple[Job, float]]:
    """The chain of dependent jobs that finishes last, first job first, each with its wait after its inputs."""
    by_id = {job.jobid: job for job in jobs if job.finish is not None}
    deps = dependencies(list(by_id.values()))
    if not by_id:
        return []
    chain, job = [], max(by_id.values(), key=lambda j: j.finish)
    while job is not None:
        parents = [by_id[d] for d in deps.get(job.jobid, []) if d in by_id]
        parent = max(parents, key=lambda j: j.finish) if parents else None
        chain.append((job, job.start - (parent.finish if parent else 0.0)))
        job = parent
    return chain[::-1]


def concurrency(jobs: list[Job], span: float) -> dict[int, float]:
    """Seconds of the run during which n threads of jobs were running, for each n."""
    events = sorted([(job.start, job.threads) for job in jobs] +
                    [(job.finish if job.finish is not None else span, -job.threads) for job in jobs])
    seconds: dict[int, float] = defaultdict(float)
    running, previous = 0, 0.0
    for moment, delta in events:
        seconds[running] += moment - previous
        running, previous = running + delta, moment
    seconds[running] += max(0.0, span - previous)
    return {n: s for n, s in sorted(seconds.items()) if s > 0}


def account(root: Path, log: Path, cores: int, time_file: Path | None) -> dict:
    jobs, span = parse_log(log.read_text().splitlines())
    read_benchmarks(jobs, root)
    read_cpu_lines(jobs, root)
    running = [job for job in jobs if job.finish is None]
    for job in running:  # a log of a run that has not ended: count them up to its last stamp
        job.finish = span
    wall = span
    per_rule: dict[str, dict] = {}
    for job in jobs:
        row = per_rule.setdefault(job.rule, {"jobs": 0, "wall_s": 0.0, "busy_core_s": 0.0, "cpu_s": 0.0,
                                             "recorded": 0, "own_cpu_s": 0.0, "startup_cpu_s": 0.0})
        row["jobs"] += 1
        row["wall_s"] += job.wall
        row["busy_core_s"] += job.wall * job.threads
        row["cpu_s"] += job.cpu_s or 0.0
        if job.own_cpu_s is not None:
            row["recorded"] += 1
            row["own_cpu_s"] += job.own_cpu_s
            row["startup_cpu_s"] += job.startup_cpu_s
    busy = sum(row["busy_core_s"] for row in per_rule.values())
    job_cpu = sum(row["cpu_s"] for row in per_rule.values())
    own_cpu = sum(row["own_cpu_s"] for row in per_rule.values())
    recorded = sum(row["recorded"] for row in per_rule.values())
    result = {"log": str(log), "cores": cores, "wall_s": wall, "jobs": len(jobs), "unfinished": len(running),
              "per_rule": per_rule,
              "core_s": cores * wall, "busy_core_s": busy, "idle_core_s": cores * wall - busy,
              "benchmarked_cpu_s": job_cpu, "recorded_jobs": recorded, "own_cpu_s": own_cpu,
              "startup_cpu_s": sum(row["startup_cpu_s"] for row in per_rule.values()), "concurrency_s": concurrency(jobs, span),
              "critical_path": [{"rule": job.rule, "jobid": job.jobid, "wall_s": job.wall, "wait_s": wait,
                                 "outputs": job.outputs[:1]} for job, wait in critical_path(jobs)]}
    result["critical_path_s"] = sum(step["wall_s"] + step["wait_s"] for step in result["critical_path"])
    if time_file is not None:
        tree = read_time(time_file)
        result["time"] = tree
        result["outside_benchmarks_cpu_s"] = tree["user_s"] + tree["system_s"] - job_cpu
        if recorded:
            result["outside_jobs_cpu_s"] = tree["user_s"] + tree["system_s"] - own_cpu
    return result


def render(result: dict) -> str:
    wall = result["wall_s"]
    unfinished = f" ({result['unfinished']} not finished)" if result["unfinished"] else ""
    lines = [f"run: {result['jobs']} jobs{unfinished}, {wall:.0f} s wall ({wall / 60:.1f} min) on {result['cores']} cores "
             f"({result['log']})", "",
             f"{'rule':<26}{'jobs':>6}{'wall s':>10}{'busy core-s':>13}{'bench CPU-s':>13}{'own CPU-s':>11}"
             f"{'start-up':>10}{'own/busy':>10}"]
    for rule, row in sorted(result["per_rule"].items(), key=lambda kv: -kv[1]["busy_core_s"]):
        if row["recorded"]:
            own = row["own_cpu_s"]
            ratio = f"{own / row['busy_core_s']:.2f}" if row["busy_core_s"] else "-"
            own_text, startup = f"{own:.0f}", f"{row['startup_cpu_s']:.0f}"
        else:
            own_text = startup = ratio = "-"
        lines.append(f"{rule:<26}{row['jobs']:>6}{row['wall_s']:>10.0f}{row['busy_core_s']:>13.0f}"
                     f"{row['cpu_s']:>13.0f}{own_text:>11}{startup:>10}{ratio:>10}")
    lines += ["", f"core-seconds: {result['core_s']:.0f} = {result['busy_core_s']:.0f} busy in jobs "
              f"({result['busy_core_s'] / result['core_s']:.0%}) + {result['idle_core_s']:.0f} with no job "
              f"({result['idle_core_s'] / result['core_s']:.0%})",
              f"jobs' benchmarked CPU: {result['benchmarked_cpu_s']:.0f} s "
              f"({result['benchmarked_cpu_s'] / result['busy_core_s']:.0%} of their busy core-seconds)"]
    if result["recorded_jobs"]:
        lines.append(f"jobs' own CPU (their logs' 'picker cpu:' lines, {result['recorded_jobs']} of {result['jobs']} "
                     f"jobs): {result['own_cpu_s']:.0f} s, of which start-up (interpreter, imports) "
                     f"{result['startup_cpu_s']:.0f} s")
    if "time" in result:
        tree = result["time"]
        lines.append(f"process tree (/usr/bin/time): {tree['user_s']:.0f} s user + {tree['system_s']:.0f} s system; "
                     f"outside the jobs' benchmarks: {result['outside_benchmarks_cpu_s']:.0f} CPU-s"
                     + (f"; outside the jobs' own records (Snakemake, its shells, jobs without a record): "
                        f"{result['outside_jobs_cpu_s']:.0f} CPU-s" if "outside_jobs_cpu_s" in result else ""))
    lines.append("seconds with n job threads running: " +
                 ", ".join(f"{n}: {s:.0f}" for n, s in result["concurrency_s"].items()))
    work = sum(step["wall_s"] for step in result["critical_path"])
    lines += ["", f"critical path: {result['critical_path_s']:.0f} s ({result['critical_path_s'] / wall:.0%} of the "
              f"wall): {work:.0f} s in its jobs, {result['critical_path_s'] - work:.0f} s waiting (a job is ready once "
              f"its inputs are, or at the run's start)" if wall else "critical path: -"]
    for step in result["critical_path"]:
        where = step["outputs"][0] if step["outputs"] else ""
        lines.append(f"  {step['rule']:<24} {step['wall_s']:>7.0f} s, after {step['wait_s']:.0f} s ready  {where}")
    return "\n".join(lines)


def newest_log(root: Path) -> Path | None:
    """The newest Snakemake log under ``root/.snakemake/log`` (None without one)."""
    logs = sorted((root / ".snakemake" / "log").glob("*.snakemake.log"))
    return logs[-1] if logs else None


def no_jobs(result: dict) -> str | None:
    """Why ``result`` has no table to print (a log without jobs), or None."""
    if not result["jobs"] or not result["wall_s"]:
        return f"{result['log']} names no job that ran (a --quiet run logs none; run without --quiet)"
    return None


def on_success(log: list[str] | str | Path | None, cores: int | None = None, root: str | Path = ".",
               out: TextIO | None = None) -> bool:
    """Print the accounting of the run that just ended, from ``log`` (what Snakemake passes its ``onsuccess``
    handler: a list of its log files; the first is read). ``cores`` None (a cluster run, no ``--cores``): the most
    job threads that ran at once. Never raises: a failure is one line naming it and how to rerun by hand, and the
    run stays successful. True when the table was printed."""
    out = out or sys.stdout
    try:
        if isinstance(log, (list, tuple)):
            log = log[0] if log else None
        if log is None:
            print("run accounting: Snakemake wrote no log for this run; nothing to account", file=out)
            return False
        root, log = Path(root), Path(log)
        result = account(root, log, cores or 1, None)
        if cores is None:  # no --cores: count the cores the jobs used at most
            result = account(root, log, max(result["concurrency_s"], default=1) or 1, None)
        reason = no_jobs(result)
        if reason:
            print(f"run accounting: {reason}", file=out)
            return False
        print(f"\nwhere this run's time went (picker/runaccount.py; run under /usr/bin/time -v, tools/run_accounting.py "
              f"--time adds the CPU outside the jobs):\n"
              f"{render(result)}", file=out)
        return True
    except Exception as exc:  # noqa: BLE001 - the run has succeeded; its accounting must not fail it
        print(f"run accounting failed ({type(exc).__name__}: {exc}); the run itself succeeded; "
              f"rerun by hand: python tools/run_accounting.py --log {log}", file=out)
        return False
