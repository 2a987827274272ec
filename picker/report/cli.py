"""``python -m picker report``: render the HTML and LaTeX report from the statistics tables.

Example (what the ``report`` rule runs)::

    python -m picker report --stats-dir results/stats --config-json results/config.json \
        --out-dir results/report --benchmarks benchmarks/subpolicies/....tsv ... --logs logs/subpolicies/....log ...
"""

from __future__ import annotations

import argparse
import sys
from dataclasses import dataclass
from pathlib import Path

from picker import cli, layout
from picker.report.data import ReportError, load_stats
from picker.report.provenance import collect, job_log
from picker.report.render import TEMPLATES, render

PROG = "python -m picker report"


@dataclass(kw_only=True)
class Args:
    """Options of ``python -m picker report``."""

    stats_dir: str = layout.STATS_DIR
    """directory of the stats tables and stats.json"""
    config_json: str = layout.CONFIG_JSON
    """resolved config {config, sha256, versions}"""
    out_dir: str = layout.REPORT_DIR
    """where report.html, report.tex, report.pdf go"""
    benchmarks: list[str] | None = None
    """Snakemake benchmark TSVs of the stages (default: every benchmarks/**/*.tsv)"""
    logs: list[str] | None = None
    """the same jobs' logs, whose last line is the job's own CPU (logs/<x>.log of benchmarks/<x>.tsv; default: the
    log of each benchmark, where there is one)"""
    templates: str = str(TEMPLATES)
    """directory of report.html.j2 and report.tex.j2"""
    repo: str = "."
    """git work tree whose commit the report records"""
    no_pdf: bool = False
    """write report.tex but do not compile it"""
    jobs: int = 1
    """processes that draw the figures (the report rule's threads); the same files in any number"""
    videos: list[str] | None = None
    """the videos stage's mp4s (results/videos/...; poster and stills PNGs beside each) to embed"""


def parser() -> argparse.ArgumentParser:
    return cli.parser(Args, PROG, __doc__)


def main(argv: list[str]) -> int:
    args = cli.from_namespace(Args, parser().parse_args(argv))
    benchmarks = ([Path(p) for p in args.benchmarks] if args.benchmarks is not None
                  else sorted(Path("benchmarks").glob("**/*.tsv")))
    logs = ([Path(p) for p in args.logs] if args.logs is not None
            else [Path(log) for p in benchmarks if (log := job_log(p)) is not None and Path(log).is_file()])
    try:
        if args.jobs < 1:
            raise ReportError(f"--jobs {args.jobs}: the processes that draw the figures must be 1 or more")
        for option, paths in (("--benchmarks", benchmarks), ("--logs", logs)):
            missing = [str(p) for p in paths if not p.exists()]
            if missing:
                raise ReportError(f"{option}: files not found: {', '.join(missing[:5])}"
                                  + (f" and {len(missing) - 5} more" if len(missing) > 5 else ""))
        stats = load_stats(args.stats_dir)
        provenance = collect(args.config_json, benchmarks, stats.files, repo=args.repo, logs=logs)
        paths = render(stats, provenance, args.out_dir, args.templates, pdf=not args.no_pdf, videos=args.videos or [],
                       jobs=args.jobs)
    except ReportError as exc:
        print(f"report: {exc}", file=sys.stderr)
        return 1
    for name, path in paths.items():
        print(f"{name}: {path}")
    return 0
