"""``python -m picker scenarios``: choose a scenario's member sub-policies from trained checkpoints
(picker/scenarios/build.py)."""

from __future__ import annotations

import argparse
import sys
from dataclasses import dataclass, field

from picker import cli
from picker.io import write_json
from picker.scenarios import build as build_mod
from picker.scenarios.build import RULES, ScenarioError, build, split_check

PROG = "python -m picker scenarios"


@dataclass(kw_only=True)
class Args:
    """Options of ``python -m picker scenarios``."""

    name: str
    """scenario name (config key)"""
    rule: str = field(metadata={"choices": RULES})
    """how the members are chosen: similar | differ | fixed (the config's scenarios.<name>.rule)"""
    summaries: list[str]
    """sub-policy and/or external summary.json files (fixed: those of its members)"""
    algos: list[str] = field(default_factory=list)
    """member algorithms (similar, differ)"""
    subpolicy_algos: list[str] = field(default_factory=list)
    """the config's subpolicies.algos, given when the scenario draws from its own algos (scenarios.<name>.algos):
    both are then recorded in the scenario JSON (algos, subpolicy_algos), so the report can say which were left out"""
    fractions: list[float] = field(default_factory=list)
    """differ: fractions of the lead's return"""
    members: list[str] = field(default_factory=list)
    """fixed: member references (external names, '{algo}-{arch}/seed{seed}[@best|@final|@<step>]')"""
    env: str | None = None
    """env spec name the scenario's pickers run on (fixed: where unprefixed members were trained)"""
    member_observation: str = field(default="env", metadata={"choices": ("env", "own")})
    """what a member trained on another env observes: env (this env's observation) or own (its training env's:
    this env's indicator replaced by its own, or dropped); recorded in the scenario JSON"""
    out: str
    """scenario JSON to write"""


def parser() -> argparse.ArgumentParser:
    return cli.parser(Args, PROG, build_mod.__doc__)


def main(argv: list[str]) -> int:
    args = cli.from_namespace(Args, parser().parse_args(argv))
    try:
        scenario = build(args.name, args.rule, args.summaries, args.algos, args.fractions, args.members, args.env,
                         subpolicy_algos=args.subpolicy_algos or None)
    except ScenarioError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    scenario["member_observation"] = args.member_observation
    write_json(args.out, scenario)
    for m in scenario["members"]:
        print(f"{args.name}: {m['name']:<8} {m['algo']}-{m['arch']} seed{m['seed']} step {m['step']}: "
              f"{m['mean']:.1f} +- {m['std']:.1f}")
    split = split_check(args.rule, scenario["target"], scenario["members"])
    if not split["built"]:
        print(f"{args.name}: not built by its rule ({split['reason']}, at the default split distance); its runs go "
              f"on, and the stats stage decides no claim on it unless stats.claims.split_distance says otherwise "
              f"(results/stats/scenario_checks.csv)")
    return 0
