"""A job's own CPU record: one line its command ends its log with, and its reader.

Snakemake's benchmarks sample a job's CPU every 0.5 s for its first 15 s and then every 30 s
(``snakemake/benchmark.py``), so they miss up to 30 s of each job's CPU. Under ``PICKER_CPU_RECORD=1``
(:func:`picker.workflow.record_job_cpu`, called by workflow/rules/common.smk for every job) ``python -m picker``
ends by printing :func:`cpu_line` to stderr, which the rules send to the job's log; the run's accounting
(picker/runaccount.py) and the report's time per stage (picker/report/provenance.py) read it back with
:func:`last_cpu_record`.
"""

from __future__ import annotations

import re
import resource
import time

#: set to 1, a command ends by printing its :func:`cpu_line`
CPU_RECORD_VARIABLE = "PICKER_CPU_RECORD"
#: how the line starts; the rest is ``key=value`` pairs
CPU_LINE_PREFIX = "picker cpu:"
CPU_LINE = re.compile(rf"^{re.escape(CPU_LINE_PREFIX)} (.*)$")


def cpu_seconds() -> tuple[float, float]:
    """(user, system) CPU-seconds of this process and its waited-for children (latexmk, ffmpeg, ...)."""
    own, children = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + children.ru_utime, own.ru_stime + children.ru_stime


def cpu_line(command: str, started: float, startup: tuple[float, float]) -> str:
    """One line: the command, its CPU (user, system), its wall seconds since ``started`` (perf_counter), and the CPU
    it had spent before the command's own code ran (``startup``: the interpreter, the imports, the class's routing)."""
    user, system = cpu_seconds()
    return (f"{CPU_LINE_PREFIX} command={command} user_s={user:.3f} system_s={system:.3f} "
            f"wall_s={time.perf_counter() - started:.3f} startup_user_s={startup[0]:.3f} "
            f"startup_system_s={startup[1]:.3f}")


def parse_cpu_line(line: str) -> dict[str, str] | None:
    """The ``key=value`` fields of a :func:`cpu_line`, or None for any other line."""
    match = CPU_LINE.match(line)
    if match is None:
        return None
    return dict(pair.split("=", 1) for pair in match.group(1).split() if "=" in pair)


def last_cpu_record(text: str) -> tuple[float, float] | None:
    """(own CPU-seconds, start-up CPU-seconds) of the last :func:`cpu_line` in a log's ``text``: user + system of
    the whole command, and of what ran before its code; None for a log without one (a log of an older run)."""
    records = [fields for line in text.splitlines() if (fields := parse_cpu_line(line)) is not None]
    if not records:
        return None
    fields = records[-1]
    try:
        return (float(fields["user_s"]) + float(fields["system_s"]),
                float(fields["startup_user_s"]) + float(fields["startup_system_s"]))
    except (KeyError, ValueError):  # a line cut short (a job killed while writing it) counts as none
        return None
