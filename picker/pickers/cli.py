"""``python -m picker pickers``: train and evaluate one picker (picker/pickers/train.py).

``Args`` are the run's options; the DQN's own hyperparameters are :class:`picker.pickers.learner.PickerArgs`,
which the run builds from them and the env spec's budget.
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import dataclass, field

from picker import cli
from picker.config import schema_default
from picker.envspec import SpecError
from picker.pickers import train as train_mod
from picker.pickers.env import PickerError
from picker.pickers.learner import OBSERVES, TD_UPDATES, UPDATES

PROG = "python -m picker pickers"


@dataclass(kw_only=True)
class Args:
    """Options of ``python -m picker pickers``: one picker run."""

    env: str
    """env spec name (envs/<env>.yaml)"""
    scenario: str
    """scenario JSON (results/{env}/scenarios/{scenario}.json)"""
    term: int
    """picking term k >= 1 (env steps per decision)"""
    update: str = field(default=schema_default("picker.variants.*.update"), metadata={"choices": UPDATES})
    """paper: undiscounted sum of the k rewards, gamma per decision; smdp: discounted sum, gamma^k"""
    observe: str = field(default=schema_default("picker.variants.*.observe"), metadata={"choices": OBSERVES})
    """current: the Q-network sees the current observation; reset: the episode's first (the original code's defect)"""
    seed: int
    """run seed"""
    budget: str
    """budget name; budgets.<name>.picker gives timesteps and eval_every"""
    timesteps: int | None = None
    """override the budget's training env steps"""
    eval_every: int | None = None
    """override the budget's curve interval (env steps)"""
    no_curve: bool = False
    """no greedy curve evaluations during training (a seed past picker.curve_seeds): the curve files hold no points;
    the training selection counts are still recorded at the last step"""
    eval_episodes: int = schema_default("evaluation.episodes")
    """greedy episodes per curve point"""
    eval_seed: int = schema_default("evaluation.seed")
    """reset seed of each curve evaluation's first episode (every point sees the same episodes)"""
    final_episodes: int = schema_default("evaluation.final_episodes")
    """greedy episodes of the final evaluation"""
    final_seed: int = schema_default("evaluation.final_seed")
    """base; the run uses final_seed + 1000 * seed"""
    trace_episodes: int = schema_default("evaluation.trace_episodes")
    """the first final episodes recorded step by step in trace.npz (members, rewards, conditions, Q-values)"""
    threads: int = schema_default("threads")
    """torch intra-op threads"""
    td_update: str = field(default=schema_default("picker.td_update"), metadata={"choices": TD_UPDATES})
    """how the TD update is computed, same maths (picker/pickers/fused.py); auto: fused if it matches the reference
    on this torch"""
    out: str
    """output folder"""
    variant: str | None = None
    """the variant's name in config picker.variants, recorded in final.json as the run's identity (the rule passes
    it; a run without it is known to the stats by its folder)"""


def parser() -> argparse.ArgumentParser:
    return cli.parser(Args, PROG, train_mod.__doc__)


def main(argv: list[str]) -> int:
    args = cli.from_namespace(Args, parser().parse_args(argv))
    try:
        train_mod.run(args)
    except (PickerError, SpecError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    return 0
