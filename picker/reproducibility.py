"""Config ``reproducibility``: which numerical code paths a job's libraries may choose by CPU.

torch, MKL, OpenBLAS and numpy pick vectorised kernels at run time by the CPU's instruction set, and
RL training turns the last-bit differences into other policies (issue 21). Three modes:

* ``portable``: every job runs with :data:`PORTABLE_ENV`, which pins each library to its generic x86-64
  code path and to one thread, so the same config and versions give the same bits on any x86-64 CPU.
* ``avx2``: every job runs with :data:`AVX2_ENV`: torch's and numpy's AVX2 kernels, OpenBLAS held at its
  Haswell core type, and torch's matrix products and QR computed by numpy's OpenBLAS instead of MKL
  (:mod:`picker.blas`: MKL's kernels depend on the CPU's vendor, and on AMD it has no AVX2 branch that
  reproduces). The same bits on any x86-64 CPU with AVX2 and FMA (x86-64-v3), Intel or AMD, at about
  machine's cost; a job on a CPU without them stops before any compute (:func:`check_cpu`).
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

MODES = ("portable", "avx2", "machine")

#: what a reader can expect from a run in each mode (stated in results/config.json and the report)
DETERMINISM = {
    "portable": "bitwise on any x86-64 CPU with these versions",
    "avx2": "bitwise on any x86-64 CPU with AVX2 and FMA (x86-64-v3, Intel or AMD) with these versions",
    "machine": "on this CPU only",
}

#: The CPUs each class's promise was checked on, and how: a promise holds only as far as it was checked (issue 36).
#: real: the golden digests of tests/portable/ (the smoke run up to the pickers) recomputed on that CPU;
#: emulated: qemu-x86_64 -cpu MODEL (TCG, instruction by instruction, the model's vendor and feature bits in its
#: CPUID), tools/bits_by_level.py's ops and short PPO, TRPO, SAC, DQN and ant runs equal to the native bits and
#: no CPU-dependent path on the way (tools/cpu_paths.py), in CI (tests/portable/emulated.sh).
CHECKED_ON: dict[str, list[str]] = {
    "portable": ["real: AMD EPYC (AVX-512)", "emulated: Intel Haswell-v4 (AVX2, no AVX-512)",
                 "emulated: AMD EPYC-v1 (Zen 1, AVX2)", "emulated: Intel Nehalem-v2 (pre-AVX)"],
    "avx2": ["real: AMD EPYC (AVX-512)", "emulated: Intel Haswell-v4 (AVX2, no AVX-512)",
             "emulated: AMD EPYC-v1 (Zen 1, AVX2)"],
    "machine": [],
}

#: the CPU flags (/proc/cpuinfo) the avx2 class needs: the kernels it pins use them
AVX2_FLAGS = ("avx2", "fma")

#: The environment of every job in portable mode: each library on its generic x86-64 path. Which knob changes which
#: bits, and what the class costs: docs/reproducibility.md (its measurements: docs/measurements.md).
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
    # torch's square roots correctly rounded by numpy (picker/vml.py) instead of MKL's vector maths, whose kernel
    # starts from rsqrtps, an approximation that differs between Intel, AMD and an emulator: every Adam step
    # differed under an emulated Intel and AMD CPU (issue 36; tools/cpu_paths.py finds such paths).
    "PICKER_VECTOR_MATH": "numpy",
    # glibc's libm on its SSE2 variants: it picks __exp_fma, __sin_fma, ... by CPU (ifunc), and they round
    # otherwise. AntBulletEnv-v0's observations (pybullet's and pybullet_envs' exp/sin/cos/atan2) over 300 steps
    # differed under an emulated pre-AVX CPU (qemu Nehalem-v2) and equal it with these features masked (issue 36).
    "GLIBC_TUNABLES": "glibc.cpu.hwcaps=-AVX,-AVX2,-FMA,-FMA4",
    # one thread in every library pool, so no reduction is split by core count. No effect measured at
    # these sizes (1 vs 2 threads equal); torch's own threads are the config's ``threads`` (default 1).
    "OMP_NUM_THREADS": "1",
    "MKL_NUM_THREADS": "1",
    "OPENBLAS_NUM_THREADS": "1",
}


#: The environment of every job in the avx2 class: each library on its AVX2 code path, and MKL out of the numbers.
#: What each knob does and what it was measured to change: tools/bits_by_level.py and docs/reproducibility.md.
AVX2_ENV: dict[str, str] = {
    # torch's ATen kernels built for AVX2 (on the CPUs that have AVX-512 they would take those): the same bits
    # as AVX-512's in every op tools/bits_by_level.py probes on an AMD EPYC, SAC, PPO and the TD update included.
    "ATEN_CPU_CAPABILITY": "avx2",
    # torch's matrix products and QR through numpy (picker/blas.py), not MKL: MKL dispatches by vendor, and
    # honours MKL_CBWR=AVX2 only on Intel CPUs (MKL_VERBOSE reports CNR:AUTO on AMD). A call the routing misses
    # still goes to MKL's vendor-neutral branch (tests/test_blas.py requires there be none in any job kind).
    "PICKER_BLAS": "numpy",
    # torch's square roots correctly rounded by numpy, not MKL's vector maths (VML: rsqrtps, by vendor; picker/vml.py)
    "PICKER_VECTOR_MATH": "numpy",
    "MKL_CBWR": "COMPATIBLE",
    # numpy's dispatched loops up to X86_V3 (AVX2, FMA): its AVX-512 targets off.
    "NPY_DISABLE_CPU_FEATURES": "X86_V4 AVX512_ICL AVX512_SPR",
    # numpy's OpenBLAS, which now computes torch's products too, on its Haswell kernels: the ones OpenBLAS also
    # runs on AMD Zen, whatever it would choose by CPU (SkylakeX here).
    "OPENBLAS_CORETYPE": "Haswell",
    "ONEDNN_MAX_CPU_ISA": "AVX2",
    "DNNL_MAX_CPU_ISA": "AVX2",
    "OMP_NUM_THREADS": "1",
    "MKL_NUM_THREADS": "1",
    "OPENBLAS_NUM_THREADS": "1",
}

#: every variable some mode pins (cleared by whoever measures a mode against the CPU's own choice)
PINNED_NAMES: tuple[str, ...] = tuple(dict.fromkeys([*PORTABLE_ENV, *AVX2_ENV]))
_PINS = {"portable": PORTABLE_ENV, "avx2": AVX2_ENV, "machine": {}}


def unpinned_environment(environ: MutableMapping[str, str] | None = None) -> dict[str, str]:
    """A copy of ``environ`` (default ``os.environ``) without any variable a class pins: where the libraries choose
    by CPU, the start of every measurement of a mode or a CPU level against the CPU's own choice."""
    return {k: v for k, v in (os.environ if environ is None else environ).items() if k not in PINNED_NAMES}


class ReproducibilityError(ValueError):
    """A reproducibility mode that is not one of :data:`MODES`."""


def _check_mode(mode: str) -> str:
    if mode not in MODES:
        raise ReproducibilityError(f"reproducibility mode {mode!r} (config key `reproducibility`) is not known; "
                                   f"accepted: {', '.join(MODES)}")
    return mode


def pinned_environment(mode: str) -> dict[str, str]:
    """The variables ``mode`` sets in every job's environment: :data:`PORTABLE_ENV`, :data:`AVX2_ENV`, or
    nothing for ``machine`` (the libraries then choose by CPU, and a caller's own settings are left as they are)."""
    return dict(_PINS[_check_mode(mode)])


def cpu_flags() -> set[str] | None:
    """This CPU's flags from /proc/cpuinfo (None where there is none to read)."""
    try:
        with open("/proc/cpuinfo") as handle:
            text = handle.read()
    except OSError:
        return None
    line = next((line for line in text.splitlines() if line.startswith("flags")), None)
    return set(line.split(":", 1)[1].split()) if line else None


def check_cpu(mode: str, flags: set[str] | None = None) -> None:
    """Stop before any compute when this CPU lacks what ``mode`` promises bits on (avx2: AVX2 and FMA)."""
    if _check_mode(mode) != "avx2":
        return
    flags = cpu_flags() if flags is None else flags
    if flags is None:
        return  # not Linux: nothing to read; the kernels themselves would fail on such a CPU
    missing = [flag for flag in AVX2_FLAGS if flag not in flags]
    if missing:
        raise ReproducibilityError(f"reproducibility avx2 (config key `reproducibility`) needs a CPU with "
                                   f"{' and '.join(f.upper() for f in AVX2_FLAGS)}; this one lacks "
                                   f"{', '.join(f.upper() for f in missing)}. Accepted here: portable (any x86-64 "
                                   "CPU, slower) or machine (this CPU only)")


#: the variable of :data:`AVX2_ENV` that turns the routing of torch's products through numpy on in a job
BLAS_VARIABLE = "PICKER_BLAS"
#: the variable of both classes that turns the correctly rounded square roots (picker/vml.py) on in a job
VECTOR_MATH_VARIABLE = "PICKER_VECTOR_MATH"


def _switch(environ: MutableMapping[str, str], name: str, what: str) -> bool:
    value = environ.get(name, "")
    if value not in ("", "numpy"):
        raise ReproducibilityError(f"{name}={value!r} (environment): accepted 'numpy' ({what}) or unset")
    return value == "numpy"


def activate(environ: MutableMapping[str, str] | None = None) -> bool:
    """In a job: compute torch's square roots correctly rounded (:func:`picker.vml.install`) when
    ``PICKER_VECTOR_MATH=numpy`` (both classes), and route torch's products through numpy
    (:func:`picker.blas.install`) when ``PICKER_BLAS=numpy`` (the avx2 class, after checking this CPU has what it
    needs); True if anything was routed. Called by ``python -m picker`` before any command; torch is imported only
    when a class asks for it."""
    environ = os.environ if environ is None else environ
    vector_math = _switch(environ, VECTOR_MATH_VARIABLE, "torch's square roots by numpy, correctly rounded")
    products = _switch(environ, BLAS_VARIABLE, "torch's products through numpy's OpenBLAS")
    if products:
        check_cpu("avx2")
    if vector_math:
        from picker import vml

        vml.install()
    if products:
        from picker import blas

        blas.install()
    return vector_math or products


def pin_environment(mode: str, environ: MutableMapping[str, str] | None = None,
                    flags: set[str] | None = None) -> dict[str, str]:
    """Put ``mode``'s variables into ``environ`` (default ``os.environ``, which every job started afterwards
    inherits), overriding the caller's values; return what was set. Call it before any job starts."""
    environ = os.environ if environ is None else environ
    pins = pinned_environment(mode)
    check_cpu(mode, flags)  # this CPU's flags unless given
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
        "env": {name: environ.get(name) for name in PINNED_NAMES},
        "not_pinned": not_pinned,
        "torch_cpu_capability": torch.backends.cpu.get_cpu_capability(),
        "torch_threads": torch.get_num_threads(),
        "numpy_dispatch": dispatch,
        "numpy_dispatch_active": active,
        # whether torch's products ran through numpy (picker/blas.py; the avx2 class) or torch's own BLAS (MKL)
        "matrix_products": "numpy (OpenBLAS)" if _installed("blas") else "torch (MKL)",
        # whether torch's square roots were correctly rounded by numpy (picker/vml.py) or MKL's vector maths
        "vector_math": "numpy (correctly rounded sqrt)" if _installed("vml") else "torch (MKL VML)",
        "checked_on": CHECKED_ON[mode],
    }


def _installed(module: str) -> bool:
    import importlib

    return importlib.import_module(f"picker.{module}").installed()


def shell_exports(mode: str) -> str:
    """``export NAME=value`` lines of ``mode``'s pins, for a command run by hand:
    ``eval "$(python -m picker.reproducibility portable)"`` gives a shell what every job of the DAG gets."""
    import shlex

    return "\n".join(f"export {name}={shlex.quote(value)}" for name, value in pinned_environment(mode).items())


if __name__ == "__main__":
    import sys

    print(shell_exports(sys.argv[1] if len(sys.argv) > 1 else "portable"))
