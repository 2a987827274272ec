"""The config schema (workflow/schemas/config.schema.yaml): where it is, each key's node and its default.

The one place a default is written: config checks (picker/config/), the typed config, the stages' ``Args``
and the modules that check one config section (picker/imports/sources.py) read their defaults here. It
imports nothing of picker, so any module may use it.
"""

from __future__ import annotations

import copy
import functools
from pathlib import Path
from typing import Any

import yaml

SCHEMA_PATH = Path(__file__).resolve().parents[1] / "workflow" / "schemas" / "config.schema.yaml"


@functools.lru_cache(maxsize=1)
def config_schema() -> dict[str, Any]:
    """The config schema, read once a process."""
    return yaml.safe_load(SCHEMA_PATH.read_text())


def schema_node(key: str) -> dict[str, Any]:
    """The schema of a dotted config key (``""``: the whole config; ``*`` stands for any entry of a mapping or
    list: ``"picker.variants.*.update"``); KeyError for a key the schema does not have."""
    node: Any = config_schema()
    for part in key.split(".") if key else ():
        if part == "*":
            node = node.get("additionalProperties") if isinstance(node.get("additionalProperties"), dict) else node.get("items")
        else:
            node = node.get("properties", {}).get(part)
        if not isinstance(node, dict):
            raise KeyError(f"config schema has no key {key!r}")
    return node


def schema_default(key: str) -> Any:
    """The schema's default of a dotted config key (``"evaluation.seed"`` -> 1000000, ``*`` as in
    :func:`schema_node`): the one place a default is written. Command-line and dataclass defaults use it,
    so a hand-run command agrees with the pipeline."""
    node = schema_node(key)
    if "default" not in node:
        raise KeyError(f"config schema key {key!r} has no default")
    return copy.deepcopy(node["default"])
