"""What a config asks of a cluster: jobs per rule, their sbatch limits, CPU-hours and wall time on N nodes.

    .venv/bin/python tools/scale_estimate.py [--configfile config/paper.yaml] [--nodes 1 4 16] [--cores-per-node 32]

A tool, not part of the ``picker`` package or of the tests: it finds the repository root from its own
location (the Snakefile, and the DAG inspector in ``tools/inspect_dag.py``), so it runs
from any directory; ``--configfile`` is relative to the current one.

Reads the DAG Snakemake builds. A job's expected seconds are the ones its time limit is computed
from (the workflow's ``EXPECTED_SECONDS``: its budget at the throughput measured in
``picker/resources.py``, plus ``STARTUP_S`` of start-up); a rule that registers none (stats,
report, scenarios) is counted at its limit / margin, which overstates it. Estimates, not a measured
paper-scale run:

- CPU-hours = sum over jobs of expected seconds x threads;
- wall time on N nodes = sum over stages (in DAG order: sub-policies, scenarios, pickers and
  baselines, stats, report) of max(longest job of the stage, stage CPU-seconds / (N x cores));
  stages overlap a little in reality (baselines start as soon as their scenario exists).

``--calibrate DIR`` scales the model by a finished run instead: every job of that run's DAG
(``--calibrate-config``, the default config unless given) whose log in ``DIR/logs/`` ends with its own CPU line
(picker/jobcpu.py) gives measured CPU-seconds against the model's expected seconds, summed per rule (per
algorithm for sub-policies); each job of the estimated config then counts its expected seconds times its rule's
ratio (start-up included, as the measured figures include it). Rules the run did not have keep the model.
"""

from __future__ import annotations

import argparse
import sys
from collections import defaultdict
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]  # tools/ -> the repository root
sys.path.insert(0, str(ROOT))
from picker.jobcpu import last_cpu_record  # noqa: E402
from picker.resources import RUNTIME_MARGIN, STARTUP_S  # noqa: E402
from tools.inspect_dag import run_inspection  # noqa: E402

STAGES = [
    ("sub-policies", {"subpolicies", "imports_convert", "imports_fetch", "config"}),
    ("scenarios", {"scenarios"}),
    ("pickers + baselines", {"pickers", "baselines_batch", "baselines_member", "baselines_random_picker",
                             "baselines_random_actions", "baselines_oracle"}),
    ("stats", {"stats"}),
    ("report", {"report"}),
]


def stage_of(rule: str) -> str:
    """The stage of a rule; ``baselines_batch_2``, ... (scenarios with other member lists) are baselines too."""
    base = "baselines_batch" if rule.startswith("baselines_batch") else rule
    return next((name for name, rules in STAGES if base in rules), "other")


def calibration_key(job: dict) -> tuple[str, ...]:
    """What a measured ratio is shared by: the rule, and for sub-policies the algorithm (SAC's rate is not PPO's)."""
    rule = "baselines_batch" if job["rule"].startswith("baselines_batch") else job["rule"]
    return (rule, job["wildcards"]["algo"]) if rule == "subpolicies" else (rule,)


def calibrate(run_dir: Path, configfile: Path) -> dict[tuple[str, ...], tuple[int, float, float]]:
    """key -> (jobs, measured CPU-s, model seconds) over the jobs of ``configfile``'s DAG whose log in ``run_dir``
    ends with its own CPU line."""
    sums: dict[tuple[str, ...], list[float]] = defaultdict(lambda: [0, 0.0, 0.0])
    for job in run_inspection(ROOT / "Snakefile", configfile)["jobs"]:
        if job.get("expected_s") is None or not job.get("log"):
            continue
        log = run_dir / job["log"][0]
        record = last_cpu_record(log.read_text(errors="replace")) if log.is_file() else None
        if record is None:
            continue
        entry = sums[calibration_key(job)]
        entry[0] += 1
        entry[1] += record[0]
        entry[2] += job["expected_s"]
    return {key: (int(n), measured, model) for key, (n, measured, model) in sums.items()}


def job_seconds(job: dict, margin: float) -> float:
    """Expected seconds of one job: the model's times a run's ratio (``--calibrate``), else the model's plus
    start-up, else its limit / margin."""
    if job.get("calibrated_s") is not None:
        return job["calibrated_s"]
    if job.get("expected_s") is not None:
        return job["expected_s"] + STARTUP_S
    return job["resources"]["runtime"] * 60 / margin


#: the picker terms each claim's one-more-seed wave runs (C4, C5 by the default claim settings: synergy terms 3..9,
#: long terms above 10); C4 also runs the best member's baseline, C6/C8 every member's: counted as one baseline each
CLAIM_TERMS = {"C1": lambda t: True, "C2": lambda t: t == 1, "C3": lambda t: t == 6, "C4": lambda t: 3 <= t <= 9,
               "C5": lambda t: t > 10 or 3 <= t <= 9}
CLAIM_BASELINES = {"C4": 1}


def claim_seed_costs(jobs: list[dict], margin: float) -> list[tuple[str, str, str, float]]:
    """(claim, scenario, variant, CPU-seconds) of one more picker seed of each claim: its terms' picker jobs (the
    mean over the seeds planned, without curve evaluations an added seed does not run) and its baselines."""
    pickers: dict[tuple[str, str, int], list[float]] = defaultdict(list)
    baselines: dict[str, list[float]] = defaultdict(list)
    for job in jobs:
        w = job.get("wildcards", {})
        if job["rule"] == "pickers":
            pickers[(w["scenario"], w["variant"], int(w["term"]))].append(job_seconds(job, margin))
        elif job["rule"] == "baselines_member":
            baselines[w.get("scenario", "")].append(job_seconds(job, margin))
        elif job["rule"].startswith("baselines_batch"):  # a first-wave batch: its outputs are its baselines
            baselines[w.get("scenario", "")].append(job_seconds(job, margin) / max(1, job.get("outputs", 1)))
    rows = []
    for scenario, variant in sorted({(sc, v) for sc, v, _ in pickers}):
        terms = sorted(t for sc, v, t in pickers if (sc, v) == (scenario, variant))
        for cid, uses in CLAIM_TERMS.items():
            used = [t for t in terms if uses(t)]
            if not used or (cid == "C3" and scenario != "differ") or (cid == "C4" and scenario != "similar"):
                continue
            seconds = sum(min(pickers[(scenario, variant, t)]) for t in used)  # the cheapest: a seed without curves
            if baselines.get(scenario):
                seconds += CLAIM_BASELINES.get(cid, 0) * min(baselines[scenario])
            rows.append((cid, scenario, variant, seconds))
    return rows


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--configfile", type=Path, default=ROOT / "config/paper.yaml")
    parser.add_argument("--nodes", type=int, nargs="+", default=[1, 4, 16])
    parser.add_argument("--cores-per-node", type=int, default=32)
    parser.add_argument("--margin", type=float, default=RUNTIME_MARGIN,
                        help="the limits' safety margin, for rules without expected seconds")
    parser.add_argument("--calibrate", type=Path, metavar="DIR",
                        help="a finished run's working directory: scale the model by its jobs' measured CPU")
    parser.add_argument("--calibrate-config", type=Path, default=ROOT / "config/config.yaml",
                        help="the config that run used (default: the default config)")
    args = parser.parse_args(argv)
    jobs = run_inspection(ROOT / "Snakefile", args.configfile.resolve())["jobs"]
    if args.calibrate is not None:
        if not (args.calibrate / "logs").is_dir():
            parser.error(f"--calibrate {args.calibrate}: no logs/ folder there; give the working directory of a "
                         f"finished run (where snakemake ran)")
        ratios = calibrate(args.calibrate.resolve(), args.calibrate_config.resolve())
        print(f"calibration from {args.calibrate} ({args.calibrate_config.name}): measured CPU-s / model seconds")
        for key, (n, measured, model) in sorted(ratios.items()):
            print(f"  {'/'.join(key):<28}{n:>5} jobs {measured:>9.0f} CPU-s {model:>9.0f} s model  x{measured / model:.2f}")
        for job in jobs:
            found = ratios.get(calibration_key(job)) if job.get("expected_s") is not None else None
            if found:
                job["calibrated_s"] = job["expected_s"] * found[1] / found[2]
    by_rule: dict[str, list[dict]] = defaultdict(list)
    for job in jobs:
        by_rule[job["rule"]].append(job)
    print(f"{args.configfile.name}: {len(jobs)} jobs")
    print(f"{'rule':<24}{'jobs':>6}{'cpus':>6}{'mem_mb':>8}{'limit min':>12}{'limit max':>12}{'mean min':>10}"
          f"{'CPU-h':>8}  from")
    stage_cpu: dict[str, float] = defaultdict(float)
    total_cpu_s = 0.0
    for rule, rule_jobs in sorted(by_rule.items()):
        limits = [j["resources"]["runtime"] for j in rule_jobs]
        seconds = [job_seconds(j, args.margin) for j in rule_jobs]
        cpu_s = sum(s * j["threads"] for s, j in zip(seconds, rule_jobs))
        total_cpu_s += cpu_s
        stage = stage_of(rule)
        stage_cpu[stage] += cpu_s
        mems = sorted({j["resources"]["mem_mb"] for j in rule_jobs})
        cpus = sorted({j["threads"] for j in rule_jobs})
        source = ("calibrated" if all(j.get("calibrated_s") is not None for j in rule_jobs) else
                  "measured rates" if all(j.get("expected_s") is not None for j in rule_jobs) else "limit / margin")
        print(f"{rule:<24}{len(rule_jobs):>6}{'/'.join(map(str, cpus)):>6}{'/'.join(map(str, mems)):>8}"
              f"{min(limits):>8} min{max(limits):>8} min{sum(seconds) / len(seconds) / 60:>10.1f}"
              f"{cpu_s / 3600:>8.1f}  {source}")
    print(f"{'total':<24}{len(jobs):>6}{'':>56}{total_cpu_s / 3600:>8.1f}")
    print("by stage: " + ", ".join(f"{name} {stage_cpu[name] / 3600:.1f} CPU-h" for name, _ in STAGES if name in stage_cpu))
    for nodes in args.nodes:
        slots = nodes * args.cores_per_node
        wall = 0.0
        for name, _ in STAGES:
            stage = [j for j in jobs if stage_of(j["rule"]) == name]
            if stage:
                longest = max(job_seconds(j, args.margin) for j in stage)
                cpu = sum(job_seconds(j, args.margin) * j["threads"] for j in stage)
                wall += max(longest, cpu / slots)
        print(f"wall time (est.) on {nodes} node(s) x {args.cores_per_node} cores: {wall / 3600:.1f} h")
    print("one more picker seed, per claim (what a sequential audit's wave costs for an open claim):")
    for cid, scenario, variant, seconds in claim_seed_costs(jobs, args.margin):
        print(f"  {cid} {scenario}/{variant}: {seconds / 3600:.2f} CPU-h")
    return 0


if __name__ == "__main__":
    sys.exit(main())
