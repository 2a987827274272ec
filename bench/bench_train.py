"""Benchmark the sub-policy stage: raw env steps/s, each algorithm's training fps, harness overhead.

    python bench/bench_train.py [--env AntBulletEnv-v0] [--steps 4096] [--sac-steps 600] [--repeats 2]

Everything is measured in this one run, on one torch thread, so the ratios compare like with like
on a shared machine: the harness's ``train()`` (callbacks, wrappers, progress lines; its
checkpoint evaluations excluded by an interval longer than the budget) against a bare SB3
``learn()`` with the same algorithm, seed and budget. Target: overhead within 5%.
"""

from __future__ import annotations

import argparse
import contextlib
import io
import tempfile
import time
from pathlib import Path

import numpy as np
import torch

from picker.envspec import load_spec
from picker.subpolicy import algo_class
from picker.subpolicies.train import TrainArgs, make_envs, train
from picker.subpolicies.networks import policy_kwargs


def raw_steps_per_second(env_name: str, steps: int) -> float:
    env = load_spec(env_name).make(seed=0)
    actions = [env.action_space.sample() for _ in range(steps)]
    started = time.perf_counter()
    for action in actions:
        _, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            env.reset()
    return steps / (time.perf_counter() - started)


def bare_learn_seconds(env_name: str, algo: str, steps: int) -> float:
    spec = load_spec(env_name)
    preset = spec.preset("paper", algo)
    train_env, _ = make_envs(spec, preset, seed=0)
    model = algo_class(algo)("MlpPolicy", train_env, seed=0, device="cpu", policy_kwargs=policy_kwargs(algo, "mlp"))
    started = time.perf_counter()
    model.learn(total_timesteps=steps)
    return time.perf_counter() - started


def harness_learn_seconds(env_name: str, algo: str, steps: int, out: Path) -> float:
    args = TrainArgs(env=env_name, algo=algo, arch="mlp", seed=0, out=out, timesteps=steps,
                     checkpoint_every=10 * steps, eval_episodes=1)
    with contextlib.redirect_stdout(io.StringIO()):  # keep the table readable; progress lines go nowhere
        return train(args)["train_s"]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--env", default="AntBulletEnv-v0")
    parser.add_argument("--steps", type=int, default=4096, help="PPO/TRPO budget (a multiple of n_steps=2048)")
    parser.add_argument("--sac-steps", type=int, default=600)
    parser.add_argument("--repeats", type=int, default=2, help="alternating bare/harness runs; the best of each is kept")
    args = parser.parse_args()
    torch.set_num_threads(1)

    raw = raw_steps_per_second(args.env, 3000)
    print(f"{args.env}: raw env steps/s (random actions) {raw:,.0f}")
    print(f"{'algo':<6}{'steps':>7}{'bare fps':>10}{'harness fps':>13}{'overhead':>10}")
    with tempfile.TemporaryDirectory() as tmp:
        for algo in ("ppo", "trpo", "sac"):
            steps = args.sac_steps if algo == "sac" else args.steps
            bare, harness = [], []
            for repeat in range(args.repeats):
                bare.append(bare_learn_seconds(args.env, algo, steps))
                harness.append(harness_learn_seconds(args.env, algo, steps, Path(tmp) / f"{algo}{repeat}"))
            b, h = min(bare), min(harness)
            print(f"{algo:<6}{steps:>7}{steps / b:>10,.0f}{steps / h:>13,.0f}{h / b - 1:>+10.1%}")
    print(f"(min of {args.repeats} alternating runs each; overhead = harness time / bare time - 1; target within 5%)")


if __name__ == "__main__":
    np.set_printoptions(precision=3)
    main()
