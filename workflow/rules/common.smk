# Shared by every stage: the config read once into named values, wildcard constraints, and the
# Snakemake glue of every rule (picker/workflow.py). No rule lives here, and the rule files use only
# the names defined here: paths from picker/layout.py, per-job functions from STAGES.

import json
import os
import re
import sys
from pathlib import Path

from picker import layout
from picker.layout import (CONFIG_JSON, EXTERNAL_DIR, EXTERNAL_SOURCE_JSON, MEMBER_DIR, ORACLE_DIR, PICKER_DIR,
                           RANDOM_ACTIONS_DIR, RANDOM_PICKER_DIR, REPORT_DIR, SCENARIO_JSON, STATS_DIR, STATS_JSON,
                           SUBPOLICY_DIR, TABLES, bench_path, log_path)
from picker.workflow import Stages, stage_benchmarks


# Rules call `python -m picker ...`; put this interpreter first on PATH so that `python` is the
# one that runs Snakemake (a venv need not be activated), here and in cluster jobs.
os.environ["PATH"] = os.pathsep.join([str(Path(sys.executable).parent), os.environ.get("PATH", "")])

STAGES = Stages(CONFIG)  # CONFIG: the typed config the Snakefile loaded (picker/config.py)
EVAL = CONFIG.evaluation
THREADS = CONFIG.threads
#: rule -> expected seconds of one job; tools/scale_estimate.py sums them
EXPECTED_SECONDS = STAGES.expected_seconds
STATS_TABLES = list(TABLES)


def _alternatives(values):
    return "|".join(re.escape(str(v)) for v in values) or "(?!)"


wildcard_constraints:
    **{name: _alternatives(values) for name, values in STAGES.wildcard_values().items()},
