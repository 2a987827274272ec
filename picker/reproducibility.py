"""Config ``reproducibility``: which numerical code paths a job's libraries may choose by CPU.

torch, MKL, OpenBLAS and numpy pick vectorised kernels at run time by the CPU's instruction set, and
RL training turns the last-bit differences into other policies (issue 21). Two modes:

* ``portable``: every job runs with :data:`PORTABLE_ENV`, which pins each library to its generic x86-64
  code path and to one thread, so the same config and versions give the same bits on any x86-64 CPU.
* ``machine``: the libraries choose by CPU, as they do by default; results repeat on this CPU only.

The variables must be in a process's environment before torch and numpy load, so they cannot be set
from inside a job: the Snakefile calls :func:`pin_environment` once (workflow/rules/common.smk), and
every job it starts, locally or through a cluster executor (which re-reads the Snakefile on the node),
inherits them. A job records what it actually ran with (:func:`effective_settings`, in
``results/config.json``), so a hand-run command without the pins is seen, not assumed.
"""

from __future__ import annotations

import os
from collections.abc import MutableMapping
from typing import Any

MODES = ("portable", "machine")

#: what a reader can expect from a run in each mode (stated in results/config.json and the report)
DETERMINISM = {
    "portable": "bitwise on any x86-64 CPU with these versions",
    "machine": "on this CPU only",
}

#: The environment of every job in portable mode. Measured on one machine (Xeon, AVX-512; torch 2.13,
#: numpy 2.4.6), each knob alone against the default, in separate processes (README, "Reproducibility:
#: portable or machine"): what changes bits, and what it costs (SAC training, CPU time, bench/bench_portable.py).
PORTABLE_ENV: dict[str, str] = {
    # torch's ATen kernels built for the baseline ISA instead of AVX2/AVX-512. Changes bits (matmul, tanh,
    # exp, Linear, an MLP's Adam steps): (a @ b).tanh().sum() -2.290737152 native vs -2.290803909
    # default, and a 4096-step Pendulum PPO run's weights and evaluations; avx2 and avx512 gave equal bits
    # here, but not under MKL_CBWR=COMPATIBLE. Cost: ~1.2x on SAC.
    "ATEN_CPU_CAPABILITY": "default",
    # MKL (torch's sgemm and vector math) on its code path that gives the same results on every Intel and
    # compatible CPU. Changes bits on its own (matmul, tanh, exp; PPO's weights) and still with
    # ATEN_CPU_CAPABILITY pinned. The costly knob: ~2.5x on SAC (whose 256-unit layers make it matmul-heavy).
    "MKL_CBWR": "COMPATIBLE",
    # numpy's dispatched SIMD loops off: only the X86_V2 baseline every numpy 2.4 wheel requires runs.
    # These are numpy 2.4's dispatch targets (numpy._core._multiarray_umath.__cpu_dispatch__; a test
    # checks that they still are); naming one the CPU lacks is accepted silently. Changes float64
    # exp/tanh/log1p and float32 sin/exp/tanh bits; float64 sin/cos, the ant's trajectories and PPO on
    # Pendulum unchanged. No cost measured.
    "NPY_DISABLE_CPU_FEATURES": "X86_V3 X86_V4 AVX512_ICL AVX512_SPR",
    # numpy's OpenBLAS (float64 dot/matmul, e.g. pybullet_envs' body-frame rotations) on its generic
    # x86-64 kernels (core "Katmai" instead of "SkylakeX" here). Changes a 128x128 float32 matmul's bits and
    # AntBulletEnv-v0's observations over 300 steps of fixed actions. No cost measured.
    "OPENBLAS_CORETYPE": "Prescott",
    # oneDNN capped at SSE4.1 (both spellings: oneDNN 3 reads ONEDNN_, older builds DNNL_). No effect
    # measured: torch's float32 Linear goes to MKL, not oneDNN. Pinned for any path that does reach it.
    "ONEDNN_MAX_CPU_ISA": "SSE41",
    "DNNL_MAX_CPU_ISA": "SSE41",
    # one thread in every library pool, so no reduction is split by core count. No effect measured at
    # these sizes (1 vs 2 threads equal); torch's own threads are the config's ``threads`` (default 1).
    "OMP_NUM_THREADS": "1",
    "MKL_NUM_THREADS": "1",
    "OPENBLAS_NUM_THREADS": "1",
}


class ReproducibilityError(ValueError):
    """A reproducibility mode that is not one of :data:`MODES`."""


def _check_mode(mode: str) -> str:
    if mode not in MODES:
        raise ReproducibilityError(f"reproducibility mode {mode!r} (config key `reproducibility`) is not known; "
                                   f"accepted: {', '.join(MODES)}")
    return mode


def pinned_environment(mode: str) -> dict[str, str]:
    """The variables ``mode`` sets in every job's environment: :data:`PORTABLE_ENV`, or nothing for ``machine``
    (the libraries then choose by CPU, and a caller's own settings are left as they are)."""
    return dict(PORTABLE_ENV) if _check_mode(mode) == "portable" else {}


def pin_environment(mode: str, environ: MutableMapping[str, str] | None = None) -> dict[str, str]:
    """Put ``mode``'s variables into ``environ`` (default ``os.environ``, which every job started afterwards
    inherits), overriding the caller's values; return what was set. Call it before any job starts."""
    environ = os.environ if environ is None else environ
    pins = pinned_environment(mode)
    environ.update(pins)
    return pins


def _numpy_dispatch() -> tuple[list[str], list[str]]:
    """(numpy's dispatch targets in this build, those this process runs): the second is empty when
    NPY_DISABLE_CPU_FEATURES holds numpy to its baseline."""
    from numpy._core._multiarray_umath import __cpu_dispatch__, __cpu_features__

    return list(__cpu_dispatch__), [f for f in __cpu_dispatch__ if __cpu_features__.get(f)]


def effective_settings(mode: str, environ: MutableMapping[str, str] | None = None) -> dict[str, Any]:
    """What this process runs with, for ``results/config.json``: the mode, each pinned variable as the
    process sees it (None: unset), torch's CPU capability, numpy's active dispatch targets, and the
    determinism class. In portable mode a variable that does not hold its pinned value (a command run by
    hand without the Snakefile) is listed under ``not_pinned`` and the class falls back to ``machine``'s."""
    import torch

    environ = os.environ if environ is None else environ
    dispatch, active = _numpy_dispatch()
    expected = pinned_environment(mode)
    not_pinned = [name for name, value in expected.items() if environ.get(name) != value]
    return {
        "mode": mode,
        "determinism": DETERMINISM["machine" if not_pinned else mode],
        "env": {name: environ.get(name) for name in PORTABLE_ENV},
        "not_pinned": not_pinned,
        "torch_cpu_capability": torch.backends.cpu.get_cpu_capability(),
        "torch_threads": torch.get_num_threads(),
        "numpy_dispatch": dispatch,
        "numpy_dispatch_active": active,
    }


def shell_exports(mode: str) -> str:
    """``export NAME=value`` lines of ``mode``'s pins, for a command run by hand:
    ``eval "$(python -m picker.reproducibility portable)"`` gives a shell what every job of the DAG gets."""
    import shlex

    return "\n".join(f"export {name}={shlex.quote(value)}" for name, value in pinned_environment(mode).items())


if __name__ == "__main__":
    import sys

    print(shell_exports(sys.argv[1] if len(sys.argv) > 1 else "portable"))
