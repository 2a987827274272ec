"""The pickers' budget over seeds (issue 45): from a finished run, train one term's pickers of its own scenarios
again at other budgets, then print, per scenario, budget and seed, the picker's final return beside its members
alone on the same episodes (the run's member baselines) and its most-picked member's share.

    python tools/picker_budget.py RUN --steps 20000 40000      # trains into RUN/../budget-study/, two at a time
    python tools/picker_budget.py RUN --steps 20000 40000 --table

RUN is a finished run's root (its results/ and envs/); the run's own pickers of that term are the table's row at
the env spec's budget. Each new picker is the run's job with ``--timesteps`` changed and no curve: the same
scenario, seed, final episodes and final seed, in the avx2 class (picker.reproducibility), ``--threads 1``. The
table says what each row is over (4 seeds by default, in order) and decides nothing: it is for choosing a budget,
not for a claim.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path


def _jobs(run: Path, out: Path, env: str, scenarios: list[str], term: int, seeds: list[int],
          steps: list[int], episodes: int, final_seed: int) -> list[tuple[list[str], Path]]:
    jobs = []
    for budget in steps:
        for scenario in scenarios:
            for seed in seeds:
                where = out / scenario / f"t{budget}" / f"seed{seed}"
                if (where / "final.json").exists():
                    continue
                where.mkdir(parents=True, exist_ok=True)
                jobs.append(([sys.executable, "-m", "picker", "pickers", "--env", env, "--scenario",
                              f"results/{env}/scenarios/{scenario}.json", "--term", str(term), "--update", "paper",
                              "--observe", "current", "--seed", str(seed), "--budget", "quick", "--timesteps",
                              str(budget), "--no-curve", "--final-episodes", str(episodes), "--final-seed",
                              str(final_seed), "--threads", "1", "--out", str(where), "--variant", "paper"],
                             where / "log.txt"))
    return jobs


def train(run: Path, out: Path, args: argparse.Namespace) -> int:
    from picker.reproducibility import pinned_environment

    environ = {**os.environ, **pinned_environment("avx2")}
    jobs = _jobs(run, out, args.env, args.scenarios, args.term, args.seeds, args.steps, args.final_episodes,
                 args.final_seed)

    def one(job: tuple[list[str], Path]) -> int:
        argv, log = job
        with open(log, "w") as f:
            return subprocess.run(argv, cwd=run, env=environ, stdout=f, stderr=subprocess.STDOUT).returncode

    with ThreadPoolExecutor(args.jobs) as pool:
        codes = list(pool.map(one, jobs))
    failed = [str(log) for (_, log), code in zip(jobs, codes) if code]
    if failed:
        print(f"{len(failed)} of {len(jobs)} pickers failed; their logs: {failed}", file=sys.stderr)
    return 1 if failed else 0


def table(run: Path, out: Path, args: argparse.Namespace, own_steps: int) -> str:
    results = run / "results" / args.env
    lines = []
    for scenario in args.scenarios:
        members = [m["name"] for m in json.loads((results / f"scenarios/{scenario}.json").read_text())["members"]]
        lines += [f"\n{scenario} (members {', '.join(members)}), k = {args.term}",
                  "| steps | seed | picker return | most-picked, share | best member alone | picker - best | "
                  "members' mean | beats best | within 20% of the mean |", "|---|---|---|---|---|---|---|---|---|"]
        for budget in [own_steps, *args.steps]:
            n = beats = within = top90 = 0
            total = 0.0
            for seed in args.seeds:
                final = (results / f"pickers/{scenario}/paper/k{args.term}/seed{seed}/final.json" if budget == own_steps
                         else out / scenario / f"t{budget}" / f"seed{seed}" / "final.json")
                alone_files = {m: results / f"baselines/{scenario}/member-{m}/seed{seed}/final.json" for m in members}
                if not final.exists() or not all(f.exists() for f in alone_files.values()):
                    lines.append(f"| {budget // 1000}k | {seed} | not run | | | | | | |")
                    continue
                record = json.loads(final.read_text())
                alone = {m: json.loads(f.read_text())["mean"] for m, f in alone_files.items()}
                picks = record["selections"]
                top = max(picks, key=picks.get)
                share = picks[top] / sum(picks.values())
                best_name = max(alone, key=alone.get)
                best, mean = alone[best_name], sum(alone.values()) / len(alone)
                diff = record["mean"] - best
                tie = abs(diff) < 1e-9 * max(1.0, abs(best))
                n += 1
                total += record["mean"]
                beats += diff > 0 and not tie
                inside = abs(record["mean"] - mean) <= 0.2 * abs(mean)
                within += inside
                top90 += top == best_name and share > 0.9
                lines.append(f"| {budget // 1000}k | {seed} | {record['mean']:.1f} | {top} {share:.2f} | {best:.1f} "
                             f"({best_name}) | {'tie' if tie else f'{diff:+.1f}'} | {mean:.1f} | "
                             f"{'yes' if diff > 0 and not tie else 'no'} | {'yes' if inside else 'no'} |")
            if n:
                lines.append(f"| {budget // 1000}k | {n} seeds | mean {total / n:.1f} | best member > 90%: {top90} "
                             f"of {n} | | | | {beats} of {n} | {within} of {n} |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("run", type=Path, help="a finished run's root (results/, envs/)")
    parser.add_argument("--steps", type=int, nargs="+", required=True, help="picker budgets, env steps")
    parser.add_argument("--out", type=Path, help="where the new pickers go (default: RUN/../budget-study)")
    parser.add_argument("--env", default="AntBulletEnv-v0")
    parser.add_argument("--scenarios", nargs="+", default=["differ", "similar"])
    parser.add_argument("--term", type=int, default=6)
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2, 3])
    parser.add_argument("--final-episodes", type=int, default=10)
    parser.add_argument("--final-seed", type=int, default=2000000)
    parser.add_argument("--jobs", type=int, default=2, help="pickers at a time")
    parser.add_argument("--table", action="store_true", help="print the table only (train nothing)")
    args = parser.parse_args(argv)
    run = args.run.resolve()
    bad = [s for s in args.steps if s < 1]
    if bad or args.jobs < 1:
        parser.error(f"--steps must be >= 1 (got {bad}) and --jobs >= 1 (got {args.jobs})")
    if not (run / "results" / args.env / "scenarios").is_dir():
        parser.error(f"{run} holds no results/{args.env}/scenarios/: not a finished run's root")
    out = (args.out or run.parent / "budget-study").resolve()
    sys.path.insert(0, str(run))
    from picker.envspec import load_spec

    own = int(load_spec(args.env, run / "envs").budgets["quick"]["picker"]["timesteps"])
    if not args.table:
        code = train(run, out, args)
        if code:
            return code
    print(table(run, out, args, own))
    return 0


if __name__ == "__main__":
    sys.exit(main())
