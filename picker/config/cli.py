"""``python -m picker config``: check a config (schema, env specs, budgets, external entries, scenarios) and,
with ``--out``, write the resolved config the later stages read (``results/config.json``: the checked config
with the schema's defaults, its sha256, what it resolved per env, package versions, the install's pins and the
reproducibility settings the job ran with).
"""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import dataclass, field
from pathlib import Path

import yaml

from picker import cli
from picker.config import SCHEMA_PATH, Config, ConfigError, check_config, config_sha256
from picker.io import package_versions, sha256_file, write_json
from picker.reproducibility import effective_settings


@dataclass
class Args:
    """Options of ``python -m picker config``."""

    configfile: str | None = field(default=None, metadata={"positional": True})
    """YAML config file"""
    json: str | None = None
    """the config as a JSON string (what Snakemake resolved)"""
    out: str | None = None
    """write the checked config, its sha256, what it resolved and package versions here"""


def parser() -> argparse.ArgumentParser:
    return cli.parser(Args, prog="python -m picker config", description=__doc__)


def main(argv: list[str]) -> int:
    p = parser()
    opts = cli.from_namespace(Args, p.parse_args(argv))
    if opts.json:
        config, source = json.loads(opts.json), "config (--json)"
    elif opts.configfile:
        config, source = yaml.safe_load(Path(opts.configfile).read_text()), opts.configfile
    else:
        p.error("give a config file or --json")
    try:
        check_config(config, source)
    except ConfigError as exc:
        print(exc)
        return 1
    if opts.out:
        typed = Config.from_dict(config)
        settings = effective_settings(typed.reproducibility)
        constraints = SCHEMA_PATH.parents[2] / "constraints.txt"
        write_json(opts.out, {
            "config": config,
            "sha256": config_sha256(config),
            "resolved": typed.resolved(),
            "versions": package_versions(),
            # what this job ran with; every job inherits the same environment from the Snakefile
            "reproducibility": settings,
            "constraints": {"path": constraints.name, "sha256": sha256_file(constraints),
                            "pins": [line for line in constraints.read_text().splitlines()
                                     if line and not line.startswith("#")]}
            if constraints.is_file() else None,
        })
        if settings["not_pinned"]:  # run by hand, not from the Snakefile that sets them
            print(f"warning: reproducibility {typed.reproducibility}: {', '.join(settings['not_pinned'])} not as pinned "
                  f"in picker/reproducibility.py; recorded as {settings['determinism']!r}", file=sys.stderr)
    print(f"{source}: ok")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
