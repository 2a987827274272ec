"""Find and read every run the stats stage analyses: pipeline outputs and configured external results."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from picker import layout
from picker.config import Config, with_defaults
from picker.stats import ingest
from picker.stats.ingest import IngestError, Run

EXTERNAL_FORMATS = ("npz", "tidy_csv", "picker_curve", "picker_selections", "final_json")
KINDS = layout.KINDS


@dataclass
class Collection:
    """Everything read: runs, scenario records (env -> scenario -> record), imports and the files read.

    ``imports``: one record per external sub-policy summary (:func:`import_record`), the rows of imports.csv.
    """

    runs: list[Run] = field(default_factory=list)
    scenarios: dict[str, dict[str, dict[str, Any]]] = field(default_factory=dict)
    files: list[str] = field(default_factory=list)
    imports: list[dict[str, Any]] = field(default_factory=list)
    #: one record per diverged run (its failed.json): the rows of failed.csv
    failed: list[dict[str, Any]] = field(default_factory=list)


def label_of(kind: str, scenario: str = "", variant: str = "", term: int | None = None, member: str = "",
             algo: str = "", arch: str = "", name: str = "") -> str:
    """The unique human name of a configuration: "ppo-mlp", "similar/paper/k6", "similar/member-ppo", ..."""
    if kind == "subpolicy":
        return f"{algo}-{arch}"
    if kind == "external":
        return name
    if kind == "picker":
        return f"{scenario}/{variant}/k{term}"
    if kind == "member":
        return f"{scenario}/member-{member}"
    if kind == "random_picker":
        return f"{scenario}/random/k{term}"
    if kind == "random_actions":
        return "random-actions"
    if kind == "oracle":
        return f"{scenario}/oracle"
    raise ValueError(f"kind {kind!r} unknown; accepted: {', '.join(KINDS)}")


def _finite_number(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and bool(np.isfinite(value))


def import_record(path: str | Path, env: str, name: str, summary: dict[str, Any]) -> dict[str, Any]:
    """One row of imports.csv from an external sub-policy's ``summary.json`` (docs/results-layout.md).

    ``measured_mean``/``measured_std`` are the summary's ``final.mean``/``final.std`` (ddof=0 over the
    ``eval_episodes`` deterministic episodes of the re-evaluation); ``expected_return``, ``tolerance``
    (absolute, return units) and ``within_tolerance`` are copied as the import stage wrote them (None when
    no expected return was configured). A summary whose verdict disagrees with its own numbers
    (``|measured_mean - expected_return| <= tolerance``) is refused: the report would flag the wrong import.
    """
    if summary.get("name", name) != name:
        raise IngestError(path, f"summary name {summary.get('name')!r} differs from the folder name {name!r}")
    missing = [k for k in ("algo", "source", "source_sha256", "sb3_version", "final", "eval_episodes",
                           "expected_return", "tolerance", "within_tolerance") if k not in summary]
    if missing:
        raise IngestError(path, f"external summary lacks {missing}; written by `python -m picker imports convert` "
                                f"(fields in docs/results-layout.md, External sub-policies)")
    final = summary["final"]
    if not isinstance(final, dict) or not all(_finite_number(final.get(k)) for k in ("mean", "std")):
        raise IngestError(path, f"'final' is {final!r}; expected {{step, mean, std}} with finite mean and std")
    episodes = summary["eval_episodes"]
    if not isinstance(episodes, int) or isinstance(episodes, bool) or episodes <= 0:
        raise IngestError(path, f"eval_episodes {episodes!r}: expected a positive integer")
    expected, tolerance, within = summary["expected_return"], summary["tolerance"], summary["within_tolerance"]
    if expected is None:
        if within is not None:
            raise IngestError(path, f"within_tolerance is {within!r} but expected_return is null; accepted: null")
    else:
        if not _finite_number(expected) or not _finite_number(tolerance) or tolerance < 0:
            raise IngestError(path, f"expected_return {expected!r} / tolerance {tolerance!r}: expected finite numbers, "
                                    f"tolerance >= 0")
        if not isinstance(within, bool):
            raise IngestError(path, f"within_tolerance {within!r}: expected true or false with an expected_return")
        if within != (abs(float(final["mean"]) - float(expected)) <= float(tolerance)):
            raise IngestError(path, f"within_tolerance {within} contradicts |final.mean {final['mean']} - "
                                    f"expected_return {expected}| <= tolerance {tolerance}")
    return {"env": env, "name": name, "algo": str(summary["algo"]), "source": str(summary["source"]),
            "source_sha256": str(summary["source_sha256"]),
            "sb3_version": None if summary["sb3_version"] is None else str(summary["sb3_version"]),
            "measured_mean": float(final["mean"]), "measured_std": float(final["std"]), "episodes": episodes,
            "expected_return": None if expected is None else float(expected),
            "tolerance": None if tolerance is None else float(tolerance), "within_tolerance": within}


def _scenario_member(collection: Collection, env: str, scenario: str, member: str) -> dict[str, Any]:
    record = collection.scenarios.get(env, {}).get(scenario, {})
    for m in record.get("members", []):
        if m.get("name") == member:
            return m
    return {}


def picker_phase_seconds(summary_path: Path) -> dict[str, float] | None:
    """A picker job's seconds by phase from its ``summary.json`` (written by the same job as final.json);
    None when the file or its timings are absent (a run written by an older version)."""
    if not summary_path.is_file():
        return None
    summary = ingest.read_json(summary_path)
    keys = {"train": "train_seconds", "curve_eval": "curve_eval_seconds", "final_eval": "final_eval_seconds"}
    if not isinstance(summary, dict) or not all(_finite_number(summary.get(k)) for k in keys.values()):
        return None
    return {phase: float(summary[key]) for phase, key in keys.items()}


def picker_has_curve(summary_path: Path) -> bool:
    """Whether a picker job ran curve evaluations: its summary.json ``curve`` (absent, as in older runs: yes)."""
    if not summary_path.is_file():
        return True
    summary = ingest.read_json(summary_path)
    return not (isinstance(summary, dict) and summary.get("curve") is False)


def read_pipeline_file(path: str | Path, collection: Collection) -> None:
    """Read one listed file (and the curve/selection files beside it) into ``collection``."""
    path = Path(path)
    if path.suffix != ".json":  # every record the stats read is JSON; curves and selections are read beside them
        return
    if not path.is_file():
        by_path = layout.parse(path)
        raise IngestError(path, f"missing file (listed as a {by_path[0] if by_path else 'result'} output)")
    # who the run is: its own run record, else its place in the layout (picker.layout.identity)
    record = ingest.read_json(path)
    found = layout.identity(path, record)
    if found is None:  # the resolved config, listed among the inputs
        return
    kind, w = found
    collection.files.append(str(path))
    env = w["env"]
    if kind == "failed":
        missing = [k for k in ("run", "kind", "quantity", "step", "message") if not isinstance(record, dict) or k not in record]
        if missing:
            raise IngestError(path, f"a failed-run record needs {missing} (written by a diverged job)")
        collection.failed.append({"env": env, "kind": str(record["kind"]), "run": str(record["run"]),
                                  "quantity": str(record["quantity"]), "step": int(record["step"]),
                                  "value": str(record.get("value", "")), "message": str(record["message"]),
                                  "path": str(path)})
        return
    if kind == "scenario":
        if not isinstance(record, dict) or not isinstance(record.get("members"), list):
            raise IngestError(path, "missing list 'members' (scenario members with their mean returns)")
        for m in record["members"]:
            if not isinstance(m, dict) or "name" not in m or not np.isfinite(float(m.get("mean", np.nan))):
                raise IngestError(path, f"member record {m!r} needs 'name' and a finite 'mean'")
        collection.scenarios.setdefault(env, {})[w["scenario"]] = record
        return
    if kind in ("subpolicy", "external"):
        summary = record
        if not isinstance(summary, dict):
            raise IngestError(path, "expected a JSON object")
        curve = ingest.read_curve(path.parent)
        if kind == "subpolicy":
            run = Run("pipeline", env, kind, label_of(kind, algo=w["algo"], arch=w["arch"]),
                      algo=w["algo"], arch=w["arch"], seed=int(w["seed"]), curve=curve)
        else:
            collection.imports.append(import_record(path, env, w["name"], summary))
            run = Run("pipeline", env, kind, label_of(kind, name=w["name"]), member=w["name"],
                      algo=str(summary.get("algo", "")), arch=str(summary.get("arch", "")), curve=curve)
        collection.runs.append(run)
        return
    returns, lengths, record = ingest.final_episodes(path, record)
    term = int(w["term"]) if "term" in w else None
    scenario = w.get("scenario", "")
    run = Run("pipeline", env, kind, "", scenario=scenario, variant=w.get("variant", ""), term=term,
              member=w.get("member", ""), seed=int(w["seed"]), final_returns=returns, final_lengths=lengths)
    run.label = label_of(kind, scenario=scenario, variant=run.variant, term=term, member=run.member)
    run.condition_match = ingest.condition_match(path, record, returns.size)
    if kind == "picker":
        run.curve = ingest.read_curve(path.parent, points_expected=picker_has_curve(path.parent / "summary.json"))
        run.selections = ingest.read_selections_csv(path.parent / "selections.csv")
        run.final_episode_selections = ingest.episode_selections(path, record, returns.size)
        run.phase_seconds = picker_phase_seconds(path.parent / "summary.json")
    if kind in ("picker", "oracle"):
        run.trace = ingest.read_trace(path.parent / "trace.npz")
    collection.runs.append(run)


def _fill_member_algos(collection: Collection) -> None:
    for run in collection.runs:
        if run.kind == "member" and not run.algo:
            record = _scenario_member(collection, run.env, run.scenario, run.member)
            run.algo, run.arch = str(record.get("algo", "")), str(record.get("arch", ""))


def discover(results: str | Path, config: Config) -> list[Path]:
    """The existing result files of the configured envs, seeds, algos, archs, scenarios, variants and terms.

    Sub-policies are matched against ``seeds``; pickers and baselines against ``picker.seeds`` (default ``seeds``).
    """
    results = Path(results)
    allowed: dict[str, set[Any]] = {
        "env": set(config.envs), "algo": set(config.algos), "arch": set(config.archs),
        "scenario": set(config.scenarios), "variant": set(config.variants), "term": set(config.terms),
        "name": {e["name"] for e in config.external_entries},
    }
    found = []
    for path in sorted(results.glob("**/*.json")):
        c = layout.parse(path.relative_to(results))
        if not c:
            continue
        seeds = set(config.seeds) if c[0] == "subpolicy" else set(config.picker_seeds)
        if all((v in seeds) if k == "seed" else (v in allowed[k]) for k, v in c[1].items() if k in allowed or k == "seed"):
            found.append(path)
    return found


def read_external_results(section: dict[str, Any] | None, collection: Collection, base: Path) -> None:
    """Read the ``external_results`` config section: runs in foreign layouts, and scenario member rewards."""
    if not section:
        return
    section = with_defaults("external_results", section)
    for i, entry in enumerate(section.get("scenarios") or []):
        where = f"external_results.scenarios[{i}]"
        for key in ("env", "name", "members"):
            if key not in entry:
                raise IngestError(where, f"missing key {key!r}")
        members = [{"name": str(k), "mean": float(v)} for k, v in dict(entry["members"]).items()]
        collection.scenarios.setdefault(entry["env"], {})[entry["name"]] = {
            "name": entry["name"], "rule": entry.get("rule", entry["name"]), "members": members}
    merged: dict[tuple, Run] = {}
    for i, entry in enumerate(section.get("runs") or []):
        where = f"external_results.runs[{i}]"
        fmt, kind = entry.get("format"), entry.get("kind")
        if fmt not in EXTERNAL_FORMATS:
            raise IngestError(where, f"format {fmt!r} unknown; accepted: {', '.join(EXTERNAL_FORMATS)}")
        if kind not in KINDS:
            raise IngestError(where, f"kind {kind!r} unknown; accepted: {', '.join(KINDS)}")
        for key in ("path", "env"):
            if key not in entry:
                raise IngestError(where, f"missing key {key!r}")
        path = Path(entry["path"])
        path = path if path.is_absolute() else base / path
        source = str(entry["source"])
        term = int(entry["term"]) if entry.get("term") is not None else None
        seed = int(entry["seed"])
        key = (source, entry["env"], kind, entry.get("scenario", ""), entry.get("variant", ""), term,
               entry.get("member", ""), entry.get("algo", ""), entry.get("arch", ""), seed)
        run = merged.get(key)
        if run is None:
            run = Run(source, entry["env"], kind, str(entry.get("label") or ""), scenario=key[3], variant=key[4],
                      term=term, member=key[6], algo=key[7], arch=key[8], seed=seed)
            run.label = run.label or label_of(kind, scenario=run.scenario, variant=run.variant, term=term,
                                              member=run.member, algo=run.algo, arch=run.arch, name=run.member or source)
            merged[key] = run
            collection.runs.append(run)
        collection.files.append(str(path))
        if fmt == "npz":
            run.curve = ingest.read_evaluations_npz(path)
        elif fmt == "tidy_csv":
            run.curve = ingest.read_evaluations_csv(path)
        elif fmt == "picker_curve":
            run.curve = ingest.read_picker_curve_csv(path, int(entry["steps_per_index"]),
                                                     entry["episodes_per_point"])
        elif fmt == "final_json":
            run.final_returns, run.final_lengths, _ = ingest.read_final_json(path)
        else:
            counts = ingest.read_picker_selections_csv(path)
            rows = [{"phase": "train", "step": float(entry.get("step", np.nan)), "member": m,
                     "decisions": np.nan, "env_steps": float(c)} for m, c in counts.items()]
            run.selections = pd.DataFrame(rows)


def collect(files: list[str | Path], external_results: dict[str, Any] | None = None,
            base: str | Path = ".") -> Collection:
    """Read the listed pipeline files (scenarios first) and the external results into one Collection."""
    collection = Collection()
    # the stats rule passes external_results' files among its inputs: those are read by their entry only
    external_paths = {(Path(base) / e["path"]).resolve() for e in ((external_results or {}).get("runs") or [])
                      if "path" in e}
    files = [f for f in files if Path(f).resolve() not in external_paths]
    ordered = sorted(files, key=lambda p: 0 if (layout.parse(p) or ("",))[0] == "scenario" else 1)
    for path in ordered:
        read_pipeline_file(path, collection)
    read_external_results(external_results, collection, Path(base))
    _fill_member_algos(collection)
    return collection
