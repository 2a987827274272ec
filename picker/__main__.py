"""Command line: ``python -m picker <command> [options]``.

Every Snakemake rule calls one of these commands, so any step can be rerun by hand.
Each command lives in its stage's ``cli`` module (``picker/<stage>/cli.py``: an ``Args`` dataclass whose
fields are the options, picker/cli.py), imported only when called (start-up stays fast). No module imports a
command (pyproject.toml's import contracts): where the stage's run takes the same options, its ``Args`` is
defined beside the run (picker/pickers/train.py, picker/baselines/evaluate.py, picker/subpolicies/train.py)
and the command imports it from there.
"""

from __future__ import annotations

import importlib
import os
import sys
import time

from picker.jobcpu import CPU_RECORD_VARIABLE, cpu_line, cpu_seconds

#: command -> (module, one-line help). Each module defines ``main(argv: list[str]) -> int`` (and ``parser()``
#: except config, whose command still lives in picker/config.py).
COMMANDS: dict[str, tuple[str, str]] = {
    "config": ("picker.config.cli", "validate a config file and its env specs; write the resolved config"),
    "subpolicies": ("picker.subpolicies.cli", "train one sub-policy and evaluate its checkpoints"),
    "imports": ("picker.imports.cli", "fetch (url:/hub:) or convert and re-evaluate one external sub-policy"),
    "scenarios": ("picker.scenarios.cli", "choose a scenario's member sub-policies from trained checkpoints"),
    "pickers": ("picker.pickers.cli", "train and evaluate one picker"),
    "baselines": ("picker.baselines.cli", "evaluate a member alone, a uniform-random picker, random actions or the oracle"),
    "audit": ("picker.audit.cli", "the sequential claims audit's look after one wave of picker seeds"),
    "stats": ("picker.stats.cli", "compute the tidy statistics tables from evaluation outputs"),
    "report": ("picker.report.cli", "render the HTML and LaTeX report from the statistics tables"),
    "watch": ("picker.watch.cli", "replay a traced final episode of a picker (or a member alone) as an mp4"),
    "verify": ("picker.verify.cli", "rerun a sample of a recorded run's jobs and compare them bit for bit"),
}

#: the commands' names before each stage had one name everywhere (rule, .smk file, package, command)
RENAMED = {"check-config": "config", "train": "subpolicies", "fetch": "imports fetch", "import": "imports convert",
           "scenario": "scenarios", "pick": "pickers", "baseline": "baselines"}


def usage() -> str:
    lines = ["usage: python -m picker <command> [options]", "", "commands:"]
    lines += [f"  {name:<12} {help_}" for name, (_, help_) in COMMANDS.items()]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    started = time.perf_counter()
    argv = sys.argv[1:] if argv is None else argv
    if not argv or argv[0] in {"-h", "--help"}:
        print(usage())
        return 0
    name, rest = argv[0], argv[1:]
    if name in RENAMED:
        print(f"command {name!r} is now {RENAMED[name]!r} (python -m picker {RENAMED[name]} ...)", file=sys.stderr)
        return 2
    if name not in COMMANDS:
        print(f"unknown command {name!r}; known: {', '.join(COMMANDS)}\n\n{usage()}", file=sys.stderr)
        return 2
    from picker.io import CorruptFile
    from picker.reproducibility import activate

    # the avx2 class (picker/reproducibility.py): torch's products through numpy, before any model is built, on a
    # CPU that has the kernels the class pins (a cluster node without AVX2 stops here, before any compute)
    try:
        activate()
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    module = importlib.import_module(COMMANDS[name][0])
    startup = cpu_seconds()
    try:
        return int(module.main(rest) or 0)
    except CorruptFile as exc:  # a damaged intermediate file: one line naming it, not a traceback
        print(f"error: {exc}", file=sys.stderr)
        return 1
    finally:
        if os.environ.get(CPU_RECORD_VARIABLE) == "1":
            print(cpu_line(name, started, startup), file=sys.stderr)


if __name__ == "__main__":
    sys.exit(main())
