"""Scenarios: which checkpoint of which sub-policy each picker member is.

Rules (config ``scenarios: {name: {rule: ..., ...}}``):

* ``similar`` (paper Fig. 5/6): target = the lowest of the algorithms' best returns; each algo
  contributes the checkpoint (over every arch, seed and step) whose mean return is closest to it.
* ``differ`` (paper Fig. 4, ``fractions: [f_1, ..]``): the algorithm with the highest best return
  contributes its best checkpoint (return ``lead``); the others, in descending order of their best,
  contribute the checkpoint closest to ``f_i * lead``.
* ``similar`` and ``differ`` draw from every algorithm of config ``subpolicies.algos``, or from the scenario's own
  ``algos`` (at least 2 of them, checked by picker/scenarios/checks.py), one member each, in that order.
* ``fixed`` (``members: [refs]``): each member named in the config. A reference is either the
  name of an external sub-policy (its summary holds one checkpoint) or a trained run
  ``"{algo}-{arch}/seed{seed}"`` with an optional selector: ``@best`` (default: the checkpoint
  with the highest mean, earliest on ties), ``@final`` (the last checkpoint) or ``@<step>`` (the
  checkpoint saved at that env step). The member's name is the reference with ``/`` replaced
  by ``-`` (``ppo-mlp/seed0@final`` -> ``ppo-mlp-seed0@final``; :func:`member_name`), so that it
  is one path component in ``baselines/{scenario}/member-{member}/...``.

Ties are broken by (algo, arch, seed, step) order so the choice is deterministic.

Both chosen-by-return rules always find members; whether those members are what the rule means is checked after
(:func:`split_check`, by the stats stage from the record's returns, so that a scenario's file is the rule's choice
alone). A member's distance from the scenario's target return (the common return of ``similar``, the lead's of
``differ``) is measured in units of ``|target|``, so that it means the same for negative returns (Pendulum) as for
positive ones. A ``similar`` scenario is built when every member is within :data:`SPLIT_DISTANCE` of the common
return, a ``differ`` scenario when every other member is at least that far from the lead's. Where the task's
random-actions return is known, both rules also need members that stand above it (:data:`FLOOR`): the task's best
checkpoint at least :data:`SPLIT_DISTANCE` x |best| above random actions, and every ``similar`` member (the
``differ`` lead) at least a :data:`FLOOR` of the way from random actions to that best. A scenario that is not
built is still written (its pickers and baselines run, and the report shows them), but no claim is decided on it:
the claims count its task as one where the scenario could not be built.

Output: ``results/{env}/scenarios/{scenario}.json`` (docs/results-layout.md).
"""

from __future__ import annotations

import re
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from picker.io import read_json

RULES = ("similar", "differ", "fixed")

#: a member this far from the scenario's target return, in units of |target|, is different from it
#: (:func:`split_check`): between the paper's own scenarios, whose "similar" members are within 0.034 of the common
#: return (PPO 996, TRPO 963, SAC 983) and whose "differ" members are at least 0.51 from the lead's (PPO 2024,
#: TRPO 1000, SAC 557)
SPLIT_DISTANCE = 0.25

#: a similar scenario's members, and a differ scenario's lead, must reach this fraction of the way from the task's
#: random-actions return to its best checkpoint (:func:`split_check`): a scenario of members at the level of random
#: actions asks nothing of the picker. Between the paper's own members: its similar level (PPO 996, TRPO 963, SAC
#: 983) is ~0.35 of the way from random actions (~408 on AntBulletEnv-v0, measured here) to its best (PPO 2024),
#: its differ's weakest member (SAC 557, weak by design and not checked) ~0.09
FLOOR = 0.25


class ScenarioError(ValueError):
    """A scenario that cannot be built; the message names the input and what is accepted."""


#: A trained-run reference of a fixed scenario: ``[{env}:]{algo}-{arch}/seed{seed}[@best|@final|@<step>]``;
#: ``{env}:`` names a run trained on another env of the config (default: the scenario's own env).
TRAINED_REF = re.compile(r"^(?:(?P<env>[^:/@]+):)?(?P<algo>[^-/@:]+)-(?P<arch>[^/@]+)/seed(?P<seed>\d+)"
                         r"(?:@(?P<select>[^/@]*))?$")
REF_SYNTAX = ("an external sub-policy name, or '[{env}:]{algo}-{arch}/seed{seed}' with optional '@best' (default), "
              "'@final' or '@<step>' ({env}: a run trained on another env of the config)")


@dataclass(frozen=True)
class MemberRef:
    """One ``members`` entry of a fixed scenario, parsed.

    Attributes:
        given: the string in the config.
        name: the member's name in scenario.json, selections, reports and the ``member`` wildcard
            (:func:`member_name`).
        source: ``trained`` (a run of the sub-policy stage) or ``external`` (``external.subpolicies``).
        algo, arch, seed: the trained run (None for external members).
        select: which checkpoint of a trained run: ``best``, ``final`` or a step (int); None for external.
        env: the env the run was trained on, if the reference names one (``{env}:...``); None: the scenario's.
    """

    given: str
    name: str
    source: str
    algo: str | None = None
    arch: str | None = None
    seed: int | None = None
    select: str | int | None = None
    env: str | None = None

    @property
    def key(self) -> tuple:
        """What the reference points to: two references with one key are the same checkpoint."""
        return ((self.source, self.env, self.algo, self.arch, self.seed, self.select) if self.source == "trained"
                else (self.source, self.given))

    @property
    def run(self) -> str:
        """The trained run's folder reference, ``{algo}-{arch}/seed{seed}`` (:func:`summary_ref` of its summary)."""
        return f"{self.algo}-{self.arch}/seed{self.seed}"


def member_name(given: str) -> str:
    """The member name of a ``members`` entry: ``/`` and ``:`` become ``-`` (``ppo-mlp/seed0`` -> ``ppo-mlp-seed0``,
    ``AntFrontLame-v0:ppo-mlp/seed0`` -> ``AntFrontLame-v0-ppo-mlp-seed0``), so that the name is one path
    component and a Snakemake ``member`` wildcard value, and a member from another env says which."""
    return given.replace("/", "-").replace(":", "-")


def parse_member(given: str, where: str = "members") -> MemberRef:
    """Parse a fixed scenario's member reference (syntax check only; see ``check_scenarios`` for the config).

    Raises :class:`ScenarioError` naming ``where`` for a string that looks like a trained reference
    (contains ``/`` or ``@``) but does not follow ``{algo}-{arch}/seed{seed}[@best|@final|@<step>]``.
    """
    if "/" not in given and "@" not in given:
        return MemberRef(given=given, name=given, source="external")
    match = TRAINED_REF.match(given)
    if not match:
        raise ScenarioError(f"{where}: {given!r} is not a member reference; accepted: {REF_SYNTAX}")
    raw = match["select"]
    if raw is None or raw == "best":
        select: str | int = "best"
    elif raw == "final":
        select = "final"
    elif raw.isdigit():
        select = int(raw)
    else:
        raise ScenarioError(f"{where}: {given!r} has selector '@{raw}'; accepted: '@best' (default), '@final' "
                            f"or '@<step>' (a checkpoint step, digits)")
    return MemberRef(given=given, name=member_name(given), source="trained", algo=match["algo"],
                     arch=match["arch"], seed=int(match["seed"]), select=select, env=match["env"])


def member_names(members: list[str]) -> list[str]:
    """The member names of a fixed scenario's ``members`` (for the ``member`` wildcard and target lists)."""
    return [member_name(m) for m in members]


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
        for key in ("algo", "seed", "checkpoints"):
            if key not in summary:
                raise ScenarioError(f"{path}: missing key {key!r}; see docs/results-layout.md")
        if not summary["checkpoints"]:
            raise ScenarioError(f"{path}: lists no checkpoints")
        for ckpt in summary["checkpoints"]:
            out.append({
                "source": source,
                "algo": summary["algo"],
                "arch": summary.get("arch"),
                "seed": summary["seed"],  # an external sub-policy's summary records null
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


def summary_env(path: str | Path) -> str:
    """The env of a result summary: ``results/{env}/subpolicies/...`` or ``results/{env}/external/...``."""
    parts = Path(path).parts
    for marker in ("subpolicies", "external"):
        if marker in parts:
            i = len(parts) - 1 - parts[::-1].index(marker)
            return parts[i - 1] if i > 0 else ""
    return ""


def summary_ref(path: str | Path) -> str:
    """The member reference a summary answers to: ``{algo}-{arch}/seed{seed}`` for a trained run
    (``.../subpolicies/{algo}-{arch}/seed{seed}/summary.json``), else the external name (its folder)."""
    path = Path(path)
    if path.parent.parent.parent.name == "subpolicies" and re.fullmatch(r"seed\d+", path.parent.name):
        return f"{path.parent.parent.name}/{path.parent.name}"
    return path.parent.name


def _select_checkpoint(records: list[dict[str, Any]], ref: MemberRef, path: Path) -> dict[str, Any]:
    """The checkpoint of one trained run that ``ref.select`` names (best | final | a step)."""
    if ref.select == "best":
        return _best(records)
    if ref.select == "final":
        return max(records, key=lambda r: r["step"])
    chosen = [r for r in records if r["step"] == ref.select]
    if not chosen:
        raise ScenarioError(f"fixed scenario member {ref.given!r}: {path} has no checkpoint at step {ref.select}; "
                            f"available steps: {sorted(r['step'] for r in records)} (or '@best', '@final')")
    return chosen[0]


def build_fixed(summary_paths: list[str | Path], names: list[str], env: str | None = None) -> list[dict[str, Any]]:
    """One member per reference in ``names`` (see :func:`parse_member`), in the order given.

    ``summary_paths`` must hold each member's summary: ``.../external/<name>/summary.json`` (one
    checkpoint) for an external member, ``results/{env}/subpolicies/{algo}-{arch}/seed{seed}/summary.json``
    for a trained one, whose checkpoint is chosen by the reference's selector; a trained reference is
    looked up on its own ``{env}:`` or else on ``env`` (the scenario's; None: any env, for summaries
    outside the results layout). Every member record gets ``name`` (:func:`member_name`), ``ref`` (the
    string given), ``select`` (best | final | step; null for external members), ``source_env`` (the env a
    trained member was trained on) and ``target`` (null: nothing was chosen by closeness to a return).
    """
    members = []
    for given in names:
        ref = parse_member(given, where="fixed scenario member")
        want_env = ref.env or env
        if ref.source == "external":
            paths = [Path(p) for p in summary_paths if summary_ref(p) == given]
        else:
            paths = [Path(p) for p in summary_paths
                     if summary_ref(p) == ref.run and (want_env is None or summary_env(p) == want_env)]
        if not paths:
            kind = "external" if ref.source == "external" else "trained sub-policy"
            with_env = want_env is not None  # envs matter once the scenario or the member names one
            available = sorted(f"{summary_env(p)}:{summary_ref(p)}" if with_env and "/" in summary_ref(p)
                               else summary_ref(p) for p in summary_paths)
            raise ScenarioError(f"fixed scenario names member {given!r}, which has no {kind} summary"
                                f"{f' on {want_env}' if want_env and ref.source == 'trained' else ''}; "
                                f"available: {available}")
        path = paths[0]
        lookup = given if ref.source == "external" else ref.run
        if ref.source == "external":
            records = candidates([path], source="external", name=given)
            if len(records) != 1:
                raise ScenarioError(f"{path}: an external summary must hold exactly one checkpoint, it holds {len(records)}")
            chosen = records[0]
        else:
            records = candidates([path], source="trained")
            found = (records[0]["algo"], records[0]["arch"], records[0]["seed"])
            if found != (ref.algo, ref.arch, ref.seed):
                raise ScenarioError(f"{path}: holds algo/arch/seed {found}, but its folder says {lookup!r}; "
                                    f"the sub-policy stage writes them alike (docs/results-layout.md)")
            chosen = _select_checkpoint(records, ref, path)
        members.append(dict(chosen, name=ref.name, ref=given,
                            select=ref.select if ref.source == "trained" else None,
                            source_env=summary_env(path) or None, target=None))
    seen: dict[tuple[str, int], str] = {}
    for m in members:
        other = seen.setdefault((m["summary"], m["step"]), m["name"])
        if other != m["name"]:
            print(f"warning: members {other!r} and {m['name']!r} are the same checkpoint ({m['summary']}, "
                  f"step {m['step']})", file=sys.stderr)
    return members


def split_check(rule: str, target: float | None, members: list[dict[str, Any]],
                threshold: float | None = SPLIT_DISTANCE, *, random_return: float | None = None,
                best_return: float | None = None, floor: float | None = FLOOR) -> dict[str, Any]:
    """Whether the members of a ``similar`` or ``differ`` scenario are split as the rule means (see the module doc).

    A member's *distance* is how far its return is from the scenario's ``target`` (the common return of similar,
    the lead's of differ) in units of ``|target|``; ``threshold`` is where different begins (default
    :data:`SPLIT_DISTANCE`, config ``stats.claims.split_distance``; None: nothing is checked). Returns
    ``{"built": bool, "distance": float | None, "threshold": threshold, "reason": str}``: ``distance`` is the
    largest member distance (similar) or the smallest non-lead one (differ); ``reason`` says why a scenario is not built ("" when it is). A ``fixed``
    scenario names its members and is always built (``distance`` None), as is a record with no ``target`` (one not
    written by this module, e.g. by hand), which has nothing to check against.

    The floor (:func:`floor_check`) is checked after the split, when ``random_return`` (the task's random-actions
    mean) and ``floor`` are given; ``best_return`` is the task's best checkpoint (default: the best member's
    return). The result then also holds ``floor`` and ``floor_return`` (None when unchecked)."""
    out: dict[str, Any] = {"built": True, "distance": None, "threshold": threshold, "reason": "",
                           "floor": floor, "floor_return": None}
    if rule not in ("similar", "differ") or not members or target is None:
        return out  # nothing chosen by closeness to a return (or a hand-made record without its target): unchecked
    split = _split(rule, target, members, threshold, out) if threshold is not None else out
    if not split["built"]:
        return split
    return floor_check(rule, target, members, split, random_return, best_return, floor, threshold)


def _split(rule: str, target: float, members: list[dict[str, Any]], threshold: float,
           out: dict[str, Any]) -> dict[str, Any]:
    """The split half of :func:`split_check`: ``out`` updated with the distance and, if not built, the reason."""
    if not np.isfinite(target) or target == 0:
        return dict(out, built=False, reason=f"its target return is {target}: distances in units of it are undefined")
    scale = abs(float(target))
    if rule == "similar":
        far = max(members, key=lambda m: abs(float(m["mean"]) - target))
        distance = abs(float(far["mean"]) - target) / scale
        if distance > threshold:
            return dict(out, built=False, distance=distance,
                        reason=f"members not similar: {far['name']} returns {float(far['mean']):.1f}, "
                               f"{distance:.2f} x |{target:.1f}| from the common return (similar needs <= "
                               f"{threshold:g})")
        return dict(out, distance=distance)
    others = [m for m in members if not is_lead(m, target)]
    if not others:
        return out
    near = min(others, key=lambda m: abs(float(m["mean"]) - target))
    distance = abs(float(near["mean"]) - target) / scale
    if distance < threshold:
        return dict(out, built=False, distance=distance,
                    reason=f"members not different: {near['name']} returns {float(near['mean']):.1f}, "
                           f"{distance:.2f} x |{target:.1f}| from the lead's return (differ needs >= "
                           f"{threshold:g})")
    return dict(out, distance=distance)


def is_lead(member: dict[str, Any], target: float) -> bool:
    """A differ scenario's lead: the member whose own target is the scenario's (its best checkpoint's return)."""
    return member.get("target") == target


def floor_check(rule: str, target: float, members: list[dict[str, Any]], out: dict[str, Any],
                random_return: float | None, best_return: float | None, floor: float | None,
                threshold: float | None) -> dict[str, Any]:
    """Whether a split scenario's members stand above random actions (the floor half of :func:`split_check`).

    ``span`` = ``best_return - random_return`` (best: the task's best checkpoint, default the best member). Not
    built when the best does not stand ``threshold`` x |best| above random actions (no trained checkpoint is
    different from random actions, so a floor between them means nothing), or when a ``similar`` member (the
    ``differ`` lead) is below ``random_return + floor * span``. Unchecked (``floor_return`` None) when
    ``random_return`` or ``floor`` is None, or a return is not finite."""
    if floor is None or random_return is None:
        return out
    best = max(float(m["mean"]) for m in members) if best_return is None else float(best_return)
    if not (np.isfinite(random_return) and np.isfinite(best)):
        return out
    span = best - float(random_return)
    floor_return = float(random_return) + floor * span
    out = dict(out, floor_return=floor_return)
    where = (f"{floor:g} of the way from random actions' {float(random_return):.1f} to the best checkpoint's "
             f"{best:.1f}")
    if span <= (threshold or 0.0) * abs(best) or span <= 0:
        need = f">= {threshold:g} x |{best:.1f}| above them" if threshold else "to be above them"
        return dict(out, built=False, reason=f"no checkpoint stands above random actions: the best returns {best:.1f}, "
                                             f"random actions {float(random_return):.1f} (needs {need})")
    checked = members if rule == "similar" else [m for m in members if is_lead(m, target)]
    if not checked:
        return out
    low = min(checked, key=lambda m: float(m["mean"]))
    if float(low["mean"]) < floor_return:
        role = "member" if rule == "similar" else "lead"
        return dict(out, built=False, reason=f"{role} below the floor: {low['name']} returns {float(low['mean']):.1f}, "
                                             f"below {floor_return:.1f} ({where})")
    return out


def build(name: str, rule: str, summaries: list[str], algos: list[str] | None = None,
          fractions: list[float] | None = None, members: list[str] | None = None,
          env: str | None = None, subpolicy_algos: list[str] | None = None) -> dict[str, Any]:
    """The scenario record written to ``scenarios/{name}.json``.

    ``subpolicy_algos``: the config's ``subpolicies.algos``, given when a similar/differ scenario draws from its own
    ``algos`` (config ``scenarios.<name>.algos``); the record then also holds ``algos`` (those it drew from) and
    ``subpolicy_algos``, so that what was left out is read from the record. None: the record is as without them."""
    if rule == "similar":
        target, chosen = build_similar(candidates(summaries), list(algos or []))
    elif rule == "differ":
        target, chosen = build_differ(candidates(summaries), list(algos or []), list(fractions or []))
    elif rule == "fixed":
        target, chosen = None, build_fixed(summaries, list(members or []), env)
    else:
        raise ScenarioError(f"scenario {name!r}: rule {rule!r} unknown; accepted: {', '.join(RULES)}")
    if not chosen:
        raise ScenarioError(f"scenario {name!r} has no members (algos {algos}, members {members})")
    record = {"name": name, "rule": rule, "target": target, "fractions": fractions if rule == "differ" else None,
              "members": chosen}
    if subpolicy_algos is not None and rule in ("similar", "differ"):
        record.update(algos=list(algos or []), subpolicy_algos=list(subpolicy_algos))
    return record
