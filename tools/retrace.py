"""Trace picker runs made before traces were recorded: replay each run's final evaluation and write its trace.npz.

    python tools/retrace.py RUN_DIR [RUN_DIR ...] [--episodes 2] [--check-only]

A RUN_DIR is a picker folder (results/{env}/pickers/{scenario}/{variant}/k{term}/seed{seed}) holding final.json,
summary.json and qnet.pt. The run's recorded scenario, members and Q-network are loaded and its final evaluation is
replayed from its recorded reset seed with the greedy chooser, as picker/pickers/train.py ran it (on an env reset
once before when the run had curve evaluations, as its eval env had been), tracing the first
``--episodes`` episodes. The replay is accepted only if every episode's return and length equal final.json's bit
for bit (the run reproduces on this machine and software); otherwise nothing is written and the exit status is 1.
An existing trace.npz is never overwritten. ``--check-only`` replays and compares without writing.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
import torch

from picker.pickers import train as run
from picker.pickers.dqn import QNetwork
from picker.pickers.learner import evaluate, greedy_chooser, replay_env_warm_up
from picker.watch.cli import WatchError, load_run


def retrace(folder: Path, episodes: int, write: bool = True) -> str:
    """Replay one run's final evaluation; return what happened (raises ValueError when it does not reproduce)."""
    if write and (folder / "trace.npz").exists():
        return "has a trace.npz already: left as it is"
    loaded = load_run(folder)  # summary, final record, spec and members (the scenario beside its pickers/ folder)
    final, summary, spec, members = loaded.final, loaded.summary, loaded.spec, loaded.members
    hyper = summary["hyperparams"]
    term, observe = int(summary["term"]), str(summary["variant"]["observe"])
    env = run.make_picker_env(spec, members, term, float(hyper.get("gamma", 0.99)))
    qnet = QNetwork(env.observation_space.shape[0], len(members), tuple(hyper.get("hidden", (128, 128))))
    qnet.load_state_dict(torch.load(folder / "qnet.pt", weights_only=True))
    with np.load(folder / "evaluations.npz", allow_pickle=False) as curve:  # curve points reset the eval env before
        resets_before = int(curve["timesteps"].size)
    replay_env_warm_up(env, resets_before, int(final["eval_seed"]))
    n = int(final["episodes"])
    replay = evaluate(env, greedy_chooser(qnet), n, int(final["eval_seed"]), observe, trace_episodes=min(episodes, n))
    if replay.returns.tolist() != final["returns"] or replay.lengths.tolist() != final["lengths"]:
        first = next(i for i, (a, b) in enumerate(zip(replay.returns.tolist(), final["returns"])) if a != b) \
            if replay.returns.tolist() != final["returns"] else 0
        raise ValueError(f"{folder}: the replayed final evaluation differs from final.json (episode {first}: "
                         f"{replay.returns[first]!r} replayed, {final['returns'][first]!r} recorded); not traced")
    if write:
        run.write_trace(folder, replay.trace, env.names, int(final["eval_seed"]), term)
    return f"replay equals final.json ({n} episodes){'; wrote trace.npz' if write else ''}"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("runs", nargs="+", type=Path, help="picker run folders")
    parser.add_argument("--episodes", type=int, default=2, help="final episodes to trace (default 2)")
    parser.add_argument("--check-only", action="store_true", help="replay and compare, write nothing")
    args = parser.parse_args(argv)
    torch.set_num_threads(1)
    status = 0
    for folder in args.runs:
        try:
            print(f"{folder}: {retrace(folder, args.episodes, not args.check_only)}", flush=True)
        except (ValueError, OSError, KeyError, WatchError) as exc:
            print(f"retrace: {exc}", file=sys.stderr)
            status = 1
    return status


if __name__ == "__main__":
    sys.exit(main())
