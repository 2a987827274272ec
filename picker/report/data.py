"""Load and check the statistics tables that the report formats (``results/stats/``), and the scenario records the
statistics stage read (stats.json's ``files``: Fig. 2 marks the checkpoints each scenario chose).

The report never recomputes a statistic: every number it shows is a cell of one of these
tables. Loading checks each table's columns up front, so a table that changed shape fails
here, naming the file, the missing columns and what is expected, before any figure is drawn.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import pandas as pd

from picker import layout
from picker.config import schema_default


class ReportError(ValueError):
    """An input the report cannot use; the message names the file, the value and what is accepted."""


#: the statistics tables the report reads (the stats stage also writes episodes and evaluations, which it
#: does not); their columns are the registry's (picker/layout.py): extra columns are allowed and ignored
REPORT_TABLES = tuple(name for name in layout.TABLES if name not in ("episodes", "evaluations"))
REQUIRED_COLUMNS: dict[str, tuple[str, ...]] = {name: layout.TABLES[name].columns for name in REPORT_TABLES}

#: tables that may be absent or empty (a config without that stage); all others must have rows.
OPTIONAL_TABLES = frozenset(name for name in REPORT_TABLES if layout.TABLES[name].may_be_empty)

VERDICTS = ("supported", "not supported", "inconclusive")

#: columns read as text even when every value looks numeric (keys, not quantities).
TEXT_COLUMNS = ("env", "kind", "label", "scenario", "variant", "algo", "arch", "member", "phase", "metric",
                "normalization", "baseline", "test", "claim_id", "claim", "verdict", "detail", "figure",
                "quantity", "source", "name", "source_sha256", "sb3_version", "level", "unit", "needed", "run",
                "message", "value", "role", "part", "method", "assumes", "bound_kind", "seeds")

#: how imports.csv spells ``within_tolerance`` (pandas writes True/False, empty without an expected return).
WITHIN_TOLERANCE = {"True": True, "true": True, "False": False, "false": False}


@dataclass
class StatsBundle:
    """The statistics stage's outputs: one DataFrame per table plus stats.json's metadata."""

    stats_dir: Path
    tables: dict[str, pd.DataFrame]
    metadata: dict[str, Any] = field(default_factory=dict)
    files: list[Path] = field(default_factory=list)
    #: (env, scenario) -> its scenario record (results/{env}/scenarios/{scenario}.json), as the stats stage read it
    scenarios: dict[tuple[str, str], dict[str, Any]] = field(default_factory=dict)
    #: with config ``scenarios.per_seed``: member set -> its scenario family (``similar-s0`` -> ``similar``), in
    #: training-seed order within each family (:attr:`picker.config.Config.member_sets`); {} otherwise. Set by the
    #: renderer from the run's config (:func:`with_member_sets`), not read from the stats tables
    member_sets: dict[str, str] = field(default_factory=dict)

    def __getitem__(self, name: str) -> pd.DataFrame:
        return self.tables[name]


def _read_table(path: Path, name: str) -> pd.DataFrame:
    try:
        frame = pd.read_csv(path, dtype={c: str for c in TEXT_COLUMNS}, keep_default_na=True,
                            float_precision="round_trip")  # exactly the numbers in the file
    except pd.errors.EmptyDataError:
        frame = pd.DataFrame(columns=list(REQUIRED_COLUMNS[name]))
    missing = [c for c in REQUIRED_COLUMNS[name] if c not in frame.columns]
    if missing:
        raise ReportError(
            f"{path}: missing columns {missing}; the report reads {list(REQUIRED_COLUMNS[name])} "
            f"(found {list(frame.columns)})")
    for col in TEXT_COLUMNS:
        if col in frame.columns:
            frame[col] = frame[col].fillna("")
    if "term" in frame.columns:
        frame["term"] = pd.to_numeric(frame["term"], errors="coerce").astype("Int64")
    if name == "claims":
        frame["headline"] = frame["headline"].map(lambda v: str(v) in ("True", "true", "1"))
    if name == "imports":
        frame["within_tolerance"] = pd.Series([_within_tolerance(path, v) for v in frame["within_tolerance"]],
                                              index=frame.index, dtype=object)
    return frame


def _within_tolerance(path: Path, value: Any) -> bool | None:
    """imports.csv's verdict as True / False / None (no expected return); anything else is a ReportError."""
    if isinstance(value, bool):
        return value
    if is_missing(value):
        return None
    if str(value) in WITHIN_TOLERANCE:
        return WITHIN_TOLERANCE[str(value)]
    raise ReportError(f"{path}: within_tolerance value {value!r} unknown; accepted: True, False or empty "
                      f"(no expected_return configured)")


#: per-env tables whose rows the report shows by ``label`` (and ``baseline``), grouped by scenario and label (the
#: rliable tables across member sets are per env too)
TASK_LABELLED = ("aggregates", "improvement", "profiles", "efficiency", "tests", "aggregates_across_sets",
                 "improvement_across_sets", "profiles_across_sets")


def _name_tasks(tables: dict[str, pd.DataFrame]) -> None:
    """With several envs (tasks) in a table of :data:`TASK_LABELLED`, its labels name their env ("HopperBulletEnv-v0:
    differ/paper/k1"), so that two tasks' rows of one scenario and label are not shown as one. One env: unchanged."""
    for name in TASK_LABELLED:
        frame = tables.get(name)
        if frame is None or "env" not in frame or frame["env"].nunique() < 2:
            continue
        for column in ("label", "baseline"):
            if column in frame:
                frame[column] = frame["env"].astype(str) + ": " + frame[column].astype(str)


def load_stats(stats_dir: str | Path) -> StatsBundle:
    """Read every table of ``stats_dir`` and the metadata in its ``stats.json``; raise ReportError if unusable."""
    stats_dir = Path(stats_dir)
    if not stats_dir.is_dir():
        raise ReportError(f"statistics directory {stats_dir} does not exist; run the stats stage first "
                          f"(snakemake results/stats/stats.json)")
    tables: dict[str, pd.DataFrame] = {}
    files: list[Path] = []
    for name in REQUIRED_COLUMNS:
        path = stats_dir / f"{name}.csv"
        if not path.exists():
            if name in OPTIONAL_TABLES:
                tables[name] = pd.DataFrame(columns=list(REQUIRED_COLUMNS[name]))
                continue
            raise ReportError(f"{path} is missing; the report needs {name}.csv "
                              f"(tables expected in {stats_dir}: {', '.join(REQUIRED_COLUMNS)})")
        tables[name] = _read_table(path, name)
        files.append(path)
        if tables[name].empty and name not in OPTIONAL_TABLES:
            raise ReportError(f"{path} has no rows; the report cannot show {name} without data")
    _name_tasks(tables)
    for name in ("claims", "claim_sequence"):  # a verdict the report cannot colour would be shown wrongly
        bad = sorted(set(tables[name]["verdict"]) - set(VERDICTS))
        if bad:
            raise ReportError(f"{stats_dir / f'{name}.csv'}: verdict values {bad} unknown; accepted: {list(VERDICTS)}")
    metadata: dict[str, Any] = {}
    stats_json = stats_dir / "stats.json"
    if stats_json.exists():
        raw = json.loads(stats_json.read_text())
        if not isinstance(raw, dict):
            raise ReportError(f"{stats_json}: expected a JSON object, found {type(raw).__name__}")
        metadata = dict(raw.get("metadata") or raw.get("meta") or
                        {k: v for k, v in raw.items() if not isinstance(v, (list, dict)) or k == "seeds"})
        files.insert(0, stats_json)
    scenarios, records = scenario_records(stats_dir, metadata.get("files") or [])
    return StatsBundle(stats_dir=stats_dir, tables=tables, metadata=metadata, files=files + records,
                       scenarios=scenarios)


def scenario_records(stats_dir: Path, listed: list[str]) -> tuple[dict[tuple[str, str], dict[str, Any]], list[Path]]:
    """The scenario records among the files the stats stage read (stats.json's ``files``), by (env, scenario), and
    their paths (inputs of the report, hashed with the tables). A listed path relative to the stats job's project
    root is looked for under the root ``stats_dir`` is in (``<root>/results/stats``), else under the working
    directory; a record not found there (statistics copied without the results) is left out."""
    root = stats_dir.parent.parent if stats_dir.parent.name == layout.RESULTS else Path(".")
    found: dict[tuple[str, str], dict[str, Any]] = {}
    paths: list[Path] = []
    for listed_path in listed:
        parsed = layout.parse(listed_path)
        if parsed is None or parsed[0] != "scenario":
            continue
        path = Path(listed_path) if Path(listed_path).is_absolute() else root / listed_path
        path = path if path.is_file() else Path(listed_path)
        if not path.is_file():
            continue
        record = json.loads(path.read_text())
        if isinstance(record, dict) and isinstance(record.get("members"), list):
            found[(str(parsed[1]["env"]), str(parsed[1]["scenario"]))] = record
            paths.append(path)
    return found, paths


def with_member_sets(stats: StatsBundle, families: dict[str, list[str]]) -> StatsBundle:
    """``stats`` with :attr:`StatsBundle.member_sets` from ``families`` (scenario family -> its member sets, as
    :attr:`picker.config.Config.member_sets` gives them); the same bundle when there are none."""
    if not families:
        return stats
    return replace(stats, member_sets={name: family for family, names in families.items() for name in names})


def family_of(stats: StatsBundle, scenario: str) -> str:
    """The scenario family a scenario belongs to: its family for a member set (``similar-s1`` -> ``similar``),
    else the scenario itself. The paper's numbers (paper.csv) are per family: its one similar scenario stands
    beside each of our member sets of the similar rule."""
    return stats.member_sets.get(scenario, scenario)


def family_scenarios(stats: StatsBundle, scenario: str) -> list[str]:
    """The scenarios shown where ``scenario`` would be: every member set of its family (training-seed order), or
    ``[scenario]`` for a scenario that is no member set."""
    family = stats.member_sets.get(scenario)
    return [name for name, f in stats.member_sets.items() if f == family] if family else [scenario]


def confidence(meta: dict[str, Any]) -> float:
    """The coverage of every interval: stats.json's ``confidence``, else (no stats.json) the config schema's default."""
    return float(meta.get("confidence", schema_default("stats.confidence")))


def confidence_percent(meta: dict[str, Any]) -> int:
    """:func:`confidence` as the whole percentage the captions name ("95")."""
    return int(round(100 * confidence(meta)))


def is_missing(value: Any) -> bool:
    """True for NaN, None, pandas NA and empty strings: a cell with nothing to show."""
    if value is None or value is pd.NA or (isinstance(value, str) and value == ""):
        return True
    try:
        return bool(isinstance(value, float) and math.isnan(value))
    except TypeError:
        return False
