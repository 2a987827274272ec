"""``python -m picker pickers``: train and evaluate one picker (picker/pickers/train.py).

The options are the fields of :class:`picker.pickers.train.Args`, the run's own arguments (picker/cli.py turns
them into options); the DQN's own hyperparameters are :class:`picker.pickers.learner.PickerArgs`, which the run
builds from them and the env spec's budget.
"""

from __future__ import annotations

import argparse
import sys

from picker import cli
from picker.envspec import SpecError
from picker.pickers import train as train_mod
from picker.pickers.env import PickerError

#: The command's options: the picker run's arguments (defined beside the run, which reads them).
Args = train_mod.Args
PROG = "python -m picker pickers"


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
