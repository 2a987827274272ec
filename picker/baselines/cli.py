"""``python -m picker baselines KIND``: what a picker is judged against (picker/baselines/evaluate.py)."""

from __future__ import annotations

import argparse
import sys

from picker import cli
from picker.baselines import batch as batch_mod
from picker.baselines import evaluate as evaluate_mod
from picker.envspec import SpecError
from picker.pickers.env import PickerError

#: The command's options: the baseline run's arguments (defined beside the run, which reads them).
Args = evaluate_mod.Args
PROG = "python -m picker baselines"


def parser() -> argparse.ArgumentParser:
    return cli.parser(Args, PROG, evaluate_mod.__doc__)


def batch_parser() -> argparse.ArgumentParser:
    return cli.parser(batch_mod.Args, f"{PROG} batch", batch_mod.__doc__)


def main(argv: list[str]) -> int:
    """``baselines KIND ...`` (one baseline) or ``baselines batch ...`` (several of one scenario and seed)."""
    try:
        if argv[:1] == ["batch"]:
            batch_mod.run_batch(cli.from_namespace(batch_mod.Args, batch_parser().parse_args(argv[1:])))
            return 0
        evaluate_mod.run(cli.from_namespace(Args, parser().parse_args(argv)))
    except (PickerError, SpecError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    return 0
