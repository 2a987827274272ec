"""The picker stage's rules in the smoke DAG (a dry run: seconds, nothing is trained)."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SNAKEMAKE = Path(sys.executable).parent / "snakemake"


def test_smoke_dag_has_every_picker_stage_job(tmp_path):
    (tmp_path / "report").symlink_to(ROOT / "report")  # the report rule's templates, relative to the workdir
    out = subprocess.run([str(SNAKEMAKE), "-s", str(ROOT / "Snakefile"), "-d", str(tmp_path), "--configfile",
                          str(ROOT / "config" / "smoke.yaml"), "-n", "--quiet", "rules"],
                         capture_output=True, text=True, cwd=ROOT, timeout=120)
    assert out.returncode == 0, out.stderr + out.stdout
    counts = dict(re.findall(r"^(\w+)\s+(\d+)$", out.stdout, re.M))
    # smoke: 2 scenarios x 3 members x 2 seeds; 2 scenarios x 2 variants x 2 terms x 2 seeds; ...
    assert counts["build_scenario"] == "2"
    assert counts["train_picker"] == "16"
    assert counts["evaluate_member"] == "12"
    assert counts["evaluate_random_picker"] == "8"
    assert counts["evaluate_random_actions"] == "2"
