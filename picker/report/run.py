"""``python -m picker report``: render the HTML and LaTeX report from the statistics tables.

Example (what the ``report`` rule runs)::

    python -m picker report --stats-dir results/stats --config-json results/config.json \
        --out-dir results/report --benchmarks benchmarks/subpolicies/....tsv ...
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from picker.report.data import ReportError, load_stats
from picker.report.provenance import collect
from picker.report.render import TEMPLATES, render


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(prog="python -m picker report", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--stats-dir", default="results/stats", help="directory of the stats tables and stats.json")
    parser.add_argument("--config-json", default="results/config.json", help="resolved config {config, sha256, versions}")
    parser.add_argument("--out-dir", default="results/report", help="where report.html, report.tex, report.pdf go")
    parser.add_argument("--benchmarks", nargs="*", default=None,
                        help="Snakemake benchmark TSVs of the stages (default: every benchmarks/**/*.tsv)")
    parser.add_argument("--templates", default=str(TEMPLATES), help="directory of report.html.j2 and report.tex.j2")
    parser.add_argument("--repo", default=".", help="git work tree whose commit the report records")
    parser.add_argument("--no-pdf", action="store_true", help="write report.tex but do not compile it")
    args = parser.parse_args(argv)

    benchmarks = ([Path(p) for p in args.benchmarks] if args.benchmarks is not None
                  else sorted(Path("benchmarks").glob("**/*.tsv")))
    try:
        missing = [str(p) for p in benchmarks if not p.exists()]
        if missing:
            raise ReportError(f"--benchmarks: files not found: {', '.join(missing[:5])}"
                              + (f" and {len(missing) - 5} more" if len(missing) > 5 else ""))
        stats = load_stats(args.stats_dir)
        provenance = collect(args.config_json, benchmarks, stats.files, repo=args.repo)
        paths = render(stats, provenance, args.out_dir, args.templates, pdf=not args.no_pdf)
    except ReportError as exc:
        print(f"report: {exc}", file=sys.stderr)
        return 1
    for name, path in paths.items():
        print(f"{name}: {path}")
    return 0
