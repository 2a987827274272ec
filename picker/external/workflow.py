"""Snakemake helpers of the import rule (workflow/rules/external.smk).

The rule file stays free of functions (``snakemake --lint``) and lambdas: it builds one
:class:`ExternalStage` from the checked config and passes its bound methods as the input,
params and resources functions, each called with the job's ``wildcards`` (``env``, ``name``).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from typing import Any

from picker.envspec import EnvSpec
from picker.external.sources import parse_entry
from picker.resources import EVAL_FPS, runtime_minutes



@dataclass
class ExternalStage:
    """Config values of the import stage and the per-job functions of ``import_subpolicy``.

    Args:
        entries: config ``external.subpolicies`` (each with a ``name``).
        specs: env specs by name (the zoo folder layout uses the env id; episode length sizes the job).
        evaluation: config ``evaluation`` (``episodes``).
        tolerance: config ``external.tolerance``, the default absolute tolerance of ``expected_return``.
    """

    entries: list[dict[str, Any]]
    specs: dict[str, EnvSpec]
    evaluation: dict[str, Any]
    tolerance: float | None = None

    def index(self, wildcards: Any) -> int:
        """Position of the entry named ``{name}`` (for messages)."""
        return [e["name"] for e in self.entries].index(wildcards.name)

    def entry_json(self, wildcards: Any) -> str:
        """The entry, as JSON for ``python -m picker import --entry-json``."""
        return json.dumps(self.entries[self.index(wildcards)], sort_keys=True)

    def source_files(self, wildcards: Any) -> list[str]:
        """Files the entry opens (model zip, zoo config.yml, normalisation file): Snakemake reports a missing
        one before any job starts and reruns the import when one changes. A bad entry fails here, at DAG time."""
        i = self.index(wildcards)
        entry = parse_entry(self.entries[i], i, self.specs[wildcards.env].id)
        return [str(p) for p in entry.files.values()]

    def tolerance_arg(self, wildcards: Any) -> str:
        return "" if self.tolerance is None else f"--tolerance {float(self.tolerance)}"

    def runtime(self, wildcards: Any) -> int:
        """Minutes: the evaluation episodes at EVAL_FPS plus a minute of loading (picker.resources limits)."""
        seconds = int(self.evaluation["episodes"]) * self.specs[wildcards.env].max_episode_steps / EVAL_FPS + 60
        return runtime_minutes(seconds)
