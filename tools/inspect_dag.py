"""Snakemake's own view of the workflow: each rule's declarations and every job's resources and expected seconds.

    python tools/inspect_dag.py --inspect SNAKEFILE [CONFIGFILE]     # prints one JSON line

:func:`run_inspection` runs the parse in a subprocess (this file with ``--inspect``): Snakemake's API changes
the working directory and sets up global logging, which must not leak into the caller. The resource checks
(tests/workflow/test_resources.py) and the paper-scale estimate (tools/scale_estimate.py) read it.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path
from typing import Any

REQUIRED_RESOURCES = ("runtime", "mem_mb", "cpus_per_task")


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
            jobs.append({"rule": job.rule.name, "wildcards": dict(job.wildcards_dict), "outputs": len(job.output),
                         "log": [str(f) for f in job.log], "threads": job.threads, "resources": resources,
                         "expected_s": seconds})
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
    if done.returncode != 0:
        raise RuntimeError(f"parsing {snakefile} with {configfile} failed:\n{done.stderr[-3000:]}")
    return json.loads(done.stdout.strip().splitlines()[-1])


if __name__ == "__main__":
    if len(sys.argv) >= 3 and sys.argv[1] == "--inspect":
        result = inspect_workflow(Path(sys.argv[2]).resolve(), Path(sys.argv[3]).resolve() if len(sys.argv) > 3 else None)
        print(json.dumps(result))
        sys.exit(0)
    sys.exit(f"usage: {sys.argv[0]} --inspect SNAKEFILE [CONFIGFILE]")
