"""``python -m picker baselines {member,random-picker,random-actions,oracle}``: what a picker is judged against.

(``python -m picker baselines batch``: the members and random pickers of one scenario and seed in one process,
picker/baselines/batch.py.)

Every baseline of run seed ``s`` plays the same final-evaluation episodes as the pickers of
that seed (first reset with ``final_seed + 1000 * s``, then one RNG stream), so differences
come from the policies, not the episodes.

* ``member``: one scenario member alone, deterministic.
* ``random-picker``: picks a member uniformly at random (numpy Generator seeded with the run
  seed) and holds it for ``term`` steps, the picker with no learning.
* ``random-actions``: uniformly random actions in the env's action box (the "random" score).
* ``oracle``: on an env whose wrapper alternates conditions and shows the current one as an
  indicator at the end of the observation (picker/wrappers.py), plays ``members[i]`` while the
  indicator shows condition ``i``, re-reading it every step: the upper bound of picking by observation.
  Its first ``--trace-episodes`` final episodes are kept step by step in ``trace.npz`` beside ``final.json``, as
  a picker's (term 1, no Q-values).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import numpy as np
import torch

from picker.pickers.env import PickerError
from picker.pickers.learner import Evaluation, evaluate
from picker.pickers.train import final_record, final_seed, load_members, make_picker_env, write_trace
from picker.envspec import load_spec
from picker.io import write_json
from picker.layout import run_record
from picker.schema import schema_default
from picker.subpolicy import SubPolicy


@dataclass(kw_only=True)
class Args:
    """Options of ``python -m picker baselines``: one baseline's final evaluation for one run seed."""

    kind: Literal["member", "random-picker", "random-actions", "oracle"] = field(metadata={"positional": True})
    """the baseline: a member alone, a uniform-random picker, uniformly random actions or the oracle"""
    env: str
    """env spec name"""
    scenario: str | None = None
    """scenario JSON (member, random-picker, oracle)"""
    member: str | None = None
    """member name (member)"""
    term: int | None = None
    """picking term (random-picker)"""
    seed: int
    """run seed whose final episodes to play"""
    final_episodes: int = schema_default("evaluation.final_episodes")
    """episodes to play (those of the pickers' final evaluation)"""
    final_seed: int = schema_default("evaluation.final_seed")
    """base; episodes start at final_seed + 1000 * seed"""
    trace_episodes: int = schema_default("evaluation.trace_episodes")
    """oracle: record the first TRACE_EPISODES final episodes step by step in trace.npz beside --out (as a picker's)"""
    threads: int = schema_default("threads")
    """torch threads (member forwards)"""
    out: str
    """final.json to write"""


def random_actions(env_name: str, episodes: int, seed: int, action_seed: int) -> Evaluation:
    """Episodes of uniformly random actions; ``seed`` resets the first episode, ``action_seed`` draws actions."""
    spec = load_spec(env_name)
    env = spec.make()
    rng = np.random.default_rng(action_seed)
    low, high = env.action_space.low, env.action_space.high
    returns = np.zeros(episodes, dtype=np.float64)
    lengths = np.zeros(episodes, dtype=np.int64)
    for episode in range(episodes):
        env.reset(seed=seed if episode == 0 else None)
        done = False
        while not done:
            _, reward, terminated, truncated, _ = env.step(rng.uniform(low, high).astype(np.float32))
            returns[episode] += float(reward)
            lengths[episode] += 1
            done = terminated or truncated
    env.close()
    return Evaluation(returns, lengths, np.zeros(0, np.int64), np.zeros(0, np.int64))


def spec_indicators(spec) -> list[list[float]]:
    """The indicators of the conditions a spec's switching wrapper alternates (its ``conditions`` kwargs).

    Raises :class:`PickerError` naming the spec when none of its wrappers has conditions."""
    for wrapper in spec.wrappers:
        conditions = (wrapper.get("kwargs") or {}).get("conditions")
        if conditions:
            return [list(map(float, c["indicator"])) for c in conditions]
    raise PickerError(f"{spec.path}: no wrapper with 'conditions' (each with an 'indicator'); the oracle picks by the "
                      f"condition indicator, so it needs an env such as envs/AntSwitchingLame-v0.yaml")


def oracle_chooser(spec, n_members: int) -> Callable[[np.ndarray], int]:
    """choose(obs) = the condition the observation's indicator shows; raises PickerError on a condition
    without a member or an observation whose tail matches no indicator."""
    from picker.wrappers import condition_of

    indicators = spec_indicators(spec)
    if len(indicators) != n_members:
        raise PickerError(f"the oracle plays members[i] in condition i: {spec.name} has {len(indicators)} conditions "
                          f"but the scenario {n_members} members; list one member per condition, in order")

    def choose(obs: np.ndarray) -> int:
        condition = condition_of(obs, indicators)
        if condition is None:
            raise PickerError(f"observation tail {np.asarray(obs)[-len(indicators[0]):].tolist()} matches no indicator "
                              f"of {spec.name} ({indicators})")
        return condition

    return choose


def run(opts: Args, loaded: tuple[dict[str, Any], list[SubPolicy]] | None = None) -> dict[str, Any]:
    """Play one baseline's final episodes as ``python -m picker baselines`` does (picker/baselines/cli.py); write
    and return its ``final.json`` record. Raises :class:`PickerError` or :class:`SpecError` on unusable input.

    ``loaded``: the scenario record and its members as :func:`load_members` returns them for ``opts.scenario``,
    when a batch (picker/baselines/batch.py) has loaded them already; None loads them."""
    torch.set_num_threads(opts.threads)
    eval_seed = final_seed(opts.final_seed, opts.seed)
    if opts.final_episodes < 1:
        raise PickerError(f"--final-episodes {opts.final_episodes} must be >= 1")
    if opts.trace_episodes < 0:
        raise PickerError(f"--trace-episodes {opts.trace_episodes} must be >= 0 (final episodes recorded step by step)")
    if opts.kind == "random-actions":
        ev = random_actions(opts.env, opts.final_episodes, eval_seed, action_seed=opts.seed)
        record = final_record(ev, [], eval_seed, selections=False)
        identity: dict[str, Any] = dict(env=opts.env, seed=opts.seed)
    else:
        if not opts.scenario:
            raise PickerError(f"baseline {opts.kind} needs --scenario")
        spec = load_spec(opts.env)
        scenario, members = loaded if loaded is not None else load_members(opts.scenario, spec)
        names = [m.name for m in members]
        identity = dict(env=opts.env, scenario=scenario["name"], seed=opts.seed)
        if opts.kind == "member":
            identity["member"] = opts.member
        elif opts.kind == "random-picker":
            identity["term"] = opts.term
        choose: Callable[[np.ndarray], int]
        if opts.kind == "member":
            if opts.member not in names:
                raise PickerError(f"--member {opts.member!r} is not in scenario {scenario['name']!r}; members: {names}")
            index = names.index(opts.member)
            env = make_picker_env(spec, members, spec.max_episode_steps)  # one decision per episode
            choose = lambda obs: index  # noqa: E731
        elif opts.kind == "oracle":
            choose = oracle_chooser(spec, len(members))
            env = make_picker_env(spec, members, 1)  # the indicator is read at every step
        else:
            if opts.term is None:
                raise PickerError("baseline random-picker needs --term")
            env = make_picker_env(spec, members, opts.term)
            rng = np.random.default_rng(opts.seed)
            choose = lambda obs: int(rng.integers(len(names)))  # noqa: E731
        traced = opts.trace_episodes if opts.kind == "oracle" else 0
        ev = evaluate(env, choose, opts.final_episodes, eval_seed, trace_episodes=min(traced, opts.final_episodes))
        record = final_record(ev, names, eval_seed, selections=opts.kind in ("random-picker", "oracle"))
        env.close()
        if opts.kind == "oracle":  # who acts when, beside the pickers' traces (the timeline's oracle strip)
            write_trace(Path(opts.out).parent, ev.trace, names, eval_seed, 1)
    record["run"] = run_record(opts.kind.replace("-", "_"), **identity)
    write_json(Path(opts.out), record)
    label = opts.member or (f"k={opts.term}" if opts.kind == "random-picker" else "")
    print(f"{opts.kind} {label} {opts.env} seed {opts.seed}: {record['mean']:.2f} +- {record['std']:.2f} "
          f"over {record['episodes']} episodes from seed {eval_seed}")
    return record
