"""Cost of ``reproducibility: portable`` and ``avx2`` against ``machine``: CPU seconds of the same work in each mode.

Run: ``python bench/bench_portable.py [--env AntBulletEnv-v0] [--repeats 1]``. Each measurement runs in its own
subprocess, because the pinned variables (picker/reproducibility.py) act only when set before torch and numpy
load: ``machine`` with every pinned variable removed from the environment (the libraries choose by CPU),
``portable`` with :data:`picker.reproducibility.PORTABLE_ENV`, ``avx2`` with :data:`~picker.reproducibility.AVX2_ENV`
(and torch's products through numpy, :mod:`picker.blas`, as every job of that class). The modes rotate, in the
same run, so a busy machine slows all alike. Work measured, on one core each:

* ``sb3 ppo``: SB3's PPO (MlpPolicy, SB3 defaults), ``--ppo-steps`` env steps.
* ``sb3 sac``: SB3's SAC (MlpPolicy, SB3 defaults, learning_starts 100), ``--sac-steps`` env steps.
* ``picker k=K``: :func:`picker.pickers.learner.train` over three untrained members (PPO, TRPO, SAC policies
  with action heads redrawn from N(0, 1), as bench/bench_picker.py), no curve evaluations, ``--picker-steps``
  env steps (k=6: 2x).

Times are the child's CPU time (``time.process_time``) around the work alone (imports and model building
excluded). The ratio mode / machine is the slowdown; issue 32 makes ``avx2`` the default only at <= 1.10 on the
default DAG's work.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from picker.reproducibility import MODES, pinned_environment, unpinned_environment  # noqa: E402  (no torch/numpy import)

WORKLOADS = ("sb3 ppo", "sb3 sac", "picker k=1", "picker k=6")


def child(workload: str, env_name: str, steps: int) -> dict:
    """Run one workload in this process and return its CPU seconds and the settings it ran under."""
    import numpy as np
    import torch

    from picker.envspec import load_spec
    from picker.reproducibility import _numpy_dispatch, activate

    activate()  # the avx2 class: torch's products through numpy, as python -m picker does in a job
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
    environ = unpinned_environment()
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
    modes = ["machine", *(m for m in MODES if m != "machine")]
    print(f"{opts.env}, CPU seconds of the work alone, best of {opts.repeats} per mode (modes rotate)")
    head = " ".join(f"{m + ' s':>11}" for m in modes) + " " + " ".join(f"{m + '/machine':>17}" for m in modes[1:])
    print(f"{'work':<12} {'steps':>6} {head}   kernels (torch, numpy) by mode")
    totals = dict.fromkeys(modes, 0.0)
    for workload in opts.only or WORKLOADS:
        best: dict[str, dict] = {}
        for r in range(opts.repeats):
            for mode in modes[r % len(modes):] + modes[:r % len(modes)]:  # each repeat starts with another mode
                run = measure(workload, mode, opts.env, steps[workload])
                if mode not in best or run["seconds"] < best[mode]["seconds"]:
                    best[mode] = run
        for mode in modes:
            totals[mode] += best[mode]["seconds"]
        base = best["machine"]["seconds"]
        kernels = "; ".join(f"{m} {best[m]['torch']}/{'+'.join(best[m]['numpy_active']) or 'baseline'}" for m in modes)
        print(f"{workload:<12} {steps[workload]:>6} " + " ".join(f"{best[m]['seconds']:>11.2f}" for m in modes) + " "
              + " ".join(f"{best[m]['seconds'] / base:>17.3f}" for m in modes[1:]) + f"   {kernels}", flush=True)
    print(f"{'all':<12} {'':>6} " + " ".join(f"{totals[m]:>11.2f}" for m in modes) + " "
          + " ".join(f"{totals[m] / totals['machine']:>17.3f}" for m in modes[1:]))

if __name__ == "__main__":
    main()
