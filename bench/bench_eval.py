"""Would lockstep evaluation pay? Greedy picker evaluation, episode after episode vs all episodes in lockstep.

Run: ``python bench/bench_eval.py [--episodes 10] [--terms 1 6]``. Prints env steps per CPU-second of

* ``sequential``: :func:`picker.pickers.learner.evaluate`, what every curve point and final evaluation
  runs: one episode after another, one Q forward per decision and one member forward per step;
* ``lockstep``: the same episodes' count on as many envs at once, stepping together: one batched Q
  forward for every env that needs a decision, one batched forward per member for the envs it drives.
  A prototype for this measurement only: its episodes start from other seeds, and batched matrix
  products may round differently from one-row ones, so its returns would not equal the pipeline's.

Both use the same untrained SB3 members as ``bench_picker.py`` (action heads redrawn so that episodes
last) and a fresh Q-network; the env steps themselves (pybullet) cannot be batched, so the most
lockstep can save is the torch overhead of the forwards.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import torch

from picker.pickers.dqn import QNetwork
from picker.pickers.env import PickerEnv
from picker.pickers.learner import evaluate, greedy_chooser
from picker.envspec import load_spec
from picker.subpolicy import SubPolicy, algo_class

CLOCK = time.process_time


def members_for(spec) -> list[SubPolicy]:
    probe = spec.make()
    torch.manual_seed(0)
    out = []
    for algo in ("ppo", "trpo", "sac"):
        model = algo_class(algo)("MlpPolicy", probe, seed=0, device="cpu")
        head = model.policy.action_net if hasattr(model.policy, "action_net") else model.policy.actor.mu
        with torch.no_grad():
            head.weight.normal_(0.0, 1.0)
            head.bias.zero_()
        out.append(SubPolicy(algo, model.policy, probe.action_space))
    return out


def sequential(spec, members: list[SubPolicy], qnet: QNetwork, term: int, episodes: int, seed: int) -> tuple[int, float]:
    env = PickerEnv(spec.make(), members, term)
    start = CLOCK()
    ev = evaluate(env, greedy_chooser(qnet), episodes, seed)
    return int(ev.lengths.sum()), CLOCK() - start


@torch.inference_mode()
def lockstep(spec, members: list[SubPolicy], qnet: QNetwork, term: int, episodes: int, seed: int) -> tuple[int, float]:
    envs = [spec.make() for _ in range(episodes)]
    start = CLOCK()
    obs = [env.reset(seed=seed + i)[0] for i, env in enumerate(envs)]
    active, choice, left, steps = list(range(episodes)), [0] * episodes, [0] * episodes, 0
    while active:
        need = [i for i in active if left[i] == 0]
        if need:
            q = qnet(torch.as_tensor(np.stack([obs[i] for i in need]), dtype=torch.float32))
            for i, action in zip(need, q.argmax(1).tolist()):
                choice[i], left[i] = action, term
        for m in sorted({choice[i] for i in active}):
            driven = [i for i in active if choice[i] == m]
            member = members[m]
            actions = member._forward(torch.as_tensor(np.stack([obs[i] for i in driven]), dtype=torch.float32))
            actions = torch.clamp(actions, member._low, member._high).numpy()
            for i, action in zip(driven, actions):
                obs[i], _, terminated, truncated, _ = envs[i].step(action)
                left[i] -= 1
                steps += 1
                if terminated or truncated:
                    active.remove(i)
    return steps, CLOCK() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--env", default="AntBulletEnv-v0")
    parser.add_argument("--episodes", type=int, default=10, help="episodes per evaluation (config evaluation.episodes)")
    parser.add_argument("--terms", type=int, nargs="+", default=[1, 6])
    opts = parser.parse_args()
    torch.set_num_threads(1)
    spec = load_spec(opts.env)
    members = members_for(spec)
    torch.manual_seed(1)
    qnet = QNetwork(int(np.prod(spec.make().observation_space.shape)), len(members))
    print(f"{opts.env}, {opts.episodes} episodes, one process, torch 1 thread, CPU clock")
    print(f"{'k':>3}{'sequential steps/s':>20}{'lockstep steps/s':>18}{'lockstep / sequential':>23}")
    for term in opts.terms:
        seq_steps, seq_s = sequential(spec, members, qnet, term, opts.episodes, 1_000_000)
        lock_steps, lock_s = lockstep(spec, members, qnet, term, opts.episodes, 1_000_000)
        print(f"{term:>3}{seq_steps / seq_s:>20.0f}{lock_steps / lock_s:>18.0f}"
              f"{(lock_steps / lock_s) / (seq_steps / seq_s):>22.2f}x")


if __name__ == "__main__":
    main()
