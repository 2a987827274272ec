"""``python -m picker subpolicies``: train one sub-policy and evaluate its checkpoints (picker/subpolicies/train.py).

The options are the fields of :class:`picker.subpolicies.train.TrainArgs`, the training function's own
arguments (picker/cli.py turns them into options).
"""

from __future__ import annotations

import argparse
import sys

from picker import cli
from picker.io import Divergence, write_failure
from picker.subpolicies import train as train_mod

#: The command's options: the training run's arguments.
Args = train_mod.TrainArgs
PROG = "python -m picker subpolicies"


def parser() -> argparse.ArgumentParser:
    return cli.parser(Args, PROG, train_mod.__doc__)


def main(argv: list[str]) -> int:
    args = cli.from_namespace(Args, parser().parse_args(argv))
    try:
        train_mod.train(args)
    except Divergence as exc:
        run = f"sub-policy {args.env} {args.algo}-{args.arch} seed {args.seed}"
        record = write_failure(args.out, run, "subpolicy", exc)
        print(f"error: {run}: {exc} (recorded in {record})", file=sys.stderr)
        return 1
    except ValueError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    return 0
