"""A run that diverged (its failed.json) is left out of the DAG from then on, and its record reaches the stats."""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

from picker.stats import collect

ROOT = Path(__file__).resolve().parents[2]
SNAKEMAKE = Path(sys.executable).parent / "snakemake"
RECORD = {"run": "picker Pendulum-v1 differ k=6 smdp/current seed=1", "kind": "picker", "quantity": "the TD loss",
          "step": 1234, "value": "nan", "message": "picker Pendulum-v1 differ k=6 smdp/current seed=1: diverged: "
                                                   "the TD loss is nan at training env step 1234"}


def _dry_run(workdir: Path) -> str:
    out = subprocess.run([str(SNAKEMAKE), "-s", str(ROOT / "Snakefile"), "-d", str(workdir), "--configfile",
                          str(ROOT / "config" / "smoke.yaml"), "-n", "-p"], capture_output=True, text=True, cwd=ROOT,
                         timeout=120)
    assert out.returncode == 0, out.stdout + out.stderr
    return out.stdout


def test_failed_run_is_left_out_and_its_record_is_a_stats_input(tmp_path: Path) -> None:
    (tmp_path / "report").symlink_to(ROOT / "report")
    before = _dry_run(tmp_path)
    folder = tmp_path / "results" / "Pendulum-v1" / "pickers" / "differ" / "smdp" / "k6" / "seed1"
    folder.mkdir(parents=True)
    (folder / "failed.json").write_text(json.dumps(RECORD))
    after = _dry_run(tmp_path)
    count = lambda text: int(dict(re.findall(r"^(\w+)\s+(\d+)$", text, re.M))["pickers"])  # noqa: E731
    assert count(after) == count(before) - 1
    assert "pickers/differ/smdp/k6/seed1/final.json" in before
    assert "pickers/differ/smdp/k6/seed1/final.json" not in after
    stats_cmd = next(line for line in after.splitlines() if "python -m picker stats" in line)
    assert "pickers/differ/smdp/k6/seed1/failed.json" in stats_cmd


def test_stats_read_the_failure_record(tmp_path: Path) -> None:
    path = tmp_path / "Pendulum-v1" / "pickers" / "differ" / "smdp" / "k6" / "seed1" / "failed.json"
    path.parent.mkdir(parents=True)
    path.write_text(json.dumps(RECORD))
    c = collect.collect([path])
    assert c.failed == [{"env": "Pendulum-v1", "kind": "picker", "run": RECORD["run"], "quantity": "the TD loss",
                         "step": 1234, "value": "nan", "message": RECORD["message"], "path": str(path)}]
