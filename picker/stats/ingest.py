"""Ingest adapters: every result layout the stats stage reads, into one tidy run record.

Adapters (each raises :class:`IngestError` naming the file and the problem):

- :func:`read_evaluations_npz` -- our ``evaluations.npz`` and SB3 / rl-baselines3-zoo's
  ``EvalCallback`` file (``timesteps`` (n_eval,), ``results`` (n_eval, n_episodes), optional
  ``ep_lengths`` (n_eval, n_episodes)).
- :func:`read_evaluations_csv` -- our tidy ``evaluations.csv`` (``step,eval_index,episode,return,length``).
- :func:`read_picker_curve_csv` -- the original Picker code's curves ``index,mean,std`` (index =
  training episode; only mean/std per point, no episodes).
- :func:`read_picker_selections_csv` -- the original Picker code's selection counts: one header
  row of member names and one row of environment-step counts.
- :func:`read_final_json`, :func:`read_selections_csv`, :func:`read_json` -- our final
  evaluations, picker selection counts and summaries / scenarios.

The common record is :class:`Run`: its curve is a list of :class:`CurvePoint` (mean, std and
episode count per evaluation point, plus the episode returns when the source has them).
"""

from __future__ import annotations

import csv
import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd


class IngestError(ValueError):
    """A result file that cannot be read; the message starts with the file's path."""

    def __init__(self, path: str | Path, problem: str) -> None:
        super().__init__(f"{path}: {problem}")
        self.path = str(path)
        self.problem = problem


@dataclass
class CurvePoint:
    """One evaluation point of a learning curve.

    ``mean``/``std`` (ddof=0) are over the point's episodes; ``returns``/``lengths`` are the
    episodes themselves when the source has them (None for the original Picker CSVs).
    """

    step: int
    eval_index: int
    mean: float
    std: float
    n_episodes: int | None
    returns: np.ndarray | None = None
    lengths: np.ndarray | None = None


@dataclass
class Run:
    """One run (one config x one seed) of one kind, with whatever evaluations it has."""

    source: str
    env: str
    kind: str
    label: str
    scenario: str = ""
    variant: str = ""
    term: int | None = None
    member: str = ""
    algo: str = ""
    arch: str = ""
    seed: int | None = None
    curve: list[CurvePoint] = field(default_factory=list)
    final_returns: np.ndarray | None = None
    final_lengths: np.ndarray | None = None
    #: rows phase,step,member,decisions,env_steps (pickers only)
    selections: pd.DataFrame | None = None
    #: (final episodes, members) env steps per member in each final-evaluation episode (pickers; None if not recorded)
    final_episode_selections: pd.DataFrame | None = None
    #: seconds of a pipeline picker job by phase: train, curve_eval, final_eval (its summary.json; None otherwise)
    phase_seconds: dict[str, float] | None = None
    #: (final episodes,) share of each episode's env steps whose member was its condition's (switching envs only)
    condition_match: np.ndarray | None = None
    #: a picker's traced final episodes (trace.npz, :func:`read_trace`; None when it has none)
    trace: dict[str, np.ndarray] | None = None

    def keys(self) -> dict[str, Any]:
        """The identifying columns shared by every table."""
        return {"source": self.source, "env": self.env, "kind": self.kind, "scenario": self.scenario,
                "variant": self.variant, "term": self.term, "member": self.member, "algo": self.algo,
                "arch": self.arch, "seed": self.seed}


def _finite(path: Path, name: str, values: np.ndarray) -> None:
    if not np.all(np.isfinite(values)):
        bad = np.argwhere(~np.isfinite(values))[0].tolist()
        raise IngestError(path, f"{name} has a NaN or infinite value (first at index {bad})")


def read_json(path: str | Path) -> Any:
    """Parse a JSON file; a missing or malformed file raises IngestError."""
    path = Path(path)
    if not path.is_file():
        raise IngestError(path, "missing file")
    try:
        return json.loads(path.read_text())
    except json.JSONDecodeError as exc:
        raise IngestError(path, f"malformed JSON ({exc})") from exc


def read_evaluations_npz(path: str | Path, points_expected: bool = True) -> list[CurvePoint]:
    """Our / SB3 / zoo ``evaluations.npz`` -> one CurvePoint per evaluation (std ddof=0 over its episodes).

    ``points_expected`` False: a run made without curve evaluations (a picker seed past ``picker.curve_seeds``,
    its summary.json ``curve: false``), whose file holds no points by design; empty is an error otherwise."""
    path = Path(path)
    if not path.is_file():
        raise IngestError(path, "missing file")
    try:
        with np.load(path, allow_pickle=False) as data:
            arrays = {k: np.asarray(data[k]) for k in data.files}
    except Exception as exc:  # zip / format errors come in many types
        raise IngestError(path, f"not a readable .npz, truncated or damaged ({type(exc).__name__}: {exc})") from exc
    for key in ("timesteps", "results"):
        if key not in arrays:
            raise IngestError(path, f"missing array {key!r}; found {sorted(arrays)}; expected timesteps, results[, ep_lengths]")
    steps = arrays["timesteps"].reshape(-1)
    results = arrays["results"]
    if results.ndim == 1:
        results = results[:, None]
    if results.ndim != 2 or results.shape[0] != steps.size:
        raise IngestError(path, f"results has shape {results.shape}; expected (n_eval={steps.size}, n_episodes)")
    if steps.size == 0 and not points_expected:
        return []
    if steps.size == 0 or results.shape[1] == 0:
        raise IngestError(path, "empty: no evaluation points or no episodes")
    _finite(path, "timesteps", steps.astype(np.float64))
    _finite(path, "results", results.astype(np.float64))
    lengths = arrays.get("ep_lengths")
    if lengths is not None:
        lengths = lengths.reshape(results.shape) if lengths.size == results.size else None
        if lengths is None:
            raise IngestError(path, f"ep_lengths has shape {arrays['ep_lengths'].shape}; expected {results.shape}")
    return [
        CurvePoint(int(steps[i]), i, float(results[i].mean()), float(results[i].std()), int(results.shape[1]),
                   results[i].astype(np.float64), None if lengths is None else lengths[i].astype(np.int64))
        for i in range(steps.size)
    ]


def _read_csv(path: Path, required: list[str]) -> pd.DataFrame:
    if not path.is_file():
        raise IngestError(path, "missing file")
    with open(path, newline="") as handle:
        rows = [row for row in csv.reader(handle) if row]
    if rows:
        for number, row in enumerate(rows[1:], start=2):
            if len(row) != len(rows[0]):
                raise IngestError(path, f"ragged rows: line {number} has {len(row)} fields, the header {len(rows[0])}")
    try:
        frame = pd.read_csv(path)
    except pd.errors.EmptyDataError as exc:
        raise IngestError(path, "empty file") from exc
    except pd.errors.ParserError as exc:
        raise IngestError(path, f"ragged or malformed rows ({exc})") from exc
    frame.columns = [str(c).strip() for c in frame.columns]
    missing = [c for c in required if c not in frame.columns]
    if missing:
        raise IngestError(path, f"missing column(s) {missing}; found {list(frame.columns)}; expected {required}")
    if frame.empty:
        raise IngestError(path, "no data rows")
    return frame


def _numeric(path: Path, frame: pd.DataFrame, columns: list[str]) -> pd.DataFrame:
    for col in columns:
        values = pd.to_numeric(frame[col], errors="coerce")
        bad = values.isna() | ~np.isfinite(values.astype(float))
        if bad.any():
            row = int(np.flatnonzero(bad.to_numpy())[0])
            raise IngestError(path, f"column {col!r} has a missing, NaN or non-numeric value at data row {row + 1} "
                                    f"({frame[col].iloc[row]!r}); rows may be ragged")
        frame[col] = values
    return frame


def read_evaluations_csv(path: str | Path) -> list[CurvePoint]:
    """Our tidy ``evaluations.csv`` (``step,eval_index,episode,return,length``, one row per episode)."""
    path = Path(path)
    cols = ["step", "eval_index", "episode", "return", "length"]
    frame = _numeric(path, _read_csv(path, cols), cols)
    points = []
    for (eval_index, step), group in frame.groupby(["eval_index", "step"], sort=True):
        returns = group.sort_values("episode")["return"].to_numpy(np.float64)
        lengths = group.sort_values("episode")["length"].to_numpy(np.int64)
        points.append(CurvePoint(int(step), int(eval_index), float(returns.mean()), float(returns.std()),
                                 int(returns.size), returns, lengths))
    return points


def read_picker_curve_csv(path: str | Path, steps_per_index: int = 1000, n_episodes: int | None = 5) -> list[CurvePoint]:
    """The original Picker code's curve CSV ``index,mean,std``; ``step = index * steps_per_index``.

    ``index`` is the training episode (2, 4, ..., 100; 1000-step episodes on AntBulletEnv-v0);
    ``n_episodes`` is how many episodes each point averaged (5 in the published runs, NOTES.md).
    """
    path = Path(path)
    cols = ["index", "mean", "std"]
    frame = _numeric(path, _read_csv(path, cols), cols)
    if (frame["std"] < 0).any():
        raise IngestError(path, "column 'std' has a negative value")
    return [CurvePoint(int(round(r["index"] * steps_per_index)), i, float(r["mean"]), float(r["std"]), n_episodes)
            for i, (_, r) in enumerate(frame.iterrows())]


def read_picker_selections_csv(path: str | Path) -> dict[str, int]:
    """The original Picker code's selection counts: header ``ppo,trpo,sac``, one row of env-step counts."""
    path = Path(path)
    if not path.is_file():
        raise IngestError(path, "missing file")
    lines = [ln.strip() for ln in path.read_text().splitlines() if ln.strip()]
    if not lines:
        raise IngestError(path, "empty file")
    if len(lines) != 2:
        raise IngestError(path, f"expected one header row of member names and one row of counts, found {len(lines)} rows")
    header = [h.strip() for h in lines[0].split(",")]
    values = [v.strip() for v in lines[1].split(",")]
    if len(header) != len(values):
        raise IngestError(path, f"ragged rows: {len(header)} member names but {len(values)} counts")
    if len(set(header)) != len(header) or any(not h for h in header):
        raise IngestError(path, f"member names {header} must be unique and non-empty")
    counts = {}
    for name, value in zip(header, values):
        try:
            number = float(value)
        except ValueError:
            raise IngestError(path, f"count of {name!r} is {value!r}, not a number") from None
        if not np.isfinite(number) or number < 0 or number != int(number):
            raise IngestError(path, f"count of {name!r} is {value!r}; counts must be non-negative integers")
        counts[name] = int(number)
    return counts


def read_final_json(path: str | Path) -> tuple[np.ndarray, np.ndarray | None, dict[str, Any]]:
    """A ``final.json`` -> (returns (n,), lengths (n,) or None, the whole record)."""
    return final_episodes(path, read_json(path))


def final_episodes(path: str | Path, record: Any) -> tuple[np.ndarray, np.ndarray | None, dict[str, Any]]:
    """A ``final.json`` record already read from ``path`` -> (returns (n,), lengths (n,) or None, the record)."""
    path = Path(path)
    if not isinstance(record, dict) or "returns" not in record:
        raise IngestError(path, "missing key 'returns' (final evaluation episode returns)")
    try:
        returns = np.asarray(record["returns"], dtype=np.float64).reshape(-1)
    except (TypeError, ValueError) as exc:
        raise IngestError(path, f"'returns' is not a list of numbers ({exc})") from exc
    if returns.size == 0:
        raise IngestError(path, "'returns' is empty")
    _finite(path, "returns", returns)
    lengths = record.get("lengths")
    if lengths is not None:
        lengths = np.asarray(lengths, dtype=np.float64).reshape(-1)
        if lengths.size != returns.size:
            raise IngestError(path, f"'lengths' has {lengths.size} entries but 'returns' has {returns.size}")
        lengths = lengths.astype(np.int64)
    return returns, lengths, record


def condition_match(path: str | Path, record: dict[str, Any], n_episodes: int) -> np.ndarray | None:
    """``final.json``'s ``condition_match`` (one share in [0, 1] per episode) or None when it has none."""
    values = record.get("condition_match")
    if values is None:
        return None
    try:
        match = np.asarray(values, dtype=np.float64).reshape(-1)
    except (TypeError, ValueError) as exc:
        raise IngestError(path, f"'condition_match' is not a list of numbers ({exc})") from exc
    if match.size != n_episodes or not np.all((match >= 0) & (match <= 1)):
        raise IngestError(path, f"'condition_match' needs one share in [0, 1] per episode ({n_episodes}); "
                                f"got {match.tolist()}")
    return match


def episode_selections(path: str | Path, record: dict[str, Any], n_episodes: int) -> pd.DataFrame | None:
    """``final.json``'s ``episode_selections`` (one {member: env steps} per episode) as a (episodes, members)
    frame; None when the record has none (written before it was recorded, or by a baseline without selections)."""
    rows = record.get("episode_selections")
    if rows is None:
        return None
    if not isinstance(rows, list) or len(rows) != n_episodes or not all(isinstance(r, dict) for r in rows):
        raise IngestError(path, f"'episode_selections' must be a list of {n_episodes} {{member: env steps}} objects "
                                f"(one per episode of 'returns')")
    frame = pd.DataFrame(rows)
    if frame.isna().any().any() or list(frame.columns) != list(rows[0]):
        raise IngestError(path, "'episode_selections' rows must all name the same members")
    values = frame.to_numpy(dtype=np.float64)
    if not np.all(np.isfinite(values)) or (values < 0).any():
        raise IngestError(path, "'episode_selections' has a negative or non-finite count")
    return frame.astype(np.int64)


def read_selections_csv(path: str | Path) -> pd.DataFrame:
    """A picker's ``selections.csv`` (``phase,step,member,decisions,env_steps``)."""
    path = Path(path)
    frame = _read_csv(path, ["phase", "step", "member", "decisions", "env_steps"])
    frame = _numeric(path, frame, ["step", "decisions", "env_steps"])
    bad = sorted(set(frame["phase"].astype(str)) - {"train", "eval", "final"})
    if bad:
        raise IngestError(path, f"column 'phase' has {bad}; accepted: train, eval, final")
    if (frame[["decisions", "env_steps"]] < 0).any().any():
        raise IngestError(path, "negative selection counts")
    frame["member"] = frame["member"].astype(str)
    return frame[["phase", "step", "member", "decisions", "env_steps"]].copy()


#: the arrays a picker's trace.npz holds (picker.pickers.learner.TRACE_ARRAYS, and the run's member names)
TRACE_KEYS = ("members", "step_episode", "step_member", "step_reward", "step_condition", "step_decision",
              "decision_episode", "decision_step", "decision_q")


def read_trace(path: str | Path) -> dict[str, np.ndarray] | None:
    """A picker's ``trace.npz`` (its traced final episodes step by step), or None when the run has none (a run made
    before traces were recorded); a damaged or inconsistent file raises IngestError naming it."""
    path = Path(path)
    if not path.is_file():
        return None
    try:
        with np.load(path, allow_pickle=False) as data:
            arrays = {k: np.asarray(data[k]) for k in data.files}
    except Exception as exc:  # zip / format errors come in many types
        raise IngestError(path, f"not a readable .npz, truncated or damaged ({type(exc).__name__}: {exc})") from exc
    missing = [k for k in TRACE_KEYS if k not in arrays]
    if missing:
        raise IngestError(path, f"missing arrays {missing}; expected {', '.join(TRACE_KEYS)} (picker/pickers/train.py)")
    n_steps, n_members = arrays["step_member"].size, arrays["members"].size
    if any(arrays[k].size != n_steps for k in ("step_episode", "step_reward", "step_condition", "step_decision")):
        raise IngestError(path, "the step_* arrays differ in length")
    if arrays["decision_q"].shape != (arrays["decision_step"].size, n_members):
        raise IngestError(path, f"decision_q has shape {arrays['decision_q'].shape}; expected "
                                f"({arrays['decision_step'].size}, {n_members}) (decisions, members)")
    if n_steps and not (0 <= arrays["step_member"].min() and arrays["step_member"].max() < n_members):
        raise IngestError(path, f"step_member indexes outside the {n_members} members")
    return arrays


def read_curve(directory: str | Path, points_expected: bool = True) -> list[CurvePoint]:
    """The curve in a run folder: ``evaluations.npz``, or ``evaluations.csv`` when only that exists."""
    directory = Path(directory)
    if (directory / "evaluations.npz").is_file() or not (directory / "evaluations.csv").is_file():
        return read_evaluations_npz(directory / "evaluations.npz", points_expected)
    return read_evaluations_csv(directory / "evaluations.csv")
