"""Where a finished run's wall time went: jobs' CPU against wall, what lies outside the jobs, idle cores, the
critical path.

    .venv/bin/python tools/run_accounting.py [RUN_DIR] [--log FILE] [--time FILE] [--cores N] [--json OUT]

``RUN_DIR`` is the working directory of a finished ``snakemake`` run (default: the current one). What it reads and
prints is picker/runaccount.py's (the Snakefile's ``onsuccess`` handler prints the same table when a run ends);
this is its command line.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]  # tools/ -> the repository root
sys.path.insert(0, str(ROOT))
from picker.runaccount import account, newest_log, no_jobs, render  # noqa: E402


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("root", nargs="?", default=".", type=Path, help="the run's working directory")
    parser.add_argument("--log", type=Path, help="Snakemake's log (default: the newest under .snakemake/log)")
    parser.add_argument("--time", type=Path, help="/usr/bin/time -v output of the whole run")
    parser.add_argument("--cores", type=int, default=2, help="the --cores the run was given")
    parser.add_argument("--json", type=Path, help="also write the accounting as JSON here")
    opts = parser.parse_args(argv)
    log = opts.log or newest_log(opts.root)
    if log is None:
        print(f"run_accounting: no Snakemake log under {opts.root / '.snakemake' / 'log'}; pass --log", file=sys.stderr)
        return 2
    try:
        result = account(opts.root, log, opts.cores, opts.time)
    except ValueError as exc:  # a --time file that is not /usr/bin/time -v's output
        print(f"run_accounting: {exc}", file=sys.stderr)
        return 2
    reason = no_jobs(result)
    if reason:
        print(f"run_accounting: {reason}", file=sys.stderr)
        return 2
    print(render(result))
    if opts.json:
        opts.json.write_text(json.dumps(result, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
