"""Configuration checks: the JSON schema plus what a schema cannot know (env specs, budgets).

``check_config`` runs when the Snakefile is parsed, so a bad config fails before any job
starts, with a message naming the key, the bad value and what is accepted.
"""

from __future__ import annotations

import argparse
import copy
import functools
import hashlib
import json
import re
from pathlib import Path
from typing import Any

import jsonschema
import yaml

from picker.envspec import SpecError, known_envs, load_spec
from picker.io import write_json

SCHEMA_PATH = Path(__file__).resolve().parent.parent / "workflow" / "schemas" / "config.schema.yaml"


class ConfigError(ValueError):
    """A config value that cannot be used."""


@functools.lru_cache(maxsize=1)
def _schema() -> dict[str, Any]:
    return yaml.safe_load(SCHEMA_PATH.read_text())


def schema_default(key: str) -> Any:
    """The schema's default of a dotted config key (``"evaluation.seed"`` -> 1000000): the one place a default
    is written. Command-line defaults use it, so a hand-run command agrees with the pipeline."""
    node: dict[str, Any] = _schema()
    for part in key.split("."):
        node = node.get("properties", {}).get(part)
        if node is None:
            raise KeyError(f"config schema has no key {key!r}")
    if "default" not in node:
        raise KeyError(f"config schema key {key!r} has no default")
    return copy.deepcopy(node["default"])


def _where(error: jsonschema.ValidationError) -> str:
    return ".".join(str(p) for p in error.absolute_path) or "<top level>"


_SCALARS = ("integer", "number", "boolean", "null")  # the schema types a --config string may be coerced to


def _coerce_scalar(value: str, types: list[str]) -> Any:
    """A ``--config`` string as the first scalar type the schema allows that it parses as; else unchanged."""
    text = value.strip()
    for kind in types:
        if kind == "integer" and re.fullmatch(r"[+-]?\d+", text):
            return int(text)
        if kind == "number":
            try:
                return int(text) if re.fullmatch(r"[+-]?\d+", text) else float(text)
            except ValueError:
                continue
        if kind == "boolean" and text.lower() in ("true", "false"):
            return text.lower() == "true"
        if kind == "null" and text.lower() in ("null", "~", "none"):
            return None
    return value


def coerce_config(config: Any, schema: dict[str, Any] | None = None) -> Any:
    """Numbers, booleans and nulls inside ``--config`` values as the schema types them, in place.

    Snakemake parses a nested ``--config`` value with YAML's BaseLoader, so ``seeds='[0,1,2]'`` arrives as
    ``['0', '1', '2']`` and the schema would then refuse ``'0'`` as not an integer, hiding the real problem.
    A string is converted only where the schema expects a number, boolean or null and the string
    parses as one; everything else is left for the schema to judge (and name).
    """
    if schema is None:
        schema = yaml.safe_load(SCHEMA_PATH.read_text())
    types = schema.get("type", [])
    types = [types] if isinstance(types, str) else list(types)
    if isinstance(config, dict):
        props = schema.get("properties", {})
        extra = schema.get("additionalProperties")
        for key, value in list(config.items()):
            sub = props.get(key, extra if isinstance(extra, dict) else None)
            if sub is not None:
                config[key] = coerce_config(value, sub)
        return config
    if isinstance(config, list):
        items = schema.get("items")
        if isinstance(items, dict):
            for i, value in enumerate(config):
                config[i] = coerce_config(value, items)
        return config
    if isinstance(config, str) and "string" not in types:
        return _coerce_scalar(config, [t for t in types if t in _SCALARS])
    return config


def check_config(config: dict[str, Any], source: str = "config") -> dict[str, Any]:
    """Validate ``config`` (schema, env names, budgets); return it unchanged or raise ConfigError."""
    schema = yaml.safe_load(SCHEMA_PATH.read_text())
    errors = sorted(jsonschema.Draft202012Validator(schema).iter_errors(config), key=lambda e: list(e.absolute_path))
    if errors:
        lines = []
        for error in errors:
            accepted = ""
            if error.validator == "enum":
                accepted = f"; accepted: {error.validator_value}"
            lines.append(f"  {_where(error)}: {error.message}{accepted}")
        raise ConfigError(f"{source} is invalid:\n" + "\n".join(lines))
    known = known_envs()
    for name in config["envs"]:
        if name not in known:
            raise ConfigError(f"{source}: envs contains {name!r}, which has no spec in envs/; known environments: {', '.join(known)}")
        try:
            spec = load_spec(name)
            budget = spec.budget(config["budget"], config.get("budgets"))
            for algo in config["subpolicies"]["algos"]:
                if algo not in budget.get("subpolicy", {}):
                    raise SpecError(f"{spec.path}: budgets.{config['budget']}.subpolicy has no {algo!r}")
                spec.preset(config["subpolicies"].get("preset", "paper"), algo)
        except SpecError as exc:
            raise ConfigError(f"{source}: {exc}") from exc
    from picker.scenarios.build import ScenarioError
    from picker.workflow import check_scenarios
    from picker.imports.sources import ExternalError, check_entries

    try:
        check_entries(config.get("external"))  # one source each, pinned url/hub sources; opens no file
    except ExternalError as exc:
        raise ConfigError(f"{source}: {exc}") from exc

    try:
        check_scenarios(config.get("scenarios") or {}, list(config["subpolicies"]["algos"]),
                        [e["name"] for e in (config.get("external") or {}).get("subpolicies", [])],
                        archs=list(config["subpolicies"]["archs"]), seeds=[int(s) for s in config["seeds"]])
    except ScenarioError as exc:
        raise ConfigError(f"{source}: {exc}") from exc
    return config


def picker_seeds(config: dict[str, Any]) -> list[int]:
    """Run seeds of the pickers and their baselines: ``picker.seeds``, else the sub-policy ``seeds``."""
    return [int(s) for s in ((config.get("picker") or {}).get("seeds") or config["seeds"])]


def budget_overrides(config: dict[str, Any]) -> dict[str, Any]:
    """The config's ``budgets`` section (step counts that replace the env specs' for this run), or {}."""
    return dict(config.get("budgets") or {})


def config_sha256(config: dict[str, Any]) -> str:
    """sha256 of the config's canonical JSON (sorted keys), as recorded in outputs."""
    return hashlib.sha256(json.dumps(config, sort_keys=True).encode()).hexdigest()


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(prog="python -m picker config", description=__doc__)
    parser.add_argument("configfile", nargs="?", help="YAML config file")
    parser.add_argument("--json", help="the config as a JSON string (what Snakemake resolved)")
    parser.add_argument("--out", help="write the checked config, its sha256 and package versions here")
    args = parser.parse_args(argv)
    if args.json:
        config, source = json.loads(args.json), "config (--json)"
    elif args.configfile:
        config, source = yaml.safe_load(Path(args.configfile).read_text()), args.configfile
    else:
        parser.error("give a config file or --json")
    try:
        check_config(config, source)
    except ConfigError as exc:
        print(exc)
        return 1
    if args.out:
        from picker.io import package_versions

        from picker.io import sha256_file

        constraints = SCHEMA_PATH.parents[2] / "constraints.txt"
        write_json(args.out, {
            "config": config,
            "sha256": config_sha256(config),
            "versions": package_versions(),
            "constraints": {"path": constraints.name, "sha256": sha256_file(constraints),
                            "pins": [l for l in constraints.read_text().splitlines() if l and not l.startswith("#")]}
            if constraints.is_file() else None,
        })
    print(f"{source}: ok")
    return 0
