# Shared by every stage: the config read once into named values, wildcard constraints, and the
# Snakemake glue of every rule (picker/workflow.py). No rule lives here, and the rule files use only
# the names defined here: paths from picker/layout.py, per-job functions from STAGES.

import json
import os
import re
import sys
from pathlib import Path

from picker import layout, reproducibility
from picker.io import read_json
from picker.layout import (AUDIT_WAVE_JSON, CONFIG_JSON, EXTERNAL_DIR, EXTERNAL_SOURCE_JSON, MEMBER_DIR, ORACLE_DIR,
                           ORACLE_VIDEO, PICKER_DIR, PICKER_VIDEO, RANDOM_ACTIONS_DIR, RANDOM_PICKER_DIR, REPORT_DIR,
                           SCENARIO_JSON, STATS_DIR, STATS_JSON, SUBPOLICY_DIR, VIDEO_EXTRAS, bench_path, log_path)
from picker.workflow import Stages, record_job_cpu, stage_benchmarks


# Rules call `python -m picker ...`; put this interpreter first on PATH so that `python` is the
# one that runs Snakemake (a venv need not be activated), here and in cluster jobs.
os.environ["PATH"] = os.pathsep.join([str(Path(sys.executable).parent), os.environ.get("PATH", "")])

# Every job's command ends its log with its own CPU-seconds and start-up (picker/jobcpu.py), which
# tools/run_accounting.py reads: Snakemake's benchmarks sample a job's CPU too seldom to account for it.
record_job_cpu()

# Config `reproducibility` (picker/reproducibility.py): in portable mode every job runs with torch, MKL, numpy,
# OpenBLAS and oneDNN on their generic x86-64 paths and one thread. They must be in the environment before a
# job's python loads torch and numpy, so they are set here, once, and inherited by every job (a cluster job
# re-reads this file on its node and sets them there too).
reproducibility.pin_environment(CONFIG.reproducibility)

STAGES = Stages(CONFIG)  # CONFIG: the typed config the Snakefile loaded (picker/config.py)
EVAL = CONFIG.evaluation
THREADS = CONFIG.threads
# processes of the stats job's rliable bootstrap (its tables are the same for any number): 2, or 1 on a 1-CPU host,
# where a 2-CPU request could never be scheduled (e.g. the single-node test SLURM of tests/cluster/)
STATS_THREADS = min(2, os.cpu_count() or 1)
#: rule -> expected seconds of one job; tools/scale_estimate.py sums them
EXPECTED_SECONDS = STAGES.expected_seconds
#: the stats rule's tables: the across-task ones only when the claims run on >= 2 envs, the across-set ones only with
#: scenarios.per_seed (picker/layout.py)
STATS_TABLES = list(layout.stats_tables(len(CONFIG.task_envs), bool(CONFIG.member_sets)))


def _alternatives(values):
    return "|".join(re.escape(str(v)) for v in values) or "(?!)"


wildcard_constraints:
    **{name: _alternatives(values) for name, values in STAGES.wildcard_values().items()},


# ---- the sequential claims audit (audit.smk; picker/stats/audit.py): waves of picker seeds ----
def audit_record(wave):
    """results/audit/wave{wave}.json, once the checkpoint of that wave has run (Snakemake re-evaluates after it)."""
    return read_json(checkpoints.audit.get(wave=wave).output[0])  # a damaged record is named, not a traceback


def audit_later_files(wave=None):
    """Result files of waves 1..wave (default: every wave the audit ran); [] for a fixed design."""
    if not CONFIG.audit.sequential:
        return []
    files, w = [], 0
    while wave is None or w < wave:
        planned = audit_record(w)["next"]["files"]
        if not planned:
            break
        files += planned
        w += 1
    return files


def audit_inputs(wildcards):
    """The checkpoint of wave {wave}: every result of waves 0..wave."""
    first = [f for key, value in STAGES.stats_inputs().items() if key != "config" for f in value]
    return {"config_json": CONFIG_JSON, "files": first + audit_later_files(int(wildcards.wave))}


def stats_later_waves(wildcards):
    return audit_later_files()


def report_benchmarks(wildcards):
    """Benchmark files of every job the report's results came from, later waves included."""
    return stage_benchmarks(workflow.rules, STAGES.all_targets() + audit_later_files(), exclude=["all", "report"])


def report_logs(wildcards):
    """The log of each of those jobs (its last line is its own CPU: picker/jobcpu.py), beside its benchmark."""
    return [layout.benchmark_log(path) for path in report_benchmarks(wildcards)]
