"""tools/cpu_paths.py: every MKL function and every approximate instruction a process runs, read from QEMU's
``in_asm`` log. The reader on a library built here (a function with ``rsqrtps``, one named like an MKL kernel),
then the whole tool under an emulated Intel CPU: VML's square root is seen when the class's routing is taken away,
and nothing is seen with it (the check ``MKL_VERBOSE`` could not make)."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tools"))

import cpu_paths  # noqa: E402

LIBRARY = r"""
float approx(float x) { float y; __asm__("rsqrtss %1, %0" : "=x"(y) : "x"(x)); return y; }
float exact(float x) { float y; __asm__("sqrtss %1, %0" : "=x"(y) : "x"(x)); return y; }
float mkl_vml_kernel_sFake_L9HAynn(float x) { return x * 2.0f; }
float mkl_vml_kernel_sFake_EXHAynn(float x) { return x * 3.0f; }
"""


@pytest.fixture(scope="module")
def library(tmp_path_factory) -> Path:
    if not shutil.which("gcc"):
        pytest.skip("no gcc to build the fixture library")
    work = tmp_path_factory.mktemp("lib")
    (work / "lib.c").write_text(LIBRARY)
    subprocess.run(["gcc", "-O1", "-shared", "-fPIC", "-o", str(work / "libfixture.so"), str(work / "lib.c")],
                   check=True)
    return work / "libfixture.so"


def _symbol(library: Path, name: str) -> int:
    out = subprocess.run(["nm", "--defined-only", str(library)], capture_output=True, text=True, check=True).stdout
    return next(int(line.split()[0], 16) for line in out.splitlines() if line.split()[-1] == name)


def test_the_reader_maps_blocks_and_approximate_instructions_to_functions(library, tmp_path):
    base = 0x4000100000
    approx, exact, kernel, compatible = (base + _symbol(library, n) for n in (
        "approx", "exact", "mkl_vml_kernel_sFake_L9HAynn", "mkl_vml_kernel_sFake_EXHAynn"))
    maps = (f"{base:x}-{base + 0x1000:x} r--p 00000000 fe:00 1 {library}\n"
            f"{base + 0x1000:x}-{base + 0x2000:x} r-xp 00001000 fe:00 1 {library}\n"
            "4000000000-4000003000 r-xp 00000000 fe:00 2 [vdso]\n")
    log = tmp_path / "in_asm.log"
    log.write_text("\n".join([
        "----------------", "IN: ", f"0x{approx:016x}:  f3 0f 52 c0              rsqrtss  %xmm0, %xmm0",
        f"0x{approx + 4:016x}:  c3                       retq     ", "",
        "----------------", "IN: ", f"0x{exact:016x}:  f3 0f 51 c0              sqrtss   %xmm0, %xmm0", "",
        "----------------", "IN: ", f"0x{kernel:016x}:  f3 0f 58 c0              addss    %xmm0, %xmm0", "",
        "----------------", "IN: ", f"0x{approx:016x}:  c5 f8 52 c0              vrsqrtps %xmm0, %xmm0", "",
        "----------------", "IN: ", f"0x{compatible:016x}:  f3 0f 59 c0              mulss    %xmm0, %xmm0", "",
    ]) + "\n")
    trace = cpu_paths.analyse(log, maps)
    rows = {row["function"]: row for row in trace.findings("portable")}
    # the correctly rounded sqrtss is not a finding
    assert set(rows) == {"approx", "mkl_vml_kernel_sFake_L9HAynn", "mkl_vml_kernel_sFake_EXHAynn"}
    assert rows["approx"]["approximate"] == {"rsqrtss": 1, "vrsqrtps": 1} and not rows["approx"]["mkl"]
    assert rows["approx"]["breaks"] == "approximate instruction"
    avx2_kernel, compatible_kernel = rows["mkl_vml_kernel_sFake_L9HAynn"], rows["mkl_vml_kernel_sFake_EXHAynn"]
    assert avx2_kernel["mkl"] and avx2_kernel["approximate"] == {} and avx2_kernel["breaks"] == "VML branch L9"
    assert compatible_kernel["mkl"] and compatible_kernel["breaks"] is None  # COMPATIBLE's generic code
    assert rows["approx"]["library"] == "libfixture.so" and trace.blocks == 4


@pytest.mark.parametrize("function, mode, reason", [
    ("mkl_blas_avx2_sgemm_kernel", "avx2", "MKL BLAS/LAPACK"),
    ("mkl_blas_avx2_sgemm_kernel", "portable", "MKL BLAS branch avx2"), ("mkl_blas_cnr_def_xsgemm", "portable", None),
    ("mkl_blas_sgemm_omp_driver_v1", "portable", None), ("mkl_blas_cnr_def_xsgemm", "avx2", "MKL BLAS/LAPACK"),
    ("mkl_lapack_sgeqrf", "avx2", "MKL BLAS/LAPACK"), ("mkl_serv_intel_cpu_true", "avx2", None),
    ("mkl_vml_kernel_GetMode", "avx2", None), ("mkl_vml_kernel_dLn_Z0HAynn", "portable", "VML branch Z0"),
    ("mkl_vml_kernel_sTanh_EXHAynn", "avx2", None)])
def test_what_breaks_a_class(function, mode, reason):
    assert cpu_paths.breaks({"function": function, "approximate": {}}, mode) == reason


@pytest.mark.parametrize("mnemonic, approximate", [
    ("rsqrtps", True), ("rcpss", True), ("vrcp14ps", True), ("vrsqrt28sd", True), ("vrcpps", True),
    ("sqrtps", False), ("vsqrtpd", False), ("rcl", False), ("vrndscaleps", False), ("divps", False)])
def test_which_instructions_count_as_approximate(mnemonic, approximate):
    assert bool(cpu_paths.APPROXIMATE.match(mnemonic)) is approximate


def _has_avx2() -> bool:
    from picker.reproducibility import ReproducibilityError, check_cpu

    try:
        check_cpu("avx2")
    except ReproducibilityError:
        return False
    return True


@pytest.mark.qemu
@pytest.mark.skipif(not shutil.which("qemu-x86_64"), reason="qemu-x86_64 (Debian's qemu-user) is not installed")
@pytest.mark.skipif(not _has_avx2(), reason="this CPU lacks AVX2 or FMA: the avx2 class's native run refuses it")
def test_an_emulated_intel_cpu_sees_vmls_sqrt_without_the_routing_and_nothing_with_it(tmp_path):
    """Adam's square root in the avx2 class under ``qemu-x86_64 -cpu Haswell-v4``: without PICKER_VECTOR_MATH the
    trace finds MKL's VML kernel and its rsqrtps, and its bits differ from this CPU's; with it, no MKL function and
    no approximate instruction runs, and the bits are the native ones."""
    bare, bare_digests = cpu_paths.run_traced("avx2", "Haswell-v4", ["sqrt"], tmp_path, ("PICKER_VECTOR_MATH",))
    found = {row["function"]: row for row in bare.findings("avx2")}
    kernels = [name for name in found if name.startswith("mkl_vml_kernel_sSqrt")]
    assert kernels and "rsqrtps" in found[kernels[0]]["approximate"], found
    assert found[kernels[0]]["breaks"] == "approximate instruction"
    routed, routed_digests = cpu_paths.run_traced("avx2", "Haswell-v4", ["sqrt"], tmp_path)
    assert [row for row in routed.findings("avx2") if row["breaks"]] == [] and routed.blocks > 10_000
    assert not any(row["function"].startswith("mkl_vml_kernel_sSqrt") for row in routed.findings("avx2"))
    _, native = cpu_paths.run_traced("avx2", "native", ["sqrt"], tmp_path)
    assert routed_digests == native and bare_digests != native
