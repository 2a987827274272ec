"""``python -m picker imports {fetch,convert}``: the import stage's two steps.

``fetch`` downloads and verifies a ``url:``/``hub:`` entry (the only step that reaches the network);
``convert`` loads, verifies and re-evaluates an entry as an SB3 2.x policy (picker/imports/convert.py).
``python -m picker imports <step> --help`` lists a step's options.
"""

from __future__ import annotations

import argparse
import importlib
import json
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from picker import cli
from picker.imports.fetch import DEFAULT_CACHE, Retry, fetch_entry
from picker.imports.sources import SHA256_POLICIES, ExternalError
from picker.io import read_json, write_json
from picker.schema import schema_default

PROG = "python -m picker imports"


@dataclass(kw_only=True)
class FetchArgs:
    """Options of ``imports fetch`` (picker/imports/fetch.py)."""

    entry_json: str
    """the config entry external.subpolicies[i] as JSON"""
    index: int = 0
    """i, for messages"""
    cache: str = DEFAULT_CACHE
    """external.cache: folder of url downloads and trust records"""
    sha256_policy: str = field(default=schema_default("external.sha256_policy"), metadata={"choices": SHA256_POLICIES})
    """external.sha256_policy (an entry's own sha256_policy wins)"""
    hub_cache: Path | None = None
    """hub cache folder (default: HF_HUB_CACHE)"""
    retries: int = Retry.attempts
    """download attempts in all"""
    retry_delay: float = Retry.delay_s
    """seconds before the 2nd attempt (doubling)"""
    out: Path
    """the receipt: results/external-sources/{name}.json"""


@dataclass(kw_only=True)
class ConvertArgs:
    """Options of ``imports convert`` (picker/imports/convert.py)."""

    env: str
    """env spec name (envs/<env>.yaml)"""
    entry_json: str
    """the config entry external.subpolicies[i] as JSON"""
    index: int = 0
    """i, for messages"""
    out: Path
    """results/{env}/external/{name}"""
    episodes: int = schema_default("evaluation.episodes")
    """deterministic evaluation episodes"""
    eval_seed: int = schema_default("evaluation.seed")
    """reset seed of the first episode"""
    tolerance: float | None = None
    """default absolute tolerance (external.tolerance)"""
    fetched: Path | None = None
    """fetch receipt of a url/hub entry (results/external-sources/{name}.json)"""
    threads: int = schema_default("threads")
    """torch threads"""


def _entry(text: str) -> dict[str, Any] | None:
    try:
        return json.loads(text)
    except json.JSONDecodeError as exc:
        print(f"--entry-json is not JSON ({exc})", file=sys.stderr)
        return None


def fetch(args: FetchArgs) -> int:
    entry = _entry(args.entry_json)
    if entry is None:
        return 2
    if args.retries < 1 or args.retry_delay < 0:
        print(f"--retries {args.retries} / --retry-delay {args.retry_delay}: need at least 1 attempt and a delay >= 0",
              file=sys.stderr)
        return 2
    try:
        receipt = fetch_entry(entry, args.index, Path(args.cache), args.sha256_policy,
                              Retry(attempts=args.retries, delay_s=args.retry_delay), args.hub_cache)
    except ExternalError as exc:
        print(f"fetch failed: {exc}", file=sys.stderr)
        return 1
    write_json(args.out, receipt)
    fetched = [r for r, f in receipt["files"].items() if f["downloaded"]]
    print(f"[fetch] {receipt['name']}: {', '.join(receipt['files'])} verified"
          f"{'; downloaded ' + ', '.join(fetched) if fetched else '; nothing downloaded'}")
    return 0


def convert(args: ConvertArgs) -> int:
    import torch

    from picker.imports.convert import import_subpolicy  # torch and SB3: only the convert step needs them

    torch.set_num_threads(args.threads)
    if args.episodes <= 0:
        print(f"--episodes {args.episodes}: must be a positive integer", file=sys.stderr)
        return 2
    entry = _entry(args.entry_json)
    if entry is None:
        return 2
    try:
        fetched = None if args.fetched is None else read_json(args.fetched)
        summary = import_subpolicy(entry, args.index, args.env, args.out, args.episodes, args.eval_seed, args.tolerance,
                                   fetched)
    except ExternalError as exc:
        print(f"import failed: {exc}", file=sys.stderr)
        return 1
    verdict = "" if summary["within_tolerance"] is None else (
        f"; expected {summary['expected_return']} +- {summary['tolerance']}: "
        + ("within tolerance" if summary["within_tolerance"] else "OUTSIDE tolerance"))
    print(f"[import] {summary['name']} ({summary['algo']}, SB3 {summary['sb3_version']}, sha256 {summary['source_sha256'][:12]}): "
          f"return {summary['final']['mean']:.1f} +- {summary['final']['std']:.1f} over {args.episodes} episodes{verdict}")
    return 0


#: step -> (its options, the module whose docstring describes it, one-line help, what runs it)
STEPS: dict[str, tuple[type, str, str, Any]] = {
    "fetch": (FetchArgs, "picker.imports.fetch", "download and verify a url:/hub: entry (the only step online)", fetch),
    "convert": (ConvertArgs, "picker.imports.convert", "verify, convert and re-evaluate one external sub-policy", convert),
}


def step_parser(step: str) -> argparse.ArgumentParser:
    """The parser of one step alone (imports only that step's module)."""
    cls, module, _, _ = STEPS[step]
    return cli.parser(cls, f"{PROG} {step}", importlib.import_module(module).__doc__)


def parser() -> argparse.ArgumentParser:
    """The stage's parser: one sub-command per step (``imports --help`` lists them)."""
    top = argparse.ArgumentParser(prog=PROG, description=__doc__, formatter_class=cli.HelpFormatter)
    steps = top.add_subparsers(dest="step", required=True, title="steps")
    for name, (cls, module, help_, _) in STEPS.items():
        cli.add_options(steps.add_parser(name, help=help_, description=importlib.import_module(module).__doc__,
                                         formatter_class=cli.HelpFormatter), cls)
    return top


def main(argv: list[str]) -> int:
    if not argv or argv[0] in ("-h", "--help"):
        print(parser().format_help(), end="")
        return 0
    if argv[0] not in STEPS:
        print(f"{PROG}: unknown step {argv[0]!r}; known: {', '.join(STEPS)}", file=sys.stderr)
        return 2
    cls, _, _, run = STEPS[argv[0]]
    return int(run(cli.from_namespace(cls, step_parser(argv[0]).parse_args(argv[1:]))))
