"""What a config asks of a cluster: jobs per rule, their sbatch limits, CPU-hours and wall time on N nodes.

    python tests/cluster/scale_estimate.py [--configfile config/paper.yaml] [--nodes 1 4 16] [--cores-per-node 32]

Reads the DAG Snakemake builds (every job's evaluated threads, runtime, mem_mb), so the numbers
follow the rules' own resource functions. Estimates, not measurements:

- expected job seconds = runtime limit x 60 / margin (the limits are expected seconds x margin,
  rounded up, with a floor: for tiny jobs this overstates);
- wall time on N nodes = sum over stages (in DAG order: sub-policies, scenarios, pickers and
  baselines, stats, report) of max(longest job of the stage, stage CPU-seconds / (N x cores));
  stages overlap a little in reality (baselines start as soon as their scenario exists).
"""

from __future__ import annotations

import argparse
import importlib.util
import sys
from collections import defaultdict
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
STAGES = [
    ("sub-policies", {"train_subpolicy", "import_subpolicy", "resolved_config"}),
    ("scenarios", {"build_scenario"}),
    ("pickers + baselines", {"train_picker", "evaluate_member", "evaluate_random_picker", "evaluate_random_actions"}),
    ("stats", {"compute_stats"}),
    ("report", {"render_report"}),
]


def _inspector():
    spec = importlib.util.spec_from_file_location("test_resources", ROOT / "tests/workflow/test_resources.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules["test_resources"] = module
    spec.loader.exec_module(module)
    return module


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--configfile", type=Path, default=ROOT / "config/paper.yaml")
    parser.add_argument("--nodes", type=int, nargs="+", default=[1, 4, 16])
    parser.add_argument("--cores-per-node", type=int, default=32)
    parser.add_argument("--margin", type=float, default=2.0, help="the limits' safety margin (common.smk RUNTIME_MARGIN)")
    args = parser.parse_args(argv)
    jobs = _inspector().run_inspection(ROOT / "Snakefile", args.configfile.resolve())["jobs"]
    by_rule: dict[str, list[dict]] = defaultdict(list)
    for job in jobs:
        by_rule[job["rule"]].append(job)
    print(f"{args.configfile.name}: {len(jobs)} jobs")
    print(f"{'rule':<24}{'jobs':>6}{'cpus':>6}{'mem_mb':>8}{'limit min':>12}{'limit max':>12}{'CPU-h (est.)':>14}")
    total_cpu_s = 0.0
    for rule, rule_jobs in sorted(by_rule.items()):
        limits = [j["resources"]["runtime"] for j in rule_jobs]
        cpu_s = sum(j["resources"]["runtime"] * 60 / args.margin * j["threads"] for j in rule_jobs)
        total_cpu_s += cpu_s
        mems = sorted({j["resources"]["mem_mb"] for j in rule_jobs})
        cpus = sorted({j["threads"] for j in rule_jobs})
        print(f"{rule:<24}{len(rule_jobs):>6}{'/'.join(map(str, cpus)):>6}{'/'.join(map(str, mems)):>8}"
              f"{min(limits):>9} min{max(limits):>9} min{cpu_s / 3600:>14.1f}")
    print(f"{'total':<24}{len(jobs):>6}{'':>38}{total_cpu_s / 3600:>14.1f}")
    for nodes in args.nodes:
        slots = nodes * args.cores_per_node
        wall = 0.0
        for _, rules in STAGES:
            stage = [j for j in jobs if j["rule"] in rules]
            if stage:
                longest = max(j["resources"]["runtime"] * 60 / args.margin for j in stage)
                cpu = sum(j["resources"]["runtime"] * 60 / args.margin * j["threads"] for j in stage)
                wall += max(longest, cpu / slots)
        print(f"wall time (est.) on {nodes} node(s) x {args.cores_per_node} cores: {wall / 3600:.1f} h")
    return 0


if __name__ == "__main__":
    sys.exit(main())
