"""Where the bits diverge between CPU levels, op by op (issue 32): ``python tools/bits_by_level.py``.

Each *setting* is a caller's environment that makes this CPU's libraries take another code path (torch's
ATen kernels, MKL's branch, numpy's dispatched loops, OpenBLAS's core type), run in its own process with
every variable of :data:`picker.reproducibility.PINNED_NAMES` cleared first, as
``bench/bench_portable.py`` does. Each *op* hashes its float outputs (sha256 of the bytes, 6 hex digits):

* ``gemm MxKxN``: a float32 ``a @ b`` on inputs drawn by numpy (its generator does not dispatch by CPU);
* ``tanh``/``exp``: torch's float32 vector math; ``randn``: torch's normal sampler; ``orth``: SB3's
  ``nn.init.orthogonal_`` of a 256x256 layer (a QR through MKL's LAPACK);
* ``sqrt``: torch's float32 square root (Adam's denominator); ``adam``: 20 steps of ``torch.optim.Adam`` as SB3
  builds it;
* ``sac``: SB3 SAC on Pendulum-v1, 130 steps (20 gradient steps of 256-unit layers, batches of 64); ``ppo``: SB3
  PPO on Pendulum-v1, 256 steps (one rollout and its update); ``trpo``: sb3-contrib's TRPO, 256 steps (conjugate
  gradient, Hessian-vector products, line search); the parameters' bytes after training;
* ``td``: 30 of the picker's reference TD updates (:func:`picker.pickers.dqn.td_update`) on a fixed batch;
  ``dqn``: the picker as its jobs train it (:func:`picker.pickers.learner.train`, the fused update), 150 steps
  (50 decisions, 18 updates);
* ``ant``: 100 steps of AntBulletEnv-v0 under fixed actions, every observation's bytes (numpy float64 and
  OpenBLAS in pybullet_envs' body-frame rotations).

The last two rows are the classes (picker/reproducibility.py): ``portable``, and ``avx2`` with torch's products
through numpy (picker/blas.py). A cell reads ``=`` when it equals the first row (this CPU's native level). The last column is MKL's own
account of its branch (``MKL_VERBOSE``'s ``CNR:`` field): on a non-Intel CPU MKL honours only ``AUTO`` and
``COMPATIBLE``, and falls back to ``AUTO`` for any other branch, as Intel's documentation says.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from picker.reproducibility import AVX2_ENV, PORTABLE_ENV, unpinned_environment  # noqa: E402  (no torch/numpy import)

NPY_ABOVE_V3 = "X86_V4 AVX512_ICL AVX512_SPR"
SETTINGS: dict[str, dict[str, str]] = {
    "native": {},
    "ATen avx2": {"ATEN_CPU_CAPABILITY": "avx2"},
    "ATen default": {"ATEN_CPU_CAPABILITY": "default"},
    "MKL_CBWR=AVX2": {"MKL_CBWR": "AVX2"},
    "MKL_CBWR=COMPATIBLE": {"MKL_CBWR": "COMPATIBLE"},
    "MKL_ENABLE_INSTRUCTIONS=AVX2": {"MKL_ENABLE_INSTRUCTIONS": "AVX2"},
    "numpy <= X86_V3": {"NPY_DISABLE_CPU_FEATURES": NPY_ABOVE_V3},
    "numpy baseline": {"NPY_DISABLE_CPU_FEATURES": PORTABLE_ENV["NPY_DISABLE_CPU_FEATURES"]},
    "OpenBLAS Haswell": {"OPENBLAS_CORETYPE": "Haswell"},
    "OpenBLAS Prescott": {"OPENBLAS_CORETYPE": "Prescott"},
    "AVX2 floor (all)": {"ATEN_CPU_CAPABILITY": "avx2", "MKL_CBWR": "AVX2", "NPY_DISABLE_CPU_FEATURES": NPY_ABOVE_V3,
                         "OPENBLAS_CORETYPE": "Haswell", "ONEDNN_MAX_CPU_ISA": "AVX2", "DNNL_MAX_CPU_ISA": "AVX2"},
    "portable": dict(PORTABLE_ENV),
    "avx2 class": dict(AVX2_ENV),
}
OPS = ("gemm 256x28x256", "gemm 256x256x256", "gemm 64x64x64", "gemm 1x28x64", "tanh", "exp", "sqrt", "randn",
       "orth", "adam", "sac", "ppo", "trpo", "td", "dqn", "ant")


def _digest(*arrays) -> str:
    h = hashlib.sha256()
    for array in arrays:
        h.update(memoryview(array).cast("B") if not hasattr(array, "tobytes") else array.tobytes())
    return h.hexdigest()[:6]


def _params(model) -> str:
    return _digest(*[p.detach().numpy() for p in model.parameters()])


def child(ops: list[str]) -> dict[str, str]:
    import numpy as np
    import torch

    from picker.reproducibility import activate

    activate()  # the avx2 class: torch's products through numpy, as every job of it
    torch.set_num_threads(1)
    rng = np.random.default_rng(0)
    out: dict[str, str] = {}

    def f32(*shape):
        return torch.from_numpy(rng.standard_normal(shape).astype(np.float32))

    seconds: dict[str, float] = {}
    for op in ops:
        started = time.process_time()
        if op.startswith("gemm"):
            m, k, n = (int(v) for v in op.split()[1].split("x"))
            out[op] = _digest((f32(m, k) @ f32(k, n)).numpy())
        elif op in ("tanh", "exp"):
            out[op] = _digest(getattr(torch, op)(f32(4096)).numpy())
        elif op == "sqrt":  # Adam's denominator: exp_avg_sq.sqrt()
            x = f32(4109).abs()
            out[op] = _digest(x.sqrt().numpy(), torch.sqrt(x[:7]).numpy(), x.clone().sqrt_().numpy())
        elif op == "adam":  # torch.optim.Adam as SB3 builds it (single-tensor on the CPU), 20 steps
            torch.manual_seed(0)
            w = torch.nn.Parameter(f32(64, 64))
            optimizer = torch.optim.Adam([w], lr=3e-4)
            for _ in range(20):
                optimizer.zero_grad()
                (w.tanh() ** 2).sum().backward()
                optimizer.step()
            out[op] = _digest(w.detach().numpy())
        elif op == "randn":
            torch.manual_seed(0)
            out[op] = _digest(torch.randn(4096).numpy())
        elif op == "orth":
            torch.manual_seed(0)
            w = torch.empty(256, 256)
            torch.nn.init.orthogonal_(w, gain=np.sqrt(2))
            out[op] = _digest(w.numpy())
        elif op in ("sac", "ppo", "trpo"):
            import gymnasium as gym
            from sb3_contrib import TRPO
            from stable_baselines3 import PPO, SAC

            env = gym.make("Pendulum-v1")
            if op == "sac":  # 20 gradient steps on batches of 64 (sized for QEMU, which runs it ~25x slower)
                model = SAC("MlpPolicy", env, seed=0, device="cpu", learning_starts=110, batch_size=64)
            elif op == "ppo":
                model = PPO("MlpPolicy", env, seed=0, device="cpu", n_steps=256, batch_size=64, n_epochs=2)
            else:  # conjugate gradient, Hessian-vector products, the line search's sqrt, the value function's Adam
                model = TRPO("MlpPolicy", env, seed=0, device="cpu", n_steps=256, batch_size=128, cg_max_steps=5)
            model.learn(130 if op == "sac" else 256)  # PPO, TRPO: one rollout of n_steps and its update
            out[op] = _params(model.policy)
        elif op == "td":
            from picker.pickers.dqn import QNetwork, td_update

            torch.manual_seed(0)
            qnet, target = QNetwork(28, 3, (64, 64)), QNetwork(28, 3, (64, 64))
            target.load_state_dict(qnet.state_dict())
            optimizer = torch.optim.Adam(qnet.parameters(), lr=1e-3)
            batch = (f32(128, 28), torch.from_numpy(rng.integers(0, 3, (128, 1))), f32(128), f32(128, 28),
                     torch.full((128,), 0.99))
            for _ in range(30):
                td_update(qnet, target, optimizer, batch, 1.0)
            out[op] = _params(qnet)
        elif op == "dqn":  # the picker as its jobs train it (the fused TD update, AdamW), 150 steps, k = 3
            import gymnasium as gym
            from stable_baselines3 import PPO, SAC

            from picker.pickers.env import PickerEnv
            from picker.pickers.learner import PickerArgs, train
            from picker.subpolicy import SubPolicy

            env = gym.make("Pendulum-v1")
            members = [SubPolicy(name, cls("MlpPolicy", env, seed=i, device="cpu").policy, env.action_space)
                       for i, (name, cls) in enumerate((("ppo", PPO), ("sac", SAC)))]
            args = PickerArgs(term=3, timesteps=150, curve=False, eval_every=4000, eval_episodes=1, threads=1,
                              batch_size=32, seed=0)
            result = train(PickerEnv(gym.make("Pendulum-v1"), members, 3),
                           PickerEnv(gym.make("Pendulum-v1"), members, 3), args)
            out[op] = _params(result.qnet)
        elif op == "ant":
            from picker.envspec import load_spec

            env = load_spec("AntBulletEnv-v0").make()
            obs, _ = env.reset(seed=0)
            actions = rng.uniform(-1, 1, (100, env.action_space.shape[0])).astype(np.float32)
            seen = [obs]
            for action in actions:
                obs, *_ = env.step(action)
                seen.append(obs)
            out[op] = _digest(np.asarray(seen))
        seconds[op] = round(time.process_time() - started, 2)
    print("seconds " + json.dumps(seconds), file=sys.stderr)  # CPU seconds an op (tools/cpu_paths.py prints them)
    a = torch.ones(64, 64)
    a @ a  # MKL_VERBOSE, if set, reports this call's branch on stdout
    if os.environ.get("PICKER_MAPS_OUT"):  # tools/cpu_paths.py: where each library lies in this (emulated) process
        Path(os.environ["PICKER_MAPS_OUT"]).write_text(Path("/proc/self/maps").read_text())
    return out


def run(setting: dict[str, str], ops: list[str]) -> tuple[dict[str, str], str]:
    environ = {k: v for k, v in unpinned_environment().items() if not k.startswith("MKL_")}
    environ.update(setting)
    environ["MKL_VERBOSE"] = "1"
    done = subprocess.run([sys.executable, __file__, "--child", *ops], env=environ, capture_output=True, text=True,
                          cwd=ROOT)
    if done.returncode != 0:
        raise RuntimeError(done.stderr[-3000:])
    lines = done.stdout.strip().splitlines()
    cnr = [part for line in lines if line.startswith("MKL_VERBOSE SGEMM") for part in line.split() if part.startswith("CNR:")]
    result = next(json.loads(line) for line in reversed(lines) if line.startswith("{"))
    return result, (cnr[-1] if cnr else "no call")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--only", choices=OPS, action="append", help="these ops only")
    parser.add_argument("--child", nargs="*", help=argparse.SUPPRESS)
    opts = parser.parse_args()
    if opts.child is not None:
        print(json.dumps(child(opts.child)))
        return
    ops = opts.only or list(OPS)
    cpu = next((line.split(":", 1)[1].strip() for line in Path("/proc/cpuinfo").read_text().splitlines()
                if line.startswith("model name")), "?")
    print(f"CPU: {cpu}; '=' : the same bits as native")
    widths = [max(len(op), 6) for op in ops]
    print(f"{'setting':<30}" + " ".join(f"{op:>{w}}" for op, w in zip(ops, widths)) + "  MKL")
    base = None
    for name, setting in SETTINGS.items():
        result, cnr = run(setting, ops)
        base = base or result
        cells = ["=" if result[op] == base[op] and name != "native" else result[op] for op in ops]
        print(f"{name:<30}" + " ".join(f"{c:>{w}}" for c, w in zip(cells, widths)) + f"  {cnr}", flush=True)


if __name__ == "__main__":
    main()
