"""Scenarios: which checkpoint of which sub-policy each picker member is.

Rules (config ``scenarios: {name: {rule: ..., ...}}``):

* ``similar`` (paper Fig. 5/6): target = the lowest of the algorithms' best returns; each algo
  contributes the checkpoint (over every arch, seed and step) whose mean return is closest to it.
* ``differ`` (paper Fig. 4, ``fractions: [f_1, ..]``): the algorithm with the highest best return
  contributes its best checkpoint (return ``lead``); the others, in descending order of their best,
  contribute the checkpoint closest to ``f_i * lead``.
* ``fixed`` (``members: [names]``): external sub-policies, each with a one-checkpoint summary.

Ties are broken by (algo, arch, seed, step) order so the choice is deterministic.
Output: ``results/{env}/scenarios/{scenario}.json`` (docs/results-layout.md).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import Any

import numpy as np

from picker.io import read_json, write_json

RULES = ("similar", "differ", "fixed")


class ScenarioError(ValueError):
    """A scenario that cannot be built; the message names the input and what is accepted."""


def _checkpoint_returns(summary_path: Path, step: int) -> list[float]:
    """The evaluation returns of the checkpoint at ``step``, from evaluations.npz beside the summary."""
    npz = summary_path.parent / "evaluations.npz"
    if not npz.is_file():
        return []
    with np.load(npz, allow_pickle=False) as data:
        rows = np.flatnonzero(np.asarray(data["timesteps"]) == step)
        return [float(x) for x in data["results"][rows[-1]]] if rows.size else []


def candidates(summary_paths: list[str | Path], source: str = "trained", name: str | None = None) -> list[dict[str, Any]]:
    """Every checkpoint of the given summaries as a member record (without ``name``).

    Each record: ``source, algo, arch, seed, step, checkpoint, normalization, time_feature,
    returns, mean, std, summary`` (mean/std: the summary's evaluation of that checkpoint).
    """
    out = []
    for raw_path in summary_paths:
        path = Path(raw_path)
        if not path.is_file():
            raise ScenarioError(f"sub-policy summary {path} does not exist; run the stage that writes it first")
        summary = read_json(path)
        for key in ("algo", "checkpoints"):
            if key not in summary:
                raise ScenarioError(f"{path}: missing key {key!r}; see docs/results-layout.md")
        if not summary["checkpoints"]:
            raise ScenarioError(f"{path}: lists no checkpoints")
        for ckpt in summary["checkpoints"]:
            out.append({
                "source": source,
                "algo": summary["algo"],
                "arch": summary.get("arch"),
                "seed": summary.get("seed"),
                "step": int(ckpt["step"]),
                "checkpoint": ckpt["path"],
                "normalization": ckpt.get("normalization"),
                "time_feature": summary.get("time_feature"),
                "returns": _checkpoint_returns(path, int(ckpt["step"])),
                "mean": float(ckpt["mean"]),
                "std": float(ckpt["std"]),
                "summary": str(path),
                **({"external": name} if name else {}),
            })
    return out


def _order(record: dict[str, Any]) -> tuple:
    return (record["algo"], str(record["arch"]), int(record["seed"] or 0), record["step"])


def _closest(pool: list[dict[str, Any]], target: float) -> dict[str, Any]:
    return min(sorted(pool, key=_order), key=lambda r: abs(r["mean"] - target))


def _best(pool: list[dict[str, Any]]) -> dict[str, Any]:
    return max(sorted(pool, key=_order), key=lambda r: r["mean"])


def _by_algo(records: list[dict[str, Any]], algos: list[str]) -> dict[str, list[dict[str, Any]]]:
    pools = {algo: [r for r in records if r["algo"] == algo] for algo in algos}
    missing = [algo for algo, pool in pools.items() if not pool]
    if missing:
        raise ScenarioError(f"no checkpoints for algo(s) {missing}; summaries cover {sorted({r['algo'] for r in records})}")
    return pools


def build_similar(records: list[dict[str, Any]], algos: list[str]) -> tuple[float, list[dict[str, Any]]]:
    """Target = min over algos of their best mean; each algo's checkpoint closest to it."""
    pools = _by_algo(records, algos)
    target = min(_best(pool)["mean"] for pool in pools.values())
    return target, [dict(_closest(pools[algo], target), name=algo, target=target) for algo in algos]


def build_differ(records: list[dict[str, Any]], algos: list[str], fractions: list[float]) -> tuple[float, list[dict[str, Any]]]:
    """Best of the leading algo; the others (descending best) closest to fraction_i * lead."""
    if len(fractions) != len(algos) - 1:
        raise ScenarioError(f"differ: fractions {fractions} must have one entry per non-leading algo "
                            f"({len(algos) - 1} for algos {algos})")
    pools = _by_algo(records, algos)
    ranked = sorted(algos, key=lambda a: (-_best(pools[a])["mean"], a))
    lead = _best(pools[ranked[0]])
    members = [dict(lead, name=ranked[0], target=lead["mean"])]
    for algo, fraction in zip(ranked[1:], fractions):
        target = fraction * lead["mean"]
        members.append(dict(_closest(pools[algo], target), name=algo, target=target))
    order = {a: i for i, a in enumerate(algos)}
    return lead["mean"], sorted(members, key=lambda m: order[m["name"]])


def build_fixed(summary_paths: list[str | Path], names: list[str]) -> list[dict[str, Any]]:
    """One member per external name; its summary is ``.../external/<name>/summary.json``."""
    by_name = {Path(p).parent.name: Path(p) for p in summary_paths}
    members = []
    for name in names:
        if name not in by_name:
            raise ScenarioError(f"fixed scenario names member {name!r}, which has no external summary; "
                                f"available: {sorted(by_name)}")
        records = candidates([by_name[name]], source="external", name=name)
        if len(records) != 1:
            raise ScenarioError(f"{by_name[name]}: an external summary must hold exactly one checkpoint, it holds {len(records)}")
        members.append(dict(records[0], name=name))
    return members


def build(name: str, rule: str, summaries: list[str], algos: list[str] | None = None,
          fractions: list[float] | None = None, members: list[str] | None = None) -> dict[str, Any]:
    """The scenario record written to ``scenarios/{name}.json``."""
    if rule == "similar":
        target, chosen = build_similar(candidates(summaries), list(algos or []))
    elif rule == "differ":
        target, chosen = build_differ(candidates(summaries), list(algos or []), list(fractions or []))
    elif rule == "fixed":
        target, chosen = None, build_fixed(summaries, list(members or []))
    else:
        raise ScenarioError(f"scenario {name!r}: rule {rule!r} unknown; accepted: {', '.join(RULES)}")
    if not chosen:
        raise ScenarioError(f"scenario {name!r} has no members (algos {algos}, members {members})")
    return {"name": name, "rule": rule, "target": target, "fractions": fractions if rule == "differ" else None,
            "members": chosen}


def main(argv: list[str]) -> int:
    parser = argparse.ArgumentParser(prog="python -m picker scenario", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--name", required=True, help="scenario name (config key)")
    parser.add_argument("--rule", required=True, choices=RULES)
    parser.add_argument("--summaries", nargs="+", required=True, help="sub-policy (or external) summary.json files")
    parser.add_argument("--algos", nargs="*", default=[], help="member algorithms (similar, differ)")
    parser.add_argument("--fractions", nargs="*", type=float, default=[], help="differ: fractions of the lead's return")
    parser.add_argument("--members", nargs="*", default=[], help="fixed: external sub-policy names")
    parser.add_argument("--out", required=True, help="scenario JSON to write")
    args = parser.parse_args(argv)
    try:
        scenario = build(args.name, args.rule, args.summaries, args.algos, args.fractions, args.members)
    except ScenarioError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 1
    write_json(args.out, scenario)
    for m in scenario["members"]:
        print(f"{args.name}: {m['name']:<8} {m['algo']}-{m['arch']} seed{m['seed']} step {m['step']}: "
              f"{m['mean']:.1f} +- {m['std']:.1f}")
    return 0
