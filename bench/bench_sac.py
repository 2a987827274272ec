"""Benchmark SAC backends on one core: SB3's SAC against SBX (JAX) and faster torch routes, same hyperparameters.

    python bench/bench_sac.py [--env AntBulletEnv-v0] [--seeds 0 1 2] [--steps 12000] [--speed-steps 3000]

What it measures, all in this one run (ratios are against ``sb3-sac`` runs of the same invocation):

* **speed**: environment steps per CPU-second of the training process (``time.process_time``: all
  its threads, so a backend that spreads onto a second core gains nothing), and per wall-second,
  over ``learn()`` with the evaluations taken out. ``steady`` counts from step ``--warmup`` on
  (after ``learning_starts``, the JIT / ``torch.compile`` warm-up and the first updates); ``total``
  includes them, as a real run pays them.
* **return at equal steps**: the deterministic return over ``--eval-episodes`` episodes at each
  ``--eval-every`` steps, on an evaluation env reset with the same seed every time (as
  ``python -m picker subpolicies``), for every seed of the ``--return-variants``. The spread over seeds
  is the noise a backend's return is judged against.

Variants (all: ``paper`` preset = SB3's SAC defaults, stated in ``SAC_HYPERPARAMS``, 256-256 ReLU
networks, one env, no normalisation):

* ``sb3-sac``: stable-baselines3's SAC as ``python -m picker subpolicies`` builds it (the baseline).
* ``sb3-sac-fused``: the same, Adam with ``fused=True`` (same update rule, one kernel).
* ``sb3-sac-compiled``: fused Adam, actor and critics wrapped in ``torch.compile``.
* ``torch-sac-lean``: :class:`LeanSAC`, SB3's SAC update with the same maths and fewer wasted
  operations: fused Adam, no gradients into the critic from the actor loss (SB3 computes and then
  discards them), the target update as two ``torch._foreach`` calls.
* ``sbx-sac``: SBX's SAC (JAX), XLA held to one thread.
* ``sb3-tqc`` / ``sbx-tqc``: sb3-contrib's TQC and SBX's TQC (25 quantiles, 2 critics, 2 dropped
  per net; both libraries' defaults), speed only unless named in ``--return-variants``.

Each measurement is its own subprocess, run one at a time, with torch, OpenMP, MKL and XLA held to
one thread before anything is imported, so that backends cannot disturb each other and a shared
2-core machine disturbs them as little as possible. Speed is never asserted in tests.

SBX is not a dependency of picker-bench; install it into a separate virtual environment (it pins
nothing that constraints.txt pins differently, but it brings JAX and ~50 other packages):

    python3 -m venv /tmp/sbx-venv
    /tmp/sbx-venv/bin/pip install -c constraints.txt torch==2.13.0
    /tmp/sbx-venv/bin/pip install -c constraints.txt -e .
    /tmp/sbx-venv/bin/pip install -c constraints.txt sbx-rl==0.28.0
    /tmp/sbx-venv/bin/python bench/bench_sac.py

Without SBX, run only the torch variants: ``--return-variants sb3-sac --speed-variants sb3-sac-fused ...``.
"""

from __future__ import annotations

import argparse
import importlib.util
import json
import os
import statistics
import subprocess
import sys
import time
from typing import Any

import numpy as np

#: SB3's SAC defaults (2.9.2), written out so that every backend gets the same values whatever its
#: own defaults: SBX's happen to agree, its policy also defaults to 256-256 ReLU and ent_coef "auto"
#: starting at 1.0, target entropy -dim(A), two critics, Adam with torch's betas and eps.
SAC_HYPERPARAMS: dict[str, Any] = {
    "learning_rate": 3e-4, "buffer_size": 1_000_000, "learning_starts": 100, "batch_size": 256,
    "tau": 0.005, "gamma": 0.99, "train_freq": 1, "gradient_steps": 1, "ent_coef": "auto",
    "target_entropy": "auto", "use_sde": False,
}
NET_ARCH = [256, 256]
#: TQC: sb3-contrib's defaults, which SBX's TQC shares.
TQC_EXTRA: dict[str, Any] = {"top_quantiles_to_drop_per_net": 2}
TQC_POLICY: dict[str, Any] = {"n_quantiles": 25, "n_critics": 2}

VARIANTS = ("sb3-sac", "sb3-sac-fused", "sb3-sac-compiled", "torch-sac-lean", "sbx-sac", "sb3-tqc", "sbx-tqc")
BASELINE = "sb3-sac"
ONE_THREAD_ENV = {
    "OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1",
    "XLA_FLAGS": "--xla_cpu_multi_thread_eigen=false intra_op_parallelism_threads=1",
    "JAX_PLATFORMS": "cpu", "TF_CPP_MIN_LOG_LEVEL": "2",
}
SBX_MISSING = ("the sbx-* variants need SBX (package sbx-rl), which picker-bench does not install. "
               "Make a separate venv as this script's docstring shows (python bench/bench_sac.py --help), "
               "or leave the sbx-* variants out of --return-variants / --speed-variants.")


# --------------------------------------------------------------------------------------------------
# the child: one training run, one JSON line on stdout
# --------------------------------------------------------------------------------------------------

def lean_sac_class():
    """SB3's SAC with the same update and less waste (defined lazily: the parent never imports torch)."""
    import torch as th
    import torch.nn.functional as F
    from stable_baselines3 import SAC

    class LeanSAC(SAC):
        """SAC whose ``train`` does SB3's arithmetic (SB3 2.9.2, ``sac.py``) with fewer operations.

        The same losses, in the same order, on the same samples. What changes: the actor loss no
        longer back-propagates into the critic's parameters (SB3 computes those gradients and the
        critic's next ``zero_grad`` discards them), the target update is ``_foreach_mul_`` and
        ``_foreach_add_`` (SB3's ``polyak_update`` per tensor: the same products and sums), all
        three Adams are fused, and the logged losses are kept as tensors until the end.
        Only for ``gradient_steps`` updates without gSDE, batch norm or n-step returns.
        """

        def _setup_model(self) -> None:
            self.policy_kwargs.setdefault("optimizer_kwargs", {})["fused"] = True
            super()._setup_model()
            if self.ent_coef_optimizer is not None:
                self.ent_coef_optimizer = th.optim.Adam([self.log_ent_coef], lr=self.lr_schedule(1), fused=True)
            self._critic_params = list(self.critic.parameters())
            self._target_params = list(self.critic_target.parameters())

        def train(self, gradient_steps: int, batch_size: int = 64) -> None:
            assert not self.use_sde and not self.batch_norm_stats, "LeanSAC: no gSDE, no batch norm"
            self.policy.set_training_mode(True)
            self._update_learning_rate([self.actor.optimizer, self.critic.optimizer, self.ent_coef_optimizer])
            logs = []
            for gradient_step in range(gradient_steps):
                data = self.replay_buffer.sample(batch_size, env=self._vec_normalize_env)
                discounts = data.discounts if data.discounts is not None else self.gamma
                actions_pi, log_prob = self.actor.action_log_prob(data.observations)
                log_prob = log_prob.reshape(-1, 1)
                ent_coef = th.exp(self.log_ent_coef.detach())
                ent_coef_loss = -(self.log_ent_coef * (log_prob + self.target_entropy).detach()).mean()
                self.ent_coef_optimizer.zero_grad()
                ent_coef_loss.backward()
                self.ent_coef_optimizer.step()
                with th.no_grad():
                    next_actions, next_log_prob = self.actor.action_log_prob(data.next_observations)
                    next_q = th.cat(self.critic_target(data.next_observations, next_actions), dim=1)
                    next_q, _ = th.min(next_q, dim=1, keepdim=True)
                    next_q = next_q - ent_coef * next_log_prob.reshape(-1, 1)
                    target_q = data.rewards + (1 - data.dones) * discounts * next_q
                current_q = self.critic(data.observations, data.actions)
                critic_loss = 0.5 * sum(F.mse_loss(q, target_q) for q in current_q)
                self.critic.optimizer.zero_grad()
                critic_loss.backward()
                self.critic.optimizer.step()
                for p in self._critic_params:  # the actor's loss needs dQ/da, not dQ/dtheta
                    p.requires_grad_(False)
                q_pi = th.cat(self.critic(data.observations, actions_pi), dim=1)
                min_q_pi, _ = th.min(q_pi, dim=1, keepdim=True)
                actor_loss = (ent_coef * log_prob - min_q_pi).mean()
                self.actor.optimizer.zero_grad()
                actor_loss.backward()
                self.actor.optimizer.step()
                for p in self._critic_params:
                    p.requires_grad_(True)
                if gradient_step % self.target_update_interval == 0:
                    with th.no_grad():
                        th._foreach_mul_(self._target_params, 1 - self.tau)
                        th._foreach_add_(self._target_params, self._critic_params, alpha=self.tau)
                logs.append(th.stack([ent_coef.squeeze(), ent_coef_loss.detach(), actor_loss.detach(), critic_loss.detach()]))
            self._n_updates += gradient_steps
            ent_coef, ent_coef_loss, actor_loss, critic_loss = th.stack(logs).mean(0).tolist()
            self.logger.record("train/n_updates", self._n_updates, exclude="tensorboard")
            self.logger.record("train/ent_coef", ent_coef)
            self.logger.record("train/actor_loss", actor_loss)
            self.logger.record("train/critic_loss", critic_loss)
            self.logger.record("train/ent_coef_loss", ent_coef_loss)

    return LeanSAC


def build_model(variant: str, env, seed: int):
    """The model of ``variant`` on ``env``, every one with :data:`SAC_HYPERPARAMS`."""
    import torch

    hyper = dict(SAC_HYPERPARAMS)
    policy_kwargs: dict[str, Any] = {"net_arch": list(NET_ARCH)}
    if variant in ("sb3-sac", "sb3-sac-fused", "sb3-sac-compiled"):
        from stable_baselines3 import SAC

        if variant != "sb3-sac":
            policy_kwargs["optimizer_kwargs"] = {"fused": True}
        model = SAC("MlpPolicy", env, seed=seed, device="cpu", policy_kwargs=policy_kwargs, **hyper)
        if variant == "sb3-sac-compiled":
            model.actor.action_log_prob = torch.compile(model.actor.action_log_prob)
            model.critic.forward = torch.compile(model.critic.forward)
            model.critic_target.forward = torch.compile(model.critic_target.forward)
        return model
    if variant == "torch-sac-lean":
        return lean_sac_class()("MlpPolicy", env, seed=seed, device="cpu", policy_kwargs=policy_kwargs, **hyper)
    if variant == "sb3-tqc":
        from sb3_contrib import TQC

        return TQC("MlpPolicy", env, seed=seed, device="cpu", policy_kwargs={**policy_kwargs, **TQC_POLICY},
                   **hyper, **TQC_EXTRA)
    if variant in ("sbx-sac", "sbx-tqc"):
        import sbx

        if variant == "sbx-sac":
            return sbx.SAC("MlpPolicy", env, seed=seed, policy_kwargs=policy_kwargs, **hyper)
        return sbx.TQC("MlpPolicy", env, seed=seed, policy_kwargs={**policy_kwargs, **TQC_POLICY}, **hyper, **TQC_EXTRA)
    raise ValueError(f"variant {variant!r} unknown; accepted: {', '.join(VARIANTS)}")


def child(job: dict[str, Any]) -> dict[str, Any]:
    """Train one variant for ``job['steps']``; time it in CPU and wall seconds, evaluations excluded."""
    import torch
    from stable_baselines3.common.callbacks import BaseCallback
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.evaluation import evaluate_policy

    from picker.envspec import load_spec
    from picker.subpolicies.train import make_envs

    torch.set_num_threads(1)
    spec = load_spec(job["env"])
    preset = spec.preset("paper", "sac")
    train_env, _ = make_envs(spec, preset, job["seed"])
    eval_env = make_vec_env(lambda: spec.make(), n_envs=1)
    model = build_model(job["variant"], train_env, job["seed"])

    class Clock(BaseCallback):
        """Marks CPU and wall time at ``warmup`` steps; evaluates (off the clock) every ``eval_every``."""

        def __init__(self) -> None:
            super().__init__()
            self.eval_cpu = self.eval_wall = 0.0
            self.warm: tuple[float, float, float, float] | None = None  # cpu, wall, eval cpu, eval wall then
            self.returns: dict[int, list[float]] = {}

        def _on_step(self) -> bool:
            if self.warm is None and self.num_timesteps >= job["warmup"]:
                self.warm = (time.process_time(), time.perf_counter(), self.eval_cpu, self.eval_wall)
            if job["eval_every"] and self.num_timesteps % job["eval_every"] == 0:
                cpu, wall = time.process_time(), time.perf_counter()
                eval_env.seed(job["eval_seed"])
                returns, _ = evaluate_policy(self.model, eval_env, n_eval_episodes=job["eval_episodes"],
                                             deterministic=True, return_episode_rewards=True, warn=False)
                self.returns[int(self.num_timesteps)] = [float(r) for r in returns]
                self.eval_cpu += time.process_time() - cpu
                self.eval_wall += time.perf_counter() - wall
            return True

    clock = Clock()
    cpu0, wall0 = time.process_time(), time.perf_counter()
    model.learn(total_timesteps=job["steps"], callback=clock)
    cpu1, wall1 = time.process_time(), time.perf_counter()
    warm_cpu, warm_wall, warm_eval_cpu, warm_eval_wall = clock.warm
    return {
        **job,
        "total_cpu": cpu1 - cpu0 - clock.eval_cpu, "total_wall": wall1 - wall0 - clock.eval_wall,
        "steady_steps": job["steps"] - job["warmup"],
        "steady_cpu": cpu1 - warm_cpu - (clock.eval_cpu - warm_eval_cpu),
        "steady_wall": wall1 - warm_wall - (clock.eval_wall - warm_eval_wall),
        "returns": clock.returns,
    }


# --------------------------------------------------------------------------------------------------
# the parent: schedule the runs one at a time, print the table
# --------------------------------------------------------------------------------------------------

def run_child(job: dict[str, Any]) -> dict[str, Any]:
    env = {**os.environ, **ONE_THREAD_ENV}
    done = subprocess.run([sys.executable, __file__, "--child", json.dumps(job)], env=env,
                          capture_output=True, text=True)
    lines = [line for line in done.stdout.splitlines() if line.startswith("{")]
    if done.returncode != 0 or not lines:
        sys.exit(f"bench_sac: {job['variant']} seed {job['seed']} failed (exit {done.returncode}):\n{done.stderr[-3000:]}")
    return json.loads(lines[-1])


def versions() -> str:
    from importlib.metadata import PackageNotFoundError, version

    found = []
    for name in ("stable_baselines3", "sb3_contrib", "torch", "sbx-rl", "jax", "jaxlib", "flax", "optax", "gymnasium", "pybullet"):
        try:
            found.append(f"{name} {version(name)}")
        except PackageNotFoundError:
            pass
    return ", ".join(found)


def fmt_ratio(value: float, base: float) -> str:
    return f"{value / base:.2f}x"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--env", default="AntBulletEnv-v0")
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2], help="seeds of the return runs")
    parser.add_argument("--steps", type=int, default=None,
                        help="steps of each return run (default: the env's budgets.quick.subpolicy.sac.timesteps)")
    parser.add_argument("--eval-every", type=int, default=None,
                        help="evaluate every N steps (default: the quick budget's checkpoint_every)")
    parser.add_argument("--eval-episodes", type=int, default=10)
    parser.add_argument("--eval-seed", type=int, default=1_000_000, help="as python -m picker subpolicies")
    parser.add_argument("--speed-steps", type=int, default=3000, help="steps of each speed-only run (seed 0)")
    parser.add_argument("--warmup", type=int, default=1000, help="steady-state timing starts at this step")
    parser.add_argument("--return-variants", nargs="*", default=["sb3-sac", "sbx-sac"], choices=VARIANTS)
    parser.add_argument("--speed-variants", nargs="*", choices=VARIANTS,
                        default=["sb3-sac-fused", "sb3-sac-compiled", "torch-sac-lean", "sb3-tqc", "sbx-tqc"])
    parser.add_argument("--child", help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child:
        print(json.dumps(child(json.loads(args.child))), flush=True)
        return

    if BASELINE not in args.return_variants:
        parser.error(f"--return-variants must include the baseline {BASELINE!r}: every ratio is against it")
    wanted = set(args.return_variants) | set(args.speed_variants)
    if any(v.startswith("sbx") for v in wanted) and importlib.util.find_spec("sbx") is None:
        sys.exit(f"bench_sac: {SBX_MISSING}")
    from picker.envspec import load_spec

    budget = load_spec(args.env).budget("quick")["subpolicy"]["sac"]
    steps = args.steps or int(budget["timesteps"])
    eval_every = args.eval_every or int(budget["checkpoint_every"])
    common = {"env": args.env, "warmup": args.warmup, "eval_seed": args.eval_seed, "eval_episodes": args.eval_episodes}

    # Interleave: seed by seed, every return variant, then one speed-only run after each seed's
    # round, so that a slow spell of the shared machine falls on all variants alike.
    jobs = []
    speed_queue = [v for v in args.speed_variants if v not in args.return_variants]
    for i, seed in enumerate(args.seeds):
        for variant in args.return_variants:
            jobs.append({**common, "variant": variant, "seed": seed, "steps": steps, "eval_every": eval_every})
        share = speed_queue[i * len(speed_queue) // len(args.seeds):(i + 1) * len(speed_queue) // len(args.seeds)]
        for variant in share:
            jobs.append({**common, "variant": variant, "seed": args.seeds[0], "steps": args.speed_steps, "eval_every": 0})

    print(f"bench_sac: {args.env}, {len(jobs)} runs one at a time, one thread each; {versions()}", flush=True)
    results: list[dict[str, Any]] = []
    started = time.perf_counter()
    for job in jobs:
        result = run_child(job)
        results.append(result)
        print(f"  {job['variant']:<17} seed {job['seed']}  {job['steps']:>6} steps  "
              f"{result['steady_steps'] / result['steady_cpu']:6.1f} steps/CPU-s steady  "
              f"({time.perf_counter() - started:5.0f} s so far)", flush=True)

    by_variant: dict[str, list[dict[str, Any]]] = {}
    for result in results:
        by_variant.setdefault(result["variant"], []).append(result)

    def rate(runs: list[dict[str, Any]], kind: str, clock: str) -> float:
        # pooled over the variant's runs: steps / seconds
        return sum(r[f"{kind}_steps"] if kind == "steady" else r["steps"] for r in runs) / sum(r[f"{kind}_{clock}"] for r in runs)

    base = by_variant[BASELINE]
    base_rates = {(k, c): rate(base, k, c) for k in ("steady", "total") for c in ("cpu", "wall")}
    print()
    print(f"Speed (steps per second of training; evaluations excluded; steady = from step {args.warmup}; "
          f"ratios against {BASELINE} in this run)")
    header = (f"{'variant':<17}{'runs':>5}{'steps':>7}{'steady/CPU-s':>14}{'ratio':>7}{'steady/wall-s':>15}{'ratio':>7}"
              f"{'total/CPU-s':>13}{'ratio':>7}{'CPU/wall':>10}")
    print(header)
    print("-" * len(header))
    for variant in [v for v in VARIANTS if v in by_variant]:
        runs = by_variant[variant]
        sc, sw, tc = rate(runs, "steady", "cpu"), rate(runs, "steady", "wall"), rate(runs, "total", "cpu")
        busy = sum(r["steady_cpu"] for r in runs) / sum(r["steady_wall"] for r in runs)
        print(f"{variant:<17}{len(runs):>5}{runs[0]['steps']:>7}{sc:>14.1f}{fmt_ratio(sc, base_rates['steady', 'cpu']):>7}"
              f"{sw:>15.1f}{fmt_ratio(sw, base_rates['steady', 'wall']):>7}{tc:>13.1f}"
              f"{fmt_ratio(tc, base_rates['total', 'cpu']):>7}{busy:>10.2f}")

    print()
    print(f"Return at equal steps (deterministic, {args.eval_episodes} episodes, eval seed {args.eval_seed}; "
          f"mean over episodes per seed, then mean +- std over seeds)")
    checkpoints = sorted({int(s) for r in results for s in r["returns"]})
    header = f"{'variant':<17}" + "".join(f"{'step ' + str(s):>24}" for s in checkpoints) + "   per seed at the last step"
    print(header)
    print("-" * len(header))
    for variant in [v for v in VARIANTS if v in args.return_variants]:
        runs = by_variant[variant]
        cells = []
        for s in checkpoints:
            means = [float(np.mean(r["returns"][str(s)])) for r in runs if str(s) in r["returns"]]
            spread = statistics.stdev(means) if len(means) > 1 else float("nan")
            cells.append(f"{np.mean(means):>12.0f} +- {spread:<6.0f}  ")
        last = ", ".join(f"{np.mean(r['returns'][str(checkpoints[-1])]):.0f}" for r in runs)
        print(f"{variant:<17}" + "".join(f"{c:>24}" for c in cells) + f"   {last}")
    print()
    print(f"(seeds {args.seeds}; speed-only runs: seed {args.seeds[0]}, {args.speed_steps} steps; "
          f"CPU/wall = cores busy during the steady window; whole benchmark {time.perf_counter() - started:.0f} s wall)")


if __name__ == "__main__":
    main()
