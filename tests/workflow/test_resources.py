"""Every rule that runs a command declares what a cluster scheduler needs, and every job's values make sense.

A rule must declare ``threads:``, ``resources: runtime`` (minutes), ``mem_mb`` and
``cpus_per_task``, plus ``log:`` and ``benchmark:`` (house style), so the same DAG runs locally and
under ``--executor slurm`` without edits. The declarations are read from Snakemake's own parse of
the workflow (``rule.ruleinfo``: what the Snakefile wrote, before default resources are merged in);
the values from the jobs of the DAG Snakemake builds for the smoke, default and paper configs.

The parse runs in a subprocess (this file with ``--inspect``): Snakemake's API changes the working
directory and sets up global logging, which must not leak into the test process.
"""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap
from pathlib import Path
from typing import Any

import pytest

ROOT = Path(__file__).resolve().parents[2]
REQUIRED_RESOURCES = ("runtime", "mem_mb", "cpus_per_task")
CONFIGS = ("config/smoke.yaml", "config/config.yaml", "config/paper.yaml")


def inspect_workflow(snakefile: Path, configfile: Path | None) -> dict[str, Any]:
    """Parse ``snakefile`` (working directory: its folder), build the whole DAG, and describe it.

    Returns ``{"rules": {name: {runs, threads, resources, log, benchmark}}, "jobs": [{rule,
    wildcards, threads, resources, expected_s}]}``: ``threads`` of a rule is whether it declares ``threads:``,
    ``resources`` the names it declares; a job's ``resources`` are the evaluated values, ``expected_s``
    its expected seconds from the workflow's ``EXPECTED_SECONDS`` (None for a rule not in it).
    """
    from snakemake.api import SnakemakeApi
    from snakemake.settings.enums import Quietness
    from snakemake.settings.types import ConfigSettings, DAGSettings, OutputSettings, ResourceSettings

    configfiles = [configfile] if configfile else []
    with SnakemakeApi(OutputSettings(quiet={Quietness.ALL})) as api:
        workflow_api = api.workflow(
            resource_settings=ResourceSettings(),
            config_settings=ConfigSettings(configfiles=configfiles),
            snakefile=snakefile,
            workdir=snakefile.parent,
        )
        workflow_api.dag(DAGSettings(forceall=True))
        workflow = workflow_api._workflow
        rules = {}
        for rule in workflow.rules:
            info = rule.ruleinfo
            declared = sorted(info.resources[1]) if info.resources else []
            rules[rule.name] = {
                "runs": not rule.norun,
                "threads": info.threads is not None,
                "resources": declared,
                "log": bool(rule.log),
                "benchmark": rule.benchmark is not None,
            }
        workflow._prepare_dag(forceall=True, ignore_incomplete=True, lock_warn_only=True, nolock=True)
        workflow._build_dag()
        expected = workflow.globals.get("EXPECTED_SECONDS", {})
        jobs = []
        for job in workflow.dag.jobs:
            if job.rule.norun:
                continue
            resources = {name: job.resources.get(name) for name in REQUIRED_RESOURCES}
            seconds = expected[job.rule.name](job.wildcards) if job.rule.name in expected else None
            jobs.append({"rule": job.rule.name, "wildcards": dict(job.wildcards_dict),
                         "threads": job.threads, "resources": resources, "expected_s": seconds})
    return {"rules": rules, "jobs": jobs}


def missing_declarations(rules: dict[str, dict[str, Any]]) -> list[str]:
    """One line per rule that runs a command but omits threads, a required resource, log or benchmark."""
    problems = []
    for name, rule in sorted(rules.items()):
        if not rule["runs"]:
            continue
        missing = [] if rule["threads"] else ["threads"]
        missing += [r for r in REQUIRED_RESOURCES if r not in rule["resources"]]
        missing += [d for d in ("log", "benchmark") if not rule[d]]
        if missing:
            problems.append(f"rule {name}: declares no {', '.join(missing)}")
    return problems


def bad_job_values(jobs: list[dict[str, Any]]) -> list[str]:
    """One line per job whose runtime/mem_mb is not a positive integer or whose cpus_per_task != threads."""
    problems = []
    for job in jobs:
        where = f"job {job['rule']} {job['wildcards']}"
        res = job["resources"]
        for name in ("runtime", "mem_mb"):
            if not isinstance(res[name], int) or res[name] < 1:
                problems.append(f"{where}: {name} = {res[name]!r}, expected a positive integer")
        if res["cpus_per_task"] != job["threads"]:
            problems.append(f"{where}: cpus_per_task = {res['cpus_per_task']!r} but threads = {job['threads']}")
    return problems


def run_inspection(snakefile: Path, configfile: Path | None = None) -> dict[str, Any]:
    cmd = [sys.executable, __file__, "--inspect", str(snakefile)] + ([str(configfile)] if configfile else [])
    done = subprocess.run(cmd, capture_output=True, text=True, cwd=snakefile.parent)
    assert done.returncode == 0, f"parsing {snakefile} with {configfile} failed:\n{done.stderr[-3000:]}"
    return json.loads(done.stdout.strip().splitlines()[-1])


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
    assert {j["rule"] for j in timed} >= {"subpolicies", "pickers", "baselines_member", "baselines_random_picker"}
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


if __name__ == "__main__":
    if len(sys.argv) >= 3 and sys.argv[1] == "--inspect":
        result = inspect_workflow(Path(sys.argv[2]).resolve(), Path(sys.argv[3]).resolve() if len(sys.argv) > 3 else None)
        print(json.dumps(result))
        sys.exit(0)
    sys.exit(f"usage: {sys.argv[0]} --inspect SNAKEFILE [CONFIGFILE]")
