"""Picker speed on one core: raw env steps/s, picker training env-steps/s at k=1 and k=6, and a naive baseline.

Run: ``python bench/bench_picker.py [--env AntBulletEnv-v0] [--steps 4000] [--class avx2]``. The script runs in a
determinism class as every job does (default ``avx2``, the default config's): it re-executes itself with the
class's variables (:func:`picker.reproducibility.pinned_environment`; ``machine``: every pinned variable removed)
when its environment differs, since they act only before torch and numpy load, and calls
:func:`picker.reproducibility.activate` as ``python -m picker`` does (in ``avx2``: torch's products through
numpy, picker/blas.py).

Rows marked old/new are measured twice, side by side: ``old`` acts through the torch path
(``SubPolicy(fast_path=False)``, ``learner.FAST_CHOOSER = False``), ``new`` through the numpy fast paths that
``SubPolicy.act`` and ``greedy_chooser`` take in the avx2 class (the same operations; they give the same bits,
tests/subpolicies/test_subpolicy.py). In ``portable`` and ``machine`` both columns run the torch path. Prints
one table:

* ``raw env``: random actions (pre-drawn), ``env.step`` only.
* ``member + env`` (old/new): one sub-policy's forward (``SubPolicy.act``) + ``env.step``: the rate of
  every evaluation and baseline.
* ``random picker k=K`` (old/new): the same ``PickerEnv`` picking uniformly at random, no learning: the floor
  the learner adds to.
* ``picker k=K, <update>`` (old/new for ``fused``; ``reference`` on the new path): :func:`picker.pickers.learner.train` (one TD update and one soft update every
  decision, as the paper) with the ``reference`` or the ``fused`` TD update (picker/pickers/fused.py),
  env steps/s of training, after the memory holds a batch (the first ``batch_size`` decisions are
  run first as warm-up and not timed).
* ``TD update``: ms per update (+ soft update) of each implementation alone, on a full replay
  memory of AntBulletEnv-sized transitions (28-dim observations, 3 members, batch 128).
* ``greedy evaluation k=K`` (old/new): :func:`picker.pickers.learner.evaluate` with a greedy Q-network: the rate
  of every curve point and final evaluation. With the training rates it gives, per budget of the
  env spec, the share of a picker job's CPU that its curve evaluations take.
* ``naive k=K`` (skipped with ``--no-baselines``, as the reference update): SB3's ``DQN`` over the same ``PickerEnv`` whose members call ``model.predict``, with
  the same schedule (train_freq 1, gradient_steps 1, tau 0.005 every step, batch 128, 128-128 net).

Ratios: new / old, picker / raw env (targets: >= 0.5 at k=1, >= 0.8 at k=6), picker / random picker (the same
env and members at zero learner cost: the bound any learner can reach), fused / naive (target >= 1.5),
fused update <= 0.4 ms.
Times are this process's CPU time (``time.process_time``; torch runs one thread), so other jobs on a
shared machine slow the wall clock but not the numbers; ``--clock wall`` uses ``time.perf_counter``.
Sub-policies are untrained SB3 models (PPO, TRPO, SAC; MlpPolicy) whose action heads are redrawn from
N(0, 1): speed does not depend on the weights, but episode length does (untrained heads output ~0 and
the ant falls after 20 steps, so every term would be cut short), and these run 500-1000-step episodes.
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from picker.reproducibility import MODES, PINNED_NAMES, pinned_environment, unpinned_environment  # noqa: E402


def class_environment(mode: str) -> dict[str, str] | None:
    """The environment to re-execute in for ``mode``, or None if this process already has it."""
    target = unpinned_environment() | pinned_environment(mode)
    return None if all(os.environ.get(k) == target.get(k) for k in PINNED_NAMES) else target


def _class_argument(argv: list[str]) -> str:
    parser = argparse.ArgumentParser(add_help=False)
    parser.add_argument("--class", dest="mode", choices=MODES, default="avx2")
    return parser.parse_known_args(argv)[0].mode


if __name__ == "__main__" and "-h" not in sys.argv and "--help" not in sys.argv:
    _environ = class_environment(_class_argument(sys.argv[1:]))
    if _environ is not None:  # before numpy and torch load: the pins act only then
        os.execve(sys.executable, [sys.executable, *sys.argv], _environ)

import numpy as np  # noqa: E402
import torch  # noqa: E402

from picker.envspec import load_spec  # noqa: E402
from picker.pickers import learner  # noqa: E402
from picker.pickers.dqn import QNetwork  # noqa: E402
from picker.pickers.env import PickerEnv  # noqa: E402
from picker.pickers.fused import make_update, random_memory  # noqa: E402
from picker.pickers.learner import PickerArgs, evaluate, greedy_chooser, train  # noqa: E402
from picker.reproducibility import activate  # noqa: E402
from picker.subpolicy import SubPolicy, algo_class  # noqa: E402


#: the clock every measurement uses (set from --clock in main)
CLOCK: Callable[[], float] = time.process_time


class PredictMember:
    """A member that acts through ``model.predict`` (the naive path: numpy/torch conversions, checks, unscaling)."""

    def __init__(self, name: str, model: Any) -> None:
        self.name, self.model = name, model
        self.policy = model.policy
        self.action_space = model.action_space
        self.time_feature = None

    def act(self, obs: np.ndarray, t: int = 0) -> np.ndarray:
        return self.model.predict(obs, deterministic=True)[0]


def raw_rate(spec, steps: int, seed: int = 0) -> float:
    env = spec.make(seed=seed)
    actions = np.random.default_rng(seed).uniform(env.action_space.low, env.action_space.high,
                                                  (steps, *env.action_space.shape)).astype(np.float32)
    start = CLOCK()
    for action in actions:
        _, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            env.reset()
    return steps / (CLOCK() - start)


def member_rate(spec, member: SubPolicy, steps: int, seed: int = 0) -> float:
    env = spec.make()
    obs, _ = env.reset(seed=seed)
    start = CLOCK()
    for t in range(steps):
        obs, _, terminated, truncated, _ = env.step(member.act(obs, t))
        if terminated or truncated:
            obs, _ = env.reset()
    return steps / (CLOCK() - start)


class TimedPickerEnv(PickerEnv):
    """PickerEnv that adds the time of every step (env steps + member forwards) to ``seconds``."""

    seconds = 0.0

    def step(self, action: int):
        start = CLOCK()
        out = super().step(action)
        self.seconds += CLOCK() - start
        return out


def random_picker_rate(spec, members: list, term: int, steps: int, seed: int = 0) -> float:
    """PickerEnv with uniformly random picks and no learning: the picker's env + member cost at this term."""
    env = PickerEnv(spec.make(), members, term)
    rng = np.random.default_rng(seed)
    env.reset(seed=seed)
    done_steps = 0
    start = CLOCK()
    while done_steps < steps:
        _, _, terminated, truncated, info = env.step(int(rng.integers(len(members))))
        done_steps += info["steps"]
        if terminated or truncated:
            env.reset()
    return done_steps / (CLOCK() - start)


def picker_rate(spec, members: list, term: int, steps: int, threads: int, td_update: str) -> tuple[float, float, float]:
    """Training env-steps/s with updates every decision, warm-up (first batch of decisions) excluded.

    Also returns the learner's cost per decision and the PickerEnv's (env + member) cost per env step
    in the same run, in ms: the run's own dynamics, so the split does not depend on which members it picked.
    """
    args = PickerArgs(term=term, timesteps=steps, eval_every=10 * steps, eval_episodes=1, threads=threads,
                      td_update=td_update)
    warm = PickerArgs(term=term, timesteps=args.batch_size * term, eval_every=10 * steps, eval_episodes=1,
                      threads=threads, td_update=td_update)
    runs = []
    for run_args in (warm, args):
        env, eval_env = TimedPickerEnv(spec.make(), members, term), PickerEnv(spec.make(), members, term)
        result = train(env, eval_env, run_args, clock=CLOCK)
        runs.append((result.env_steps, result.decisions, result.train_seconds, env.seconds))
    # same seed: the full run begins with the warm-up run's decisions, so the difference is the part
    # that updates every decision (train_seconds excludes the evaluations)
    (warm_steps, warm_dec, warm_s, warm_env), (full_steps, full_dec, full_s, full_env) = runs
    steps_d, dec_d, sec_d, env_d = full_steps - warm_steps, full_dec - warm_dec, full_s - warm_s, full_env - warm_env
    return steps_d / sec_d, 1e3 * (sec_d - env_d) / dec_d, 1e3 * env_d / steps_d


def update_ms(td_update: str, updates: int = 2000, obs_dim: int = 28, n_actions: int = 3, seed: int = 0) -> float:
    """ms per TD update + soft update of one implementation, on a full memory of random transitions."""
    memory = random_memory(10_000, obs_dim, n_actions, seed)
    torch.manual_seed(seed)
    qnet, target = QNetwork(obs_dim, n_actions), QNetwork(obs_dim, n_actions)
    target.load_state_dict(qnet.state_dict())
    args = PickerArgs()
    update = make_update(td_update, qnet, target, memory, args.batch_size, args.learning_rate,
                         args.grad_clip_value, args.tau)
    rng = np.random.default_rng(seed)
    for _ in range(200):
        update.update(rng)
        update.finite()
        update.soft_update()
    start = CLOCK()
    for _ in range(updates):
        update.update(rng)
        update.finite()  # the learner's divergence check, part of every update
        update.soft_update()
    return 1e3 * (CLOCK() - start) / updates


def eval_rate(spec, members: list, term: int, episodes: int = 3, seed: int = 0) -> float:
    """Env steps/s of a greedy evaluation (a fresh Q-network's choices; the cost does not depend on its weights)."""
    env = PickerEnv(spec.make(), members, term)
    torch.manual_seed(seed)
    choose = greedy_chooser(QNetwork(int(np.prod(env.observation_space.shape)), len(members)))
    start = CLOCK()
    ev = evaluate(env, choose, episodes, seed)
    return float(ev.lengths.sum()) / (CLOCK() - start)


def curve_points(timesteps: int, eval_every: int) -> int:
    """Curve evaluations of a picker run (the learner's schedule: every eval_every env steps, and at the end)."""
    return -(-timesteps // eval_every)


def eval_cost_rows(spec, train_fps: dict[int, float], eval_fps: dict[int, float], episodes: int,
                   final_episodes: int) -> list[tuple]:
    """Per budget of ``spec`` and term: training, curve-evaluation and final-evaluation seconds of one picker job.

    Evaluation episodes are counted at the spec's max_episode_steps (a walking ant's episode; falls end sooner).
    """
    rows = []
    for name in spec.budgets:
        budget = spec.budget(name)["picker"]
        for term in sorted(train_fps):
            points = curve_points(budget["timesteps"], budget["eval_every"])
            curve_steps = points * episodes * spec.max_episode_steps
            train_s = budget["timesteps"] / train_fps[term]
            curve_s = curve_steps / eval_fps[term]
            final_s = final_episodes * spec.max_episode_steps / eval_fps[term]
            rows.append((name, term, budget["timesteps"], budget["eval_every"], points, curve_steps / budget["timesteps"],
                         train_s, curve_s, final_s, curve_s / (train_s + curve_s + final_s)))
    return rows


def naive_rate(spec, models: dict[str, Any], term: int, steps: int) -> float:
    from stable_baselines3 import DQN

    env = PickerEnv(spec.make(), [PredictMember(n, m) for n, m in models.items()], term)
    model = DQN("MlpPolicy", env, learning_rate=1e-4, buffer_size=10_000, batch_size=128, gamma=0.99, tau=0.005,
                target_update_interval=1, train_freq=1, gradient_steps=1, learning_starts=128,
                exploration_fraction=0.1, policy_kwargs={"net_arch": [128, 128], "optimizer_class": torch.optim.AdamW,
                                                         "optimizer_kwargs": {"amsgrad": True}},
                seed=0, device="cpu")
    model.learn(total_timesteps=128)  # warm-up to the first update, as for the picker
    decisions = max(1, steps // term)
    start = CLOCK()
    model.learn(total_timesteps=decisions, reset_num_timesteps=False)
    elapsed = CLOCK() - start
    return decisions * term / elapsed


def use_path(new: bool, members: dict[bool, list]) -> list:
    """Select the old (torch) or new (numpy, in the avx2 class) path of the chooser; return that path's members."""
    learner.FAST_CHOOSER = new
    return members[new]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--env", default="AntBulletEnv-v0")
    parser.add_argument("--steps", type=int, default=4000, help="timed env steps per measurement (k=6 uses 3x)")
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument("--class", dest="mode", choices=MODES, default="avx2",
                        help="determinism class to run in (default avx2, the default config's)")
    parser.add_argument("--clock", choices=["cpu", "wall"], default="cpu", help="process CPU time or wall time")
    parser.add_argument("--eval-episodes", type=int, default=10, help="episodes per curve point (config evaluation.episodes)")
    parser.add_argument("--final-episodes", type=int, default=10,
                        help="final evaluation episodes (config evaluation.final_episodes: 10 default, 100 paper)")
    parser.add_argument("--repeats", type=int, default=2, help="runs of each old/new row, alternating; the best counts")
    parser.add_argument("--no-baselines", action="store_true",
                        help="skip the reference-update and naive SB3-DQN rows (the old/new rows only)")
    opts = parser.parse_args()
    if class_environment(opts.mode) is not None:
        parser.error(f"the environment is not the {opts.mode} class's (run the script directly: it re-executes itself)")
    activate()
    global CLOCK
    CLOCK = time.process_time if opts.clock == "cpu" else time.perf_counter
    torch.set_num_threads(opts.threads)
    spec = load_spec(opts.env)
    probe = spec.make()
    models = {algo: algo_class(algo)("MlpPolicy", probe, seed=0, device="cpu") for algo in ("ppo", "trpo", "sac")}
    torch.manual_seed(0)
    for model in models.values():
        head = model.policy.action_net if hasattr(model.policy, "action_net") else model.policy.actor.mu
        with torch.no_grad():
            head.weight.normal_(0.0, 1.0)
            head.bias.zero_()
    by_path = {new: [SubPolicy(name, model.policy, probe.action_space, fast_path=new) for name, model in models.items()]
               for new in (False, True)}

    ms = {kind: update_ms(kind) for kind in (("fused",) if opts.no_baselines else ("reference", "fused"))}
    raw = raw_rate(spec, opts.steps)
    both: list[tuple[str, float, float]] = []  # (row, old path, new path)
    one: list[tuple[str, float]] = [("raw env (random actions)", raw)]  # rows without an old path
    rates: dict[tuple[str, int], float] = {}
    split: dict[tuple[str, int], tuple[float, float]] = {}

    def old_new(name: str, measure: Callable[[list], Any]) -> tuple[Any, Any]:
        """Both paths, adjacent and alternating which goes first (load moves both alike); the best of --repeats each."""
        best: dict[bool, Any] = {}
        for r in range(opts.repeats):
            for new in ((False, True) if r % 2 == 0 else (True, False)):
                run = measure(use_path(new, by_path))
                rate = run[0] if isinstance(run, tuple) else run
                if new not in best or rate > (best[new][0] if isinstance(best[new], tuple) else best[new]):
                    best[new] = run
        out = best[False], best[True]
        both.append((name, *(o[0] if isinstance(o, tuple) else o for o in out)))
        return out

    old_new("member + env (ppo forward)", lambda members: member_rate(spec, members[0], opts.steps))
    for term in (1, 6):
        steps = opts.steps * (3 if term > 1 else 1)
        rates[("random", term)] = old_new(f"random picker k={term} (no learning)",
                                          lambda members: random_picker_rate(spec, members, term, steps))[1]
        old, new = old_new(f"picker k={term}, fused update",
                           lambda members: picker_rate(spec, members, term, steps, opts.threads, "fused"))
        rates[("fused", term)], split[("old", term)], split[("new", term)] = new[0], old[1:], new[1:]
        rates[("eval", term)] = old_new(f"greedy evaluation k={term}", lambda members: eval_rate(spec, members, term))[1]
        use_path(True, by_path)
        if not opts.no_baselines:
            rates[("reference", term)] = picker_rate(spec, by_path[True], term, steps, opts.threads, "reference")[0]
            one.append((f"picker k={term}, reference update", rates[("reference", term)]))
            rates[("naive", term)] = naive_rate(spec, models, term, steps)
            one.append((f"naive SB3 DQN k={term}", rates[("naive", term)]))

    print(f"{opts.env}, one process, class {opts.mode} (products by {'numpy' if opts.mode == 'avx2' else 'torch'}), "
          f"torch {torch.__version__}, threads {opts.threads}, {opts.clock} clock")
    print(f"old: the torch path (SubPolicy fast_path=False, FAST_CHOOSER False); new: the numpy fast paths; "
          f"best of {opts.repeats} each"
          + ("" if opts.mode == "avx2" else " (not taken outside avx2: both columns are the torch path)"))
    print(f"{'measurement, env steps/s':<38}{'old':>9}{'new':>9}{'new/old':>9}{'old/raw':>9}{'new/raw':>9}")
    for name, old, new in both:
        print(f"{name:<38}{old:>9.0f}{new:>9.0f}{new / old:>9.3f}{old / raw:>9.2f}{new / raw:>9.2f}")
    for name, rate in one:
        print(f"{name:<38}{'':>9}{rate:>9.0f}{'':>9}{'':>9}{rate / raw:>9.2f}")
    for term in (1, 6):
        (old_l, old_e), (new_l, new_e) = split[("old", term)], split[("new", term)]
        print(f"picker k={term}, fused: learner {old_l:.3f} -> {new_l:.3f} ms a decision ({new_l / old_l:.2f}x), "
              f"env + member {old_e:.3f} -> {new_e:.3f} ms a step (random-action env step {1e3 / raw:.3f} ms)")
    print("TD update + soft update: " + ", ".join(f"{k} {v:.3f} ms" for k, v in ms.items())
          + (f" ({ms['reference'] / ms['fused']:.2f}x)" if "reference" in ms else "")
          + f"; target <= 0.4 ms {'ok' if ms['fused'] <= 0.4 else 'MISSED'}")
    for term, target in ((1, 0.5), (6, 0.8)):
        ratio, bound = rates[("fused", term)] / raw, rates[("random", term)] / raw
        print(f"picker k={term} (fused, new) / raw env: {ratio:.2f} (target >= {target}) {'ok' if ratio >= target else 'MISSED'}; "
              f"the same env and members with no learner: {bound:.2f}; of that bound: {ratio / bound:.2f}")
    if not opts.no_baselines:
        for term in (1, 6):
            ratio = rates[("fused", term)] / rates[("naive", term)]
            print(f"picker k={term} (fused) / naive SB3 DQN k={term}: {ratio:.2f}x (target >= 1.5) "
                  f"{'ok' if ratio >= 1.5 else 'MISSED'}")

    train_fps = {term: rates[("fused", term)] for term in (1, 6)}
    eval_fps = {term: rates[("eval", term)] for term in (1, 6)}
    print(f"\nCost of one picker job by budget ({opts.eval_episodes} episodes per curve point, {opts.final_episodes} final, "
          f"episodes of {spec.max_episode_steps} steps; rates above, fused update, new path)")
    print(f"{'budget':<8}{'k':>3}{'steps':>9}{'every':>8}{'points':>7}{'eval/train steps':>18}"
          f"{'train s':>9}{'curve s':>9}{'final s':>9}{'curve share':>13}")
    for name, term, timesteps, every, points, ratio, train_s, curve_s, final_s, share in eval_cost_rows(
            spec, train_fps, eval_fps, opts.eval_episodes, opts.final_episodes):
        print(f"{name:<8}{term:>3}{timesteps:>9}{every:>8}{points:>7}{ratio:>18.2f}"
              f"{train_s:>9.0f}{curve_s:>9.0f}{final_s:>9.0f}{share:>12.0%}")


if __name__ == "__main__":
    main()
