"""``python -m picker stats [FILE ...]``: compute the tidy statistics tables from evaluation outputs
(picker/stats/run.py)."""

from __future__ import annotations

import argparse
import sys
from dataclasses import dataclass, field

from picker import cli, layout
from picker.stats import collect as collect_mod
from picker.stats import run as run_mod
from picker.stats.ingest import IngestError

PROG = "python -m picker stats"


@dataclass(kw_only=True)
class Args:
    """Options of ``python -m picker stats``."""

    files: list[str] = field(default_factory=list, metadata={"positional": True})
    """result files to read (default: discover under --results)"""
    config: str = layout.CONFIG_JSON
    """resolved config (written by the config rule)"""
    results: str = layout.RESULTS
    """results root, for discovery"""
    out: str = layout.STATS_DIR
    """output folder for the tables"""
    base: str = "."
    """folder that relative external_results paths start from"""
    threads: int = 1
    """processes for the rliable bootstrap tables (the same tables for any number)"""


def parser() -> argparse.ArgumentParser:
    return cli.parser(Args, PROG, run_mod.__doc__)


def main(argv: list[str]) -> int:
    args = cli.from_namespace(Args, parser().parse_args(argv))
    try:
        if args.threads < 1:
            raise ValueError(f"--threads {args.threads}: the number of processes must be >= 1")
        config, sha = run_mod.read_config(args.config)
        files = list(args.files) or collect_mod.discover(args.results, config)
        out = run_mod.compute(config, files, args.base, args.threads)
    except (IngestError, ValueError) as exc:
        print(f"stats: {exc}", file=sys.stderr)
        return 1
    run_mod.write(out, args.out, config, sha)
    n = {name: len(out[name]) for name in run_mod.written_tables(config)}
    print(f"stats: {out['_meta'].iloc[0]['n_runs']} runs -> {args.out}: " + ", ".join(f"{k} {v}" for k, v in n.items()))
    return 0
