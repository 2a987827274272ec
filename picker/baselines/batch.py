"""``python -m picker baselines batch``: several baselines of one scenario and run seed in one process.

A baseline is ten episodes, a few seconds of work; in a process of its own it also pays the start-up (importing
torch, SB3, gymnasium and pybullet: ~2.5 CPU-seconds) and the loading of the scenario's members. The batch runs
the same :func:`picker.baselines.evaluate.run` for each baseline it is given, one after the other, with the
scenario's members loaded once, and writes each one's ``final.json`` where its own command would: every file is
byte for byte the one ``python -m picker baselines member|random-picker ...`` writes
(``tests/baselines/test_batch.py``). Every input is checked before the first episode.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from picker.baselines.evaluate import Args as BaselineArgs
from picker.baselines.evaluate import run
from picker.envspec import load_spec
from picker.pickers.env import PickerError
from picker.pickers.train import load_members
from picker.schema import schema_default


@dataclass(kw_only=True)
class Args:
    """Options of ``python -m picker baselines batch``: the members alone and the random pickers of one scenario
    and run seed, each written to its own ``final.json``."""

    env: str
    """env spec name"""
    scenario: str
    """scenario JSON"""
    seed: int
    """run seed whose final episodes to play"""
    members: list[str] | None = None
    """members to evaluate alone, in the order of --member-outs"""
    member_outs: list[str] | None = None
    """the final.json of each of --members"""
    terms: list[int] | None = None
    """picking terms of the uniform-random pickers, in the order of --term-outs"""
    term_outs: list[str] | None = None
    """the final.json of each of --terms"""
    final_episodes: int = schema_default("evaluation.final_episodes")
    """episodes to play (those of the pickers' final evaluation)"""
    final_seed: int = schema_default("evaluation.final_seed")
    """base; episodes start at final_seed + 1000 * seed"""
    threads: int = schema_default("threads")
    """torch threads (member forwards)"""


def baselines(opts: Args) -> list[BaselineArgs]:
    """The single baselines the batch runs, in order (members, then random pickers); raises :class:`PickerError`
    when a list and its outputs differ in length, or when nothing is asked."""
    members, member_outs = opts.members or [], opts.member_outs or []
    terms, term_outs = opts.terms or [], opts.term_outs or []
    for what, values, outs in (("--members", members, member_outs), ("--terms", terms, term_outs)):
        if len(values) != len(outs):
            raise PickerError(f"{what} gives {len(values)} values ({values}) but its outputs {len(outs)} ({outs}); "
                              f"give one final.json per value, in the same order")
    if not members and not terms:
        raise PickerError("baselines batch: nothing to run; give --members/--member-outs or --terms/--term-outs")
    common = dict(env=opts.env, scenario=opts.scenario, seed=opts.seed, final_episodes=opts.final_episodes,
                  final_seed=opts.final_seed, threads=opts.threads)
    return ([BaselineArgs(kind="member", member=m, out=out, **common) for m, out in zip(members, member_outs)]
            + [BaselineArgs(kind="random-picker", term=k, out=out, **common) for k, out in zip(terms, term_outs)])


def run_batch(opts: Args) -> list[dict[str, Any]]:
    """Run every baseline of :func:`baselines` in this process and return their records. The members are loaded
    once and checked (names, terms) before any episode is played."""
    jobs = baselines(opts)
    spec = load_spec(opts.env)
    loaded = load_members(opts.scenario, spec)
    names = [m.name for m in loaded[1]]
    for job in jobs:
        if job.kind == "member" and job.member not in names:
            raise PickerError(f"--members {job.member!r} is not in scenario {loaded[0]['name']!r}; members: {names}")
        if job.kind == "random-picker" and (job.term is None or job.term < 1):
            raise PickerError(f"--terms {job.term!r}: a picking term is an integer >= 1")
    return [run(job, loaded=loaded) for job in jobs]
