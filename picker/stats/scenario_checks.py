"""scenario_checks.csv: whether each scenario's members are split as its rule means, and so whether claims are
decided on it (:func:`picker.scenarios.build.split_check`, from the members' returns its scenario record holds).

A ``similar`` scenario whose members are not near a common return, or a ``differ`` scenario whose members are not
far from the lead's (config ``stats.claims.split_distance``, default 0.25 of |target|), is *not built*: its pickers
and baselines ran and the report shows them, but claims.csv has no row on it, and the claims across tasks count its
task as one where the scenario could not be built.
"""

from __future__ import annotations

from typing import Any

import pandas as pd

from picker.scenarios.build import split_check
from picker.stats.collect import Collection
from picker.stats.settings import table_frame


def scenario_split(record: dict[str, Any], threshold: float | None) -> dict[str, Any]:
    """:func:`split_check` of one scenario record at ``threshold`` (config ``stats.claims.split_distance``; a
    record without a chosen-by-return rule, e.g. an external scenario's member rewards, is built)."""
    return split_check(str(record.get("rule", "")), record.get("target"), list(record.get("members") or []),
                       threshold)


def not_built(c: Collection, threshold: float | None) -> dict[tuple[str, str], str]:
    """(env, scenario) -> why it is not built, for every scenario record of ``c`` that is not at ``threshold``."""
    out = {}
    for env, by_name in c.scenarios.items():
        for name, record in by_name.items():
            split = scenario_split(record, threshold)
            if not split["built"]:
                out[(env, name)] = split["reason"]
    return out


def scenario_checks_table(c: Collection, threshold: float | None) -> pd.DataFrame:
    """One row per scenario record: env, scenario, rule, target, built, distance, threshold, reason (at
    ``threshold``; None: nothing checked, every scenario built, with a reason that says so)."""
    rows = []
    for env in sorted(c.scenarios):
        for name in sorted(c.scenarios[env]):
            record = c.scenarios[env][name]
            split = scenario_split(record, threshold)
            reason = split["reason"] or ("not checked (stats.claims.split_distance: null)" if threshold is None else "")
            rows.append({"env": env, "scenario": name, "rule": record.get("rule", ""), "target": record.get("target"),
                         "built": bool(split["built"]), "distance": split["distance"],
                         "threshold": split["threshold"], "reason": reason})
    return table_frame("scenario_checks", rows)
