"""Cost of ``reproducibility: portable`` against ``machine``: CPU seconds of the same work in both modes.

Run: ``python bench/bench_portable.py [--env AntBulletEnv-v0] [--repeats 1]``. Each measurement runs in its own
subprocess, because the pinned variables (picker/reproducibility.py) act only when set before torch and numpy
load: ``machine`` with every pinned variable removed from the environment (the libraries choose by CPU),
``portable`` with :data:`picker.reproducibility.PORTABLE_ENV`. The two modes alternate, in the same run, so
a busy machine slows both alike. Work measured, on one core each:

* ``sb3 ppo``: SB3's PPO (MlpPolicy, SB3 defaults), ``--ppo-steps`` env steps.
* ``sb3 sac``: SB3's SAC (MlpPolicy, SB3 defaults, learning_starts 100), ``--sac-steps`` env steps.
* ``picker k=K``: :func:`picker.pickers.learner.train` over three untrained members (PPO, TRPO, SAC policies
  with action heads redrawn from N(0, 1), as bench/bench_picker.py), no curve evaluations, ``--picker-steps``
  env steps (k=6: 2x).

Times are the child's CPU time (``time.process_time``) around the work alone (imports and model building
excluded). The ratio portable / machine is the slowdown; > 1.15 on the default DAG's work means ``machine``
should be the default (issue 21).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from picker.reproducibility import PORTABLE_ENV, pinned_environment  # noqa: E402  (no torch/numpy import)

WORKLOADS = ("sb3 ppo", "sb3 sac", "picker k=1", "picker k=6")


def child(workload: str, env_name: str, steps: int) -> dict:
    """Run one workload in this process and return its CPU seconds and the settings it ran under."""
    import numpy as np
    import torch

    from picker.envspec import load_spec
    from picker.reproducibility import _numpy_dispatch

    torch.set_num_threads(1)
    spec = load_spec(env_name)
    if workload.startswith("sb3"):
        from stable_baselines3 import PPO, SAC

        env = spec.make()
        model = (PPO("MlpPolicy", env, seed=0, device="cpu") if workload == "sb3 ppo"
                 else SAC("MlpPolicy", env, seed=0, device="cpu", learning_starts=100))
        start = time.process_time()
        model.learn(steps)
        seconds = time.process_time() - start
    else:
        from picker.pickers.env import PickerEnv
        from picker.pickers.learner import PickerArgs, train
        from picker.subpolicy import SubPolicy, algo_class

        term = int(workload.split("=")[1])
        probe = spec.make()
        models = {algo: algo_class(algo)("MlpPolicy", probe, seed=0, device="cpu") for algo in ("ppo", "trpo", "sac")}
        torch.manual_seed(0)
        for model in models.values():  # walking-length episodes, as bench/bench_picker.py
            head = model.policy.action_net if hasattr(model.policy, "action_net") else model.policy.actor.mu
            with torch.no_grad():
                head.weight.normal_(0.0, 1.0)
                head.bias.zero_()
        members = [SubPolicy(name, model.policy, probe.action_space) for name, model in models.items()]
        args = PickerArgs(term=term, timesteps=steps, curve=False, eval_every=10 * steps, eval_episodes=1, threads=1)
        env, eval_env = PickerEnv(spec.make(), members, term), PickerEnv(spec.make(), members, term)
        start = time.process_time()
        train(env, eval_env, args, clock=time.process_time)
        seconds = time.process_time() - start
    return {"seconds": seconds, "steps": steps, "torch": torch.backends.cpu.get_cpu_capability(),
            "numpy_active": _numpy_dispatch()[1], "np": np.__version__}


def measure(workload: str, mode: str, env_name: str, steps: int) -> dict:
    """One workload in a fresh process whose environment is ``mode``'s (pinned variables cleared for machine)."""
    environ = {k: v for k, v in os.environ.items() if k not in PORTABLE_ENV}
    environ.update(pinned_environment(mode))
    out = subprocess.run([sys.executable, __file__, "--child", workload, "--env", env_name, "--steps", str(steps)],
                         env=environ, capture_output=True, text=True, cwd=ROOT)
    if out.returncode != 0:
        raise RuntimeError(f"{workload} ({mode}) failed:\n{out.stderr[-3000:]}")
    return json.loads(out.stdout.strip().splitlines()[-1])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--env", default="AntBulletEnv-v0")
    parser.add_argument("--ppo-steps", type=int, default=4096)
    parser.add_argument("--sac-steps", type=int, default=1000)
    parser.add_argument("--picker-steps", type=int, default=3000)
    parser.add_argument("--repeats", type=int, default=1, help="pairs per workload; the smallest time of each mode counts")
    parser.add_argument("--only", choices=WORKLOADS, action="append", help="measure only these workloads")
    parser.add_argument("--child", choices=WORKLOADS, help=argparse.SUPPRESS)
    parser.add_argument("--steps", type=int, help=argparse.SUPPRESS)
    opts = parser.parse_args()
    if opts.child:
        print(json.dumps(child(opts.child, opts.env, opts.steps)))
        return
    steps = {"sb3 ppo": opts.ppo_steps, "sb3 sac": opts.sac_steps, "picker k=1": opts.picker_steps,
             "picker k=6": 2 * opts.picker_steps}
    print(f"{opts.env}, CPU seconds of the work alone, best of {opts.repeats} per mode (modes alternate)")
    print(f"{'work':<12} {'steps':>6} {'machine s':>10} {'portable s':>11} {'portable/machine':>17}   kernels (machine -> portable)")
    totals = {"machine": 0.0, "portable": 0.0}
    for workload in opts.only or WORKLOADS:
        best: dict[str, dict] = {}
        for r in range(opts.repeats):
            for mode in (("machine", "portable") if r % 2 == 0 else ("portable", "machine")):
                run = measure(workload, mode, opts.env, steps[workload])
                if mode not in best or run["seconds"] < best[mode]["seconds"]:
                    best[mode] = run
        m, p = best["machine"], best["portable"]
        totals["machine"] += m["seconds"]
        totals["portable"] += p["seconds"]
        print(f"{workload:<12} {steps[workload]:>6} {m['seconds']:>10.2f} {p['seconds']:>11.2f} "
              f"{p['seconds'] / m['seconds']:>17.3f}   torch {m['torch']} -> {p['torch']}, "
              f"numpy {'+'.join(m['numpy_active']) or 'baseline'} -> {'+'.join(p['numpy_active']) or 'baseline'}")
    print(f"{'all':<12} {'':>6} {totals['machine']:>10.2f} {totals['portable']:>11.2f} "
          f"{totals['portable'] / totals['machine']:>17.3f}")


if __name__ == "__main__":
    main()
