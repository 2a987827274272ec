"""``python -m picker audit --wave W FILE ...``: the sequential audit's look after wave W (picker/stats/audit.py).

Reads the listed result files (every wave up to W), recomputes the claims at each look, and writes
``results/audit/wave{W}.json``: the claims decided and still open, and the next wave's seeds and files
(none when the audit stops, with the reason). The Snakemake checkpoint ``audit`` runs it after each wave.
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import dataclass, field

from picker import cli, layout
from picker.io import write_json
from picker.stats import collect as collect_mod
from picker.stats import run as run_mod
from picker.stats.ingest import IngestError

PROG = "python -m picker audit"


@dataclass(kw_only=True)
class Args:
    """Options of ``python -m picker audit``."""

    files: list[str] = field(default_factory=list, metadata={"positional": True})
    """result files of every wave so far"""
    wave: int
    """the wave just finished (0: picker.seeds)"""
    config: str = layout.CONFIG_JSON
    """resolved config (written by the config rule)"""
    out: str = ""
    """output JSON (default: results/audit/wave{WAVE}.json)"""


def parser() -> argparse.ArgumentParser:
    return cli.parser(Args, PROG, __doc__)


def main(argv: list[str]) -> int:
    args = cli.from_namespace(Args, parser().parse_args(argv))
    out = args.out or layout.AUDIT_WAVE_JSON.format(wave=args.wave)
    try:
        config, _ = run_mod.read_config(args.config)
        collection = collect_mod.collect(list(args.files), {"only": False})
        result = run_mod.run_audit(config, collection, upto=args.wave)
    except (IngestError, ValueError) as exc:
        print(f"audit: {exc}", file=sys.stderr)
        return 1
    looked = int(result.waves.wave.iloc[-1]) if len(result.waves) else -1
    if looked != args.wave:
        print(f"audit: asked for the look after wave {args.wave}, but the results given reach wave {looked}; "
              f"give every result file of waves 0..{args.wave}", file=sys.stderr)
        return 1
    row = result.waves.iloc[-1]
    record = {"wave": args.wave, "seeds": [int(s) for s in str(row["seeds"]).split()],
              "decided": row["decided"], "open": row["open"], "pursued": row["pursued"],
              "next": {"seeds": result.next_seeds, "files": result.next_files,
                       "planned_cpu_seconds": float(row["next_cpu_seconds"])},
              "stop": result.stop}
    write_json(out, record)
    print(f"audit: wave {args.wave} ({len(record['seeds'])} seeds): "
          + (f"stop: {result.stop}" if result.stop else f"next wave: seeds {result.next_seeds}, {len(result.next_files)} runs"))
    return 0
