"""``python -m picker baselines KIND``: what a picker is judged against (picker/baselines/evaluate.py)."""

from __future__ import annotations

import argparse
import sys
from dataclasses import dataclass, field
from typing import Literal

from picker import cli
from picker.baselines import evaluate as evaluate_mod
from picker.config import schema_default
from picker.envspec import SpecError
from picker.pickers.env import PickerError

PROG = "python -m picker baselines"


@dataclass(kw_only=True)
class Args:
    """Options of ``python -m picker baselines``: one baseline's final evaluation for one run seed."""

    kind: Literal["member", "random-picker", "random-actions", "oracle"] = field(metadata={"positional": True})
    """the baseline: a member alone, a uniform-random picker, uniformly random actions or the oracle"""
    env: str
    """env spec name"""
    scenario: str | None = None
    """scenario JSON (member, random-picker, oracle)"""
    member: str | None = None
    """member name (member)"""
    term: int | None = None
    """picking term (random-picker)"""
    seed: int
    """run seed whose final episodes to play"""
    final_episodes: int = schema_default("evaluation.final_episodes")
    """episodes to play (those of the pickers' final evaluation)"""
    final_seed: int = schema_default("evaluation.final_seed")
    """base; episodes start at final_seed + 1000 * seed"""
    trace_episodes: int = schema_default("evaluation.trace_episodes")
    """oracle: record the first TRACE_EPISODES final episodes step by step in trace.npz beside --out (as a picker's)"""
    threads: int = schema_default("threads")
    """torch threads (member forwards)"""
    out: str
    """final.json to write"""


def parser() -> argparse.ArgumentParser:
    return cli.parser(Args, PROG, evaluate_mod.__doc__)


def main(argv: list[str]) -> int:
    args = cli.from_namespace(Args, parser().parse_args(argv))
    try:
        evaluate_mod.run(args)
    except (PickerError, SpecError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    return 0
