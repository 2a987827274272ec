"""Carry a results tree from before the stage renames over to the new rule names, so nothing reruns for it.

    python tools/migrate_rule_names.py [ROOT]        # ROOT: the project folder holding logs/ and benchmarks/

Each rule's log and benchmark files live under ``logs/<rule>/`` and ``benchmarks/<rule>/``, and a benchmark
file is one of the rule's outputs: under a new rule name Snakemake would find it missing and run the job
again (a paper-scale tree is ~95 CPU-hours). This moves every old rule's folder (or file) to the new name.
It moves nothing that would overwrite an existing file and says what it did; run it again and it does nothing.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

#: old rule name -> new rule name (one name per stage: its .smk file, rule, command and package)
RENAMED = {
    "resolved_config": "config",
    "train_subpolicy": "subpolicies",
    "fetch_external": "imports_fetch",
    "import_subpolicy": "imports_convert",
    "build_scenario": "scenarios",
    "train_picker": "pickers",
    "evaluate_member": "baselines_member",
    "evaluate_random_picker": "baselines_random_picker",
    "evaluate_random_actions": "baselines_random_actions",
    "evaluate_oracle": "baselines_oracle",
    "compute_stats": "stats",
    "render_report": "report",
}


def migrate(root: Path) -> list[tuple[Path, Path]]:
    """Move ``logs/<old>[.log]`` and ``benchmarks/<old>[.tsv]`` to the new names; return the moves made."""
    moves = []
    for top, suffix in (("logs", ".log"), ("benchmarks", ".tsv")):
        for old, new in RENAMED.items():
            for source, target in ((root / top / old, root / top / new),
                                   (root / top / f"{old}{suffix}", root / top / f"{new}{suffix}")):
                if not source.exists():
                    continue
                if source.is_dir() and target.is_dir():
                    pairs = [(f, target / f.relative_to(source)) for f in sorted(source.rglob("*")) if f.is_file()]
                else:
                    pairs = [(source, target)]
                for src, dst in pairs:
                    if dst.exists():
                        print(f"kept {src}: {dst} exists", file=sys.stderr)
                        continue
                    dst.parent.mkdir(parents=True, exist_ok=True)
                    src.rename(dst)
                    moves.append((src, dst))
                if source.is_dir():  # what a merge left behind: empty folders only
                    for folder in sorted(source.rglob("*"), reverse=True) + [source]:
                        if folder.is_dir() and not any(folder.iterdir()):
                            folder.rmdir()
    return moves


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("root", nargs="?", default=".", type=Path, help="project folder (default: .)")
    args = parser.parse_args(argv)
    moves = migrate(args.root)
    for src, dst in moves[:20]:
        print(f"{src} -> {dst}")
    print(f"moved {len(moves)} file(s) or folder(s) to the new rule names" + (" (first 20 shown)" if len(moves) > 20 else ""))
    return 0


if __name__ == "__main__":
    sys.exit(main())
