"""Compare the result tables of two runs of the DAG (e.g. local vs SLURM): determinism across executors.

    python tests/cluster/compare_results.py LOCAL_ROOT SLURM_ROOT [--json OUT] [--models]

(``python -m picker verify`` compares one rerun job's outputs with the same rules.)

Both roots are project roots holding ``results/``. Compared, file by file, under ``results/``
(``results/report/`` excepted: rendered documents embed dates):

- ``*.csv`` byte for byte; if the bytes differ, the table is parsed and compared again with
  wall-time columns dropped (a column whose name is a timing name, see :func:`is_timing_key`);
- ``*.json`` as parsed values with timing keys dropped at every depth, each run's absolute
  project root in a string read as ``<root>`` (``results/config.json`` records file paths);
- ``*.npz`` array by array: same names, dtypes, shapes and exactly equal values.

Model files (``*.zip``, ``*.pt``) are compared only with ``--models``, byte for byte: checkpoints are
written byte-stable (``picker.io.stable_zip``: fixed entry times and order), so equal bytes mean equal
weights. Without it their effect is still in the tables: every evaluation return a checkpoint produces
is in ``evaluations.csv``.

Exit status 0 when both runs hold the same set of such files and all are equal, 1 otherwise,
2 for bad arguments (a root without ``results/``, or no comparable file at all).
"""

from __future__ import annotations

import argparse
import hashlib
import io
import json
import sys
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from picker.io import sha256_file, write_json

#: Keys that measure time or speed, not results: wall/train/eval seconds, throughput.
TIMING_KEYS = frozenset({"wall_s", "train_s", "eval_s", "train_fps", "fps", "env_steps_per_s", "steps_per_s",
                         "seconds", "elapsed_s", "cpu_time", "max_rss", "curve_eval_share"})
#: Suffixes that mark the same kind of key in stages that name theirs differently.
TIMING_SUFFIXES = ("_wall_s", "_seconds", "_per_s", "_fps")
COMPARED_SUFFIXES = (".csv", ".json", ".npz")
MODEL_SUFFIXES = (".zip", ".pt")
SKIPPED_DIRS = ("report",)


def is_timing_key(key: str) -> bool:
    """Whether a JSON key or CSV column holds a wall time or a throughput (ignored when comparing)."""
    return key in TIMING_KEYS or key.endswith(TIMING_SUFFIXES)


def strip_timing(value: Any, dropped: set[str]) -> Any:
    """``value`` with every timing key removed at every depth; names of removed keys go to ``dropped``."""
    if isinstance(value, dict):
        out = {}
        for key, item in value.items():
            if is_timing_key(str(key)):
                dropped.add(str(key))
            else:
                out[key] = strip_timing(item, dropped)
        return out
    if isinstance(value, list):
        return [strip_timing(item, dropped) for item in value]
    return value


def first_difference(a: Any, b: Any, where: str = "") -> str | None:
    """Path and values of the first place two parsed JSON values differ, or None if equal."""
    if isinstance(a, dict) and isinstance(b, dict):
        for key in sorted(set(a) | set(b), key=str):
            if key not in a or key not in b:
                return f"{where}/{key}: only in {'second' if key not in a else 'first'}"
            diff = first_difference(a[key], b[key], f"{where}/{key}")
            if diff:
                return diff
        return None
    if isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            return f"{where}: lengths {len(a)} != {len(b)}"
        for index, (x, y) in enumerate(zip(a, b)):
            diff = first_difference(x, y, f"{where}[{index}]")
            if diff:
                return diff
        return None
    # Python's == on floats parsed from JSON is exact: the same bits printed give the same number.
    return None if (type(a) is type(b) and a == b) else f"{where or '/'}: {a!r} != {b!r}"


def compare_csv(a: Path, b: Path, dropped: set[str]) -> str | None:
    """None if the CSVs are byte-identical, or identical once timing columns are dropped."""
    raw_a, raw_b = a.read_bytes(), b.read_bytes()
    if raw_a == raw_b:
        return None
    table_a = pd.read_csv(io.BytesIO(raw_a), dtype=str, keep_default_na=False)
    table_b = pd.read_csv(io.BytesIO(raw_b), dtype=str, keep_default_na=False)
    timing = [c for c in table_a.columns if is_timing_key(str(c))]
    if not timing or list(table_a.columns) != list(table_b.columns):
        return _first_line_difference(raw_a, raw_b)
    dropped.update(timing)
    if table_a.drop(columns=timing).equals(table_b.drop(columns=timing)):
        return None
    return _first_line_difference(raw_a, raw_b) + f" (also after dropping timing columns {timing})"


def _first_line_difference(raw_a: bytes, raw_b: bytes) -> str:
    lines_a, lines_b = raw_a.decode(errors="replace").splitlines(), raw_b.decode(errors="replace").splitlines()
    for number, (x, y) in enumerate(zip(lines_a, lines_b), start=1):
        if x != y:
            return f"line {number}: {x!r} != {y!r}"
    return f"line counts {len(lines_a)} != {len(lines_b)}"


def compare_json(a: Path, b: Path, dropped: set[str], roots: tuple[Path, Path] | None = None) -> str | None:
    """None if the JSON documents are equal once timing keys are dropped and each run's own
    absolute project root (``roots``) in a string reads ``<root>``: where a run lives is not a result."""
    return first_difference(json_value(a, roots[0] if roots else None, dropped),
                            json_value(b, roots[1] if roots else None, dropped))


def json_value(path: Path, root: Path | None, dropped: set[str]) -> Any:
    """A JSON result as compared: parsed, timing keys dropped (their names go to ``dropped``), the run's own absolute
    project root ``root`` in a string read as ``<root>``."""
    text = path.read_text()
    if root is not None:
        text = text.replace(json.dumps(str(root.resolve()))[1:-1], "<root>")
    return strip_timing(json.loads(text), dropped)


def compare_npz(a: Path, b: Path) -> str | None:
    """None if both archives hold the same arrays (names, dtypes, shapes, values; NaN equals NaN)."""
    with np.load(a, allow_pickle=False) as npz_a, np.load(b, allow_pickle=False) as npz_b:
        if sorted(npz_a.files) != sorted(npz_b.files):
            return f"arrays {sorted(npz_a.files)} != {sorted(npz_b.files)}"
        for name in sorted(npz_a.files):
            x, y = npz_a[name], npz_b[name]
            if x.dtype != y.dtype or x.shape != y.shape:
                return f"{name}: {x.dtype}{x.shape} != {y.dtype}{y.shape}"
            if not np.array_equal(x, y, equal_nan=x.dtype.kind in "fc"):
                index = tuple(int(i) for i in np.argwhere(x != y)[0]) if x.ndim else ()
                return f"{name}{list(index)}: {x[index]!r} != {y[index]!r}"
    return None


def compare_bytes(a: Path, b: Path) -> str | None:
    """None if the two files hold the same bytes (model files: byte-stable by construction)."""
    if sha256_file(a) == sha256_file(b):
        return None
    return f"sha256 {sha256_file(a)[:16]} != {sha256_file(b)[:16]} ({a.stat().st_size} and {b.stat().st_size} bytes)"


def compare_file(a: Path, b: Path, dropped: set[str], roots: tuple[Path, Path] | None = None) -> str | None:
    """None if two result files are equal by the rules of their kind (the module docstring), else the first
    difference; timing keys dropped go to ``dropped``."""
    if a.suffix == ".csv":
        return compare_csv(a, b, dropped)
    if a.suffix == ".json":
        return compare_json(a, b, dropped, roots)
    if a.suffix in MODEL_SUFFIXES:
        return compare_bytes(a, b)
    return compare_npz(a, b)


def comparable_files(root: Path, models: bool = False) -> set[str]:
    """Paths (relative to ``root``) of the result tables under ``root/results`` (and model files if ``models``)."""
    results = root / "results"
    suffixes = COMPARED_SUFFIXES + (MODEL_SUFFIXES if models else ())
    found = set()
    for path in results.rglob("*"):
        rel = path.relative_to(results)
        if path.is_file() and path.suffix in suffixes and rel.parts[0] not in SKIPPED_DIRS:
            found.add(str(Path("results") / rel))
    return found


#: never in a digest: the run's input record, whose ``reproducibility`` and ``versions`` describe the machine
#: and the environment it ran in (``verify --digest`` prints the config's own sha256 beside the digest)
DIGEST_SKIPPED = ("results/config.json",)


def canonical_bytes(path: Path, root: Path | None = None) -> bytes:
    """A result file's content as :func:`compare_file` compares it, as bytes: equal bytes exactly when
    ``compare_file`` finds two files equal. CSV: its bytes, or with timing columns dropped (parsed as text, so
    no number is reprinted); JSON: the parsed value with timing keys dropped and ``root`` read as ``<root>``,
    dumped with sorted keys; npz: each array's name, dtype, shape and bytes in name order; model files: bytes."""
    if path.suffix == ".csv":
        raw = path.read_bytes()
        table = pd.read_csv(io.BytesIO(raw), dtype=str, keep_default_na=False)
        timing = [c for c in table.columns if is_timing_key(str(c))]
        return table.drop(columns=timing).to_csv(index=False).encode() if timing else raw
    if path.suffix == ".json":
        return json.dumps(json_value(path, root, set()), sort_keys=True, separators=(",", ":")).encode()
    if path.suffix in MODEL_SUFFIXES:
        return path.read_bytes()
    parts = []
    with np.load(path, allow_pickle=False) as npz:
        for name in sorted(npz.files):
            array = np.ascontiguousarray(npz[name])
            parts.append(f"{name}|{array.dtype.str}|{array.shape}|".encode() + array.tobytes())
    return b"\0".join(parts)


def run_digest(root: Path, under: str = "") -> tuple[str, dict[str, str]]:
    """(digest, {file: sha256}) of a run's result files under ``root/results`` (``under``: only those whose path
    starts with it, e.g. ``results/Pendulum-v1/``): every table and model file :func:`compare_runs` compares with
    ``models``, each by :func:`canonical_bytes`, except :data:`DIGEST_SKIPPED`. The digest is the sha256 of the
    ``"<sha256>  <path>"`` lines in path order, so two runs have the same digest exactly when ``compare_runs``
    (with ``--models``) finds every file of theirs equal."""
    files = sorted(rel for rel in comparable_files(root, models=True)
                   if rel not in DIGEST_SKIPPED and rel.startswith(under))
    shas = {rel: hashlib.sha256(canonical_bytes(root / rel, root)).hexdigest() for rel in files}
    lines = "".join(f"{sha}  {rel}\n" for rel, sha in shas.items())
    return hashlib.sha256(lines.encode()).hexdigest(), shas


@dataclass
class Comparison:
    """Outcome of comparing two runs; ``identical`` counts files equal after the stated exclusions."""

    compared: int = 0
    identical: int = 0
    by_kind: dict[str, int] = field(default_factory=dict)
    only_first: list[str] = field(default_factory=list)
    only_second: list[str] = field(default_factory=list)
    differences: dict[str, str] = field(default_factory=dict)
    ignored_keys: list[str] = field(default_factory=list)
    stats_tables: int = 0

    @property
    def ok(self) -> bool:
        return self.compared > 0 and not (self.only_first or self.only_second or self.differences)


def compare_runs(first: Path, second: Path, models: bool = False) -> Comparison:
    """Compare every result table (and with ``models`` every model file) of two project roots (see the module
    docstring for the rules)."""
    for root in (first, second):
        if not (root / "results").is_dir():
            raise FileNotFoundError(f"{root}: no results/ folder; expected a project root after a DAG run")
    files_a, files_b = comparable_files(first, models), comparable_files(second, models)
    out = Comparison(only_first=sorted(files_a - files_b), only_second=sorted(files_b - files_a))
    dropped: set[str] = set()
    for rel in sorted(files_a & files_b):
        a, b = first / rel, second / rel
        kind = a.suffix.lstrip(".")
        diff = compare_file(a, b, dropped, (first, second))
        out.compared += 1
        out.by_kind[kind] = out.by_kind.get(kind, 0) + 1
        out.stats_tables += rel.startswith("results/stats/")
        if diff is None:
            out.identical += 1
        else:
            out.differences[rel] = diff
    out.ignored_keys = sorted(dropped)
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("first", type=Path, help="project root of the first run (e.g. the local run)")
    parser.add_argument("second", type=Path, help="project root of the second run (e.g. the SLURM run)")
    parser.add_argument("--json", type=Path, help="also write the comparison here as JSON")
    parser.add_argument("--models", action="store_true", help="also compare model files (*.zip, *.pt) byte for byte")
    args = parser.parse_args(argv)
    try:
        result = compare_runs(args.first, args.second, args.models)
    except FileNotFoundError as exc:
        print(f"compare: {exc}", file=sys.stderr)
        return 2
    if result.compared == 0 and not (result.only_first or result.only_second):
        print(f"compare: no result tables (*.csv, *.json, *.npz) under {args.first}/results and "
              f"{args.second}/results", file=sys.stderr)
        return 2
    kinds = ", ".join(f"{n} {k}" for k, n in sorted(result.by_kind.items()))
    print(f"compare: {result.identical}/{result.compared} result files identical ({kinds}; "
          f"{result.stats_tables} under results/stats)")
    print(f"compare: ignored timing keys/columns: {', '.join(result.ignored_keys) or 'none'}")
    for rel in result.only_first:
        print(f"compare: only in {args.first}: {rel}")
    for rel in result.only_second:
        print(f"compare: only in {args.second}: {rel}")
    for rel, diff in result.differences.items():
        print(f"compare: DIFFERS {rel}: {diff}")
    if args.json:
        write_json(args.json, asdict(result) | {"ok": result.ok})
    return 0 if result.ok else 1


if __name__ == "__main__":
    sys.exit(main())
