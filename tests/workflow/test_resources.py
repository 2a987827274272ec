"""Every rule that runs a command declares what a cluster scheduler needs, and every job's values make sense.

A rule must declare ``threads:``, ``resources: runtime`` (minutes), ``mem_mb`` and
``cpus_per_task``, plus ``log:`` and ``benchmark:`` (house style), so the same DAG runs locally and
under ``--executor slurm`` without edits. The declarations are read from Snakemake's own parse of
the workflow (``rule.ruleinfo``: what the Snakefile wrote, before default resources are merged in);
the values from the jobs of the DAG Snakemake builds for the smoke, default and paper configs.

The parse runs in a subprocess (tools/inspect_dag.py): Snakemake's API changes the working directory
and sets up global logging, which must not leak into the test process.
"""

from __future__ import annotations

import textwrap
from pathlib import Path

import pytest

from tools.inspect_dag import bad_job_values, missing_declarations, run_inspection

ROOT = Path(__file__).resolve().parents[2]
CONFIGS = ("config/smoke.yaml", "config/config.yaml", "config/paper.yaml")


@pytest.mark.parametrize("config", CONFIGS)
def test_every_rule_declares_cluster_resources(config: str) -> None:
    described = run_inspection(ROOT / "Snakefile", ROOT / config)
    running = [name for name, rule in described["rules"].items() if rule["runs"]]
    assert "subpolicies" in running, f"the workflow's rules: {sorted(described['rules'])}"
    assert missing_declarations(described["rules"]) == []
    assert described["jobs"], f"{config}: the DAG has no job that runs a command"
    assert bad_job_values(described["jobs"]) == []


def test_limits_come_from_the_expected_seconds() -> None:
    """Each rule that registers expected seconds gets its limit from them (one source for the estimate and sbatch)."""
    from picker.resources import runtime_minutes

    jobs = run_inspection(ROOT / "Snakefile", ROOT / "config/paper.yaml")["jobs"]
    timed = [j for j in jobs if j["expected_s"] is not None]
    assert {j["rule"] for j in timed} >= {"subpolicies", "pickers", "baselines_batch"}
    assert [j for j in timed if j["resources"]["runtime"] != runtime_minutes(j["expected_s"])] == []


def test_paper_scale_limits_cover_measured_throughput() -> None:
    """At paper scale a 1M-step SAC job must get hours, not the 5-minute floor (measured ~100 fps)."""
    described = run_inspection(ROOT / "Snakefile", ROOT / "config/paper.yaml")
    sac = [j for j in described["jobs"] if j["rule"] == "subpolicies" and j["wildcards"]["algo"] == "sac"]
    assert sac, "paper config has no SAC training job"
    # 1e6 steps / 100 fps = 167 min before margin and evaluation.
    assert all(j["resources"]["runtime"] >= 167 for j in sac), [j["resources"] for j in sac]


def test_checker_fails_on_a_rule_without_resources(tmp_path: Path) -> None:
    """The check can fail: a throwaway workflow whose second rule omits cpus_per_task and benchmark."""
    (tmp_path / "Snakefile").write_text(textwrap.dedent("""
        rule all:
            input: "b.txt"

        rule good:
            output: "a.txt"
            log: "logs/good.log"
            benchmark: "benchmarks/good.tsv"
            threads: 2
            resources:
                runtime=5,
                mem_mb=100,
                cpus_per_task=2,
            shell: "touch {output}"

        rule incomplete:
            input: "a.txt"
            output: "b.txt"
            log: "logs/incomplete.log"
            threads: 2
            resources:
                runtime=5,
                mem_mb=100,
            shell: "touch {output}"
    """))
    described = run_inspection(tmp_path / "Snakefile")
    assert missing_declarations(described["rules"]) == ["rule incomplete: declares no cpus_per_task, benchmark"]
    assert bad_job_values(described["jobs"]) == ["job incomplete {}: cpus_per_task = None but threads = 2"]
