"""``python -m picker pickers``: train one picker, write its curve, selections, Q-network and final evaluation.

Outputs in ``--out`` (``results/{env}/pickers/{scenario}/{variant}/k{term}/seed{seed}/``, see
docs/results-layout.md): ``evaluations.npz``/``.csv``, ``selections.csv``, ``final.json``,
``qnet.pt``, ``summary.json``. The training length and curve interval come from the env
spec's ``budgets.<budget>.picker`` (``timesteps``, ``eval_every``, both in environment steps).
"""

from __future__ import annotations

import csv
import io
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import torch

from picker.pickers.env import PickerEnv, PickerError
from picker.pickers.learner import (OBSERVES, TD_UPDATES, TRACE_ARRAYS, UPDATES, Evaluation, PickerArgs, TrainResult,
                                    args_dict, evaluate, greedy_chooser, train)
from picker.envspec import EnvSpec, SpecError, load_spec
from picker.io import (Divergence, atomic_path, package_versions, read_json, write_evaluations, write_failure,
                       write_json, write_text)
from picker.layout import run_record
from picker.schema import schema_default
from picker.subpolicy import SubPolicy


@dataclass(kw_only=True)
class Args:
    """Options of ``python -m picker pickers``: one picker run."""

    env: str
    """env spec name (envs/<env>.yaml)"""
    scenario: str
    """scenario JSON (results/{env}/scenarios/{scenario}.json)"""
    term: int
    """picking term k >= 1 (env steps per decision)"""
    update: str = field(default=schema_default("picker.variants.*.update"), metadata={"choices": UPDATES})
    """paper: undiscounted sum of the k rewards, gamma per decision; smdp: discounted sum, gamma^k"""
    observe: str = field(default=schema_default("picker.variants.*.observe"), metadata={"choices": OBSERVES})
    """current: the Q-network sees the current observation; reset: the episode's first (the original code's defect)"""
    seed: int
    """run seed"""
    budget: str
    """budget name; budgets.<name>.picker gives timesteps and eval_every"""
    timesteps: int | None = None
    """override the budget's training env steps"""
    eval_every: int | None = None
    """override the budget's curve interval (env steps)"""
    no_curve: bool = False
    """no greedy curve evaluations during training (a seed past picker.curve_seeds): the curve files hold no points;
    the training selection counts are still recorded at the last step"""
    eval_episodes: int = schema_default("evaluation.episodes")
    """greedy episodes per curve point"""
    eval_seed: int = schema_default("evaluation.seed")
    """reset seed of each curve evaluation's first episode (every point sees the same episodes)"""
    final_episodes: int = schema_default("evaluation.final_episodes")
    """greedy episodes of the final evaluation"""
    final_seed: int = schema_default("evaluation.final_seed")
    """base; the run uses final_seed + 1000 * seed"""
    trace_episodes: int = schema_default("evaluation.trace_episodes")
    """the first final episodes recorded step by step in trace.npz (members, rewards, conditions, Q-values)"""
    threads: int = schema_default("threads")
    """torch intra-op threads"""
    td_update: str = field(default=schema_default("picker.td_update"), metadata={"choices": TD_UPDATES})
    """how the TD update is computed, same maths (picker/pickers/fused.py); auto: fused if it matches the reference
    on this torch"""
    out: str
    """output folder"""
    variant: str | None = None
    """the variant's name in config picker.variants, recorded in final.json as the run's identity (the rule passes
    it; a run without it is known to the stats by its folder)"""


def final_seed(base: int, run_seed: int) -> int:
    """Reset seed of the final evaluation's first episode for run seed ``run_seed`` (docs/results-layout.md)."""
    return int(base) + 1000 * int(run_seed)


def spec_indicator(spec: EnvSpec) -> tuple[int, np.ndarray | None]:
    """(width, constant) of the indicator ``spec``'s wrappers append to the observation (picker/wrappers.py): a
    LameJoints indicator is constant; a SwitchingJoints one varies (constant None); no indicator: (0, None)."""
    for wrapper in spec.wrappers:
        kwargs = wrapper.get("kwargs") or {}
        if kwargs.get("conditions"):
            return len(kwargs["conditions"][0]["indicator"]), None
        if kwargs.get("indicator") is not None:
            return len(kwargs["indicator"]), np.asarray(kwargs["indicator"], np.float32)
    return 0, None


def own_observation(spec: EnvSpec, trained_on: EnvSpec) -> tuple[Callable[[np.ndarray], np.ndarray] | None, str]:
    """How a member trained on ``trained_on`` sees an observation of ``spec`` when it sees its own: the indicator
    entries of ``spec`` replaced by ``trained_on``'s constant indicator, or dropped if it appended none. (view, what
    it sees, for the record); view None where nothing changes (no indicator here, or the same one it trained with).
    Raises PickerError where no such view exists."""
    width, here = spec_indicator(spec)
    trained_width, constant = spec_indicator(trained_on)
    if width == 0 or (here is not None and constant is not None and np.array_equal(here, constant)):
        return None, "this env's observation (the one it was trained on)"
    if trained_width == 0:
        return (lambda obs: obs[:-width]), f"this env's observation without its {width} indicator entries"
    if constant is None:
        return None, f"this env's observation ({trained_on.name} showed it varying indicators too)"
    if trained_width != width:
        raise PickerError(f"member_observation own: {trained_on.name} appends a {trained_width}-entry indicator, "
                          f"{spec.name} a {width}-entry one; a member cannot see its own observation here")
    tail = constant.copy()
    return ((lambda obs: np.concatenate([obs[:-width], tail])),
            f"this env's observation with its own indicator {tail.tolist()} ({trained_on.name}) in place of this env's")


def load_members(scenario_path: str | Path, spec: EnvSpec) -> tuple[dict[str, Any], list[SubPolicy]]:
    """The scenario record and its members, loaded against ``spec``'s action space; with the scenario's
    ``member_observation: own``, each member trained on another env sees that env's observation
    (:func:`own_observation`; what it sees is in its ``info["observes"]``)."""
    path = Path(scenario_path)
    if not path.is_file():
        raise PickerError(f"scenario file {path} does not exist; build it with `python -m picker scenarios`")
    scenario = read_json(path)
    if not scenario.get("members"):
        raise PickerError(f"{path}: the scenario has no members")
    probe = spec.make()
    try:
        action_space = probe.action_space
        members = []
        for record in scenario["members"]:
            checkpoint = Path(record["checkpoint"])
            if not checkpoint.is_file():
                raise PickerError(f"{path}: member {record.get('name')!r} names checkpoint {checkpoint}, which does not exist")
            member = SubPolicy.from_record(record, action_space)
            if scenario.get("member_observation") == "own" and record.get("source_env") not in (None, spec.name):
                member.view, member.info["observes"] = own_observation(spec, load_spec(str(record["source_env"])))
            members.append(member)
    finally:
        probe.close()
    return scenario, members


def make_picker_env(spec: EnvSpec, members: list[SubPolicy], term: int, gamma: float = 0.99) -> PickerEnv:
    """A fresh env of ``spec`` (with its wrappers) wrapped in a :class:`PickerEnv`."""
    return PickerEnv(spec.make(), members, term, gamma)


def final_record(ev: Evaluation, names: list[str], eval_seed: int, selections: bool = True) -> dict[str, Any]:
    """``final.json`` content (docs/results-layout.md): std with ddof=0 over episodes."""
    record: dict[str, Any] = {
        "returns": ev.returns.tolist(),
        "lengths": ev.lengths.tolist(),
        "mean": float(ev.returns.mean()),
        "std": float(ev.returns.std(ddof=0)),
        "episodes": int(ev.returns.size),
        "eval_seed": int(eval_seed),
    }
    if selections:
        record["selections"] = {name: int(n) for name, n in zip(names, ev.env_steps)}
        record["decisions"] = {name: int(n) for name, n in zip(names, ev.decisions)}
        if ev.episode_env_steps is not None:
            # per-episode shares are independent samples (one greedy policy, fresh episodes): the within-run
            # evidence for the selection claims; training counts of correlated decisions are not
            record["episode_selections"] = [{name: int(n) for name, n in zip(names, row)}
                                            for row in ev.episode_env_steps]
        if ev.condition_match is not None:
            # share of each episode's env steps whose member was its condition's (members[i] for condition i)
            record["condition_match"] = [float(x) for x in ev.condition_match]
    return record


def write_trace(out: Path, trace: dict[str, np.ndarray] | None, names: list[str], eval_seed: int, term: int) -> Path:
    """``out/trace.npz``: the traced final episodes step by step (:data:`TRACE_ARRAYS`, docs/results-layout.md),
    with the member ``names`` (step_member indexes them), the first episode's reset ``eval_seed`` and the ``term``.
    Written even with no traced episode (empty arrays), so that the job's outputs do not depend on the option."""
    arrays = dict(trace) if trace is not None else {
        name: np.zeros((0, len(names)) if name == "decision_q" else 0, dtype=bool if name == "step_decision" else
                       np.float64 if name in ("step_reward", "decision_q") else np.int64)
        for name in TRACE_ARRAYS if name != "env_reset_before"} | {"env_reset_before": np.int64(0)}
    path = out / "trace.npz"
    with atomic_path(path) as tmp:
        with open(tmp, "wb") as handle:
            np.savez_compressed(handle, members=np.array(names, dtype=str), eval_seed=np.int64(eval_seed),
                                term=np.int64(term), **arrays)
    return path


def write_curve(out: Path, result: TrainResult, episodes: int) -> None:
    """``evaluations.npz`` (SB3 EvalCallback layout + ``decisions``) and the tidy ``evaluations.csv``; a run
    without curve evaluations (``--no-curve``) writes them with no points: results of shape (0, ``episodes``)."""
    returns = result.curve_returns or np.zeros((0, episodes))
    lengths = result.curve_lengths or np.zeros((0, episodes), np.int64)
    write_evaluations(out, result.curve_steps, returns, lengths, decisions=result.curve_decisions)


def write_selections(out: Path, rows: list[dict[str, Any]]) -> None:
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=["phase", "step", "member", "decisions", "env_steps"], lineterminator="\n")
    writer.writeheader()
    writer.writerows(rows)
    write_text(out / "selections.csv", buffer.getvalue())


def run(opts: Args) -> Path:
    """Train and evaluate one picker as ``python -m picker pickers`` does (picker/pickers/cli.py); return ``--out``.

    Raises :class:`PickerError` or :class:`SpecError` on an unusable option, scenario or spec, and
    :class:`PickerError` naming the run when training diverges (after recording it in ``failed.json``).
    """
    started = time.perf_counter()
    torch.set_num_threads(opts.threads)
    spec = load_spec(opts.env)
    budget = spec.budget(opts.budget).get("picker")
    if not budget:
        raise SpecError(f"{spec.path}: budgets.{opts.budget} has no 'picker' entry ({{timesteps, eval_every}})")
    args = PickerArgs(term=opts.term, update=opts.update, observe=opts.observe, seed=opts.seed,
                      timesteps=opts.timesteps or int(budget["timesteps"]),
                      eval_every=opts.eval_every or int(budget["eval_every"]),
                      eval_episodes=opts.eval_episodes, eval_seed=opts.eval_seed, threads=opts.threads,
                      curve=not opts.no_curve,
                      td_update=opts.td_update).check()
    if opts.final_episodes < 1:
        raise PickerError(f"--final-episodes {opts.final_episodes} must be >= 1")
    if opts.trace_episodes < 0:
        raise PickerError(f"--trace-episodes {opts.trace_episodes} must be >= 0 (final episodes recorded step by step)")
    scenario, members = load_members(opts.scenario, spec)
    env = make_picker_env(spec, members, args.term, args.gamma)
    eval_env = make_picker_env(spec, members, args.term, args.gamma)

    print(f"picker {opts.env} {scenario['name']} k={args.term} update={args.update} observe={args.observe} "
          f"seed={args.seed}: {args.timesteps} env steps, members {env.names}", flush=True)
    run_name = f"picker {opts.env} {scenario['name']} k={args.term} {args.update}/{args.observe} seed={args.seed}"
    try:
        result = train(env, eval_env, args, log=lambda message: print(message, flush=True))
    except Divergence as exc:
        record = write_failure(opts.out, run_name, "picker", exc)
        raise PickerError(f"{run_name}: {exc} (recorded in {record})") from exc

    eval_seed = final_seed(opts.final_seed, opts.seed)
    t0 = time.perf_counter()
    final = evaluate(eval_env, greedy_chooser(result.qnet), opts.final_episodes, eval_seed, args.observe,
                     trace_episodes=min(opts.trace_episodes, opts.final_episodes))
    final_seconds = time.perf_counter() - t0
    print(f"final ({opts.final_episodes} episodes from seed {eval_seed}): {final.returns.mean():.2f} +- "
          f"{final.returns.std():.2f}, selections {dict(zip(env.names, final.env_steps.tolist()))}", flush=True)

    out = Path(opts.out)
    out.mkdir(parents=True, exist_ok=True)
    write_curve(out, result, args.eval_episodes)
    rows = result.selections + [{"phase": "final", "step": result.env_steps, "member": name, "decisions": int(d),
                                 "env_steps": int(s)} for name, d, s in zip(env.names, final.decisions, final.env_steps)]
    write_selections(out, rows)
    write_trace(out, final.trace, env.names, eval_seed, args.term)
    # saved through a buffer: torch.save names its archive's entries after the file it writes to (here the atomic
    # write's random temporary name), so the bytes would differ at equal weights; a buffer's archive is "archive/"
    weights = io.BytesIO()
    torch.save(result.qnet.state_dict(), weights)
    with atomic_path(out / "qnet.pt") as tmp:
        tmp.write_bytes(weights.getvalue())
    wall = time.perf_counter() - started
    write_json(out / "summary.json", {
        "env": opts.env, "scenario": scenario["name"], "term": args.term,
        "variant": {"update": args.update, "observe": args.observe},
        "members": [{k: m.info.get(k) for k in ("name", "algo", "arch", "seed", "step", "checkpoint", "mean", "std")}
                    for m in members],
        "seed": args.seed, "budget": {"name": opts.budget, "timesteps": args.timesteps, "eval_every": args.eval_every},
        "curve": args.curve,
        "hyperparams": args_dict(args), "td_update": result.td_update,
        "env_steps": result.env_steps, "decisions": result.decisions,
        "train_seconds": result.train_seconds, "curve_eval_seconds": result.eval_seconds,
        "final_eval_seconds": final_seconds, "wall_s": wall,
        "train_env_steps_per_s": result.env_steps / max(result.train_seconds, 1e-9),
        "threads": args.threads, "versions": package_versions(),
    })
    # final.json last: the rule's completion marker is the file the stats stage reads
    identity = dict(env=opts.env, scenario=scenario["name"], term=args.term, seed=args.seed)
    record = final_record(final, env.names, eval_seed)
    if opts.variant is not None:
        record["run"] = run_record("picker", variant=opts.variant, **identity)
    write_json(out / "final.json", record)
    print(f"wrote {out} in {wall:.1f}s (train {result.train_seconds:.1f}s at "
          f"{result.env_steps / max(result.train_seconds, 1e-9):.0f} env steps/s)", flush=True)
    return out
