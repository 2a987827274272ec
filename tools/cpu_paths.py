"""Which CPU-dependent code a job runs, instruction by instruction (issue 36): ``python tools/cpu_paths.py``.

A job's bits depend on the CPU wherever its libraries either dispatch by the CPU's *vendor* (MKL: its BLAS, its
LAPACK and its vector maths, VML, which ``MKL_VERBOSE`` does not log) or execute an instruction whose result the
ISA leaves to the implementation: the reciprocal and reciprocal-square-root approximations (``rcpps``,
``rsqrtps``, ``rcpss``, ``rsqrtss``, their VEX forms, and AVX-512's ``vrcp14*``/``vrsqrt14*``/``vrcp28*``/
``vrsqrt28*``). Intel's, AMD's and an emulator's approximations differ in their last bits.

This runs a workload of ``tools/bits_by_level.py`` (default: every op, PPO, TRPO, SAC, the picker's DQN and the
ant) in one process under ``qemu-x86_64 -cpu MODEL -d in_asm``: QEMU's TCG translates every guest instruction
before it runs, and ``in_asm`` logs each translated block once, so the log holds every instruction the process
executed, on the code paths the emulated CPU's vendor and features select. Each block is mapped to its library
and function (the guest's ``/proc/self/maps`` and ``nm``), and the report lists

* every function that ran an approximate instruction, with the instructions and the op's caller (library);
* every MKL function that ran (``mkl_*``: BLAS, LAPACK, VML kernels), whose choice of kernel is MKL's by vendor.

Not every CPU-dependent choice has a name the tool can see: glibc's libm picks its FMA or SSE2 variants by CPU
(ifunc), and Debian's libm has no symbol table for them. The same run's digests (``bits_by_level``'s) are set
beside the native run's, so such a choice shows in the bits (the ant's, under a pre-AVX model, before
``portable`` masked FMA from glibc). ``--check`` exits 1 when a model's bits differ or a function ran that breaks
the class (:func:`breaks`): the test that sees what ``MKL_VERBOSE`` cannot. TCG has no AVX-512, so an AVX-512
CPU's own kernels are not traced here; the classes pin ATen and numpy below AVX-512 and take MKL out of the
numbers, so those kernels are not chosen.

  python tools/cpu_paths.py --mode avx2 --cpu Haswell-v4 EPYC-v1 --check
  python tools/cpu_paths.py --mode avx2:Haswell-v4,EPYC-v1 portable:Haswell-v4,EPYC-v1,Nehalem-v2 --check
  python tools/cpu_paths.py --mode avx2 --cpu Haswell-v4 --ops sqrt adam --without PICKER_VECTOR_MATH   # VML's sqrt
"""

from __future__ import annotations

import argparse
import bisect
import json
import re
import shutil
import subprocess
import sys
import tempfile
import time
from collections import Counter, defaultdict
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from picker.reproducibility import MODES, pinned_environment, unpinned_environment  # noqa: E402  (no torch import)

#: instructions whose results the x86 ISA leaves to the implementation (approximations to 1/x and 1/sqrt(x))
APPROXIMATE = re.compile(r"^v?(rcp|rsqrt)(ps|ss|14ps|14ss|14pd|14sd|28ps|28ss|28pd|28sd)$")
#: a logged instruction: ``0x0000004001234567:  0f 52 d0   rsqrtps  %xmm0, %xmm2``
_INSN = re.compile(r"^0x([0-9a-f]+):\s+(?:[0-9a-f]{2} )+\s*([a-z][a-z0-9.]*)")


@dataclass
class Library:
    """One mapped ELF file of the guest: where its offset-0 mapping starts, and its functions by offset."""

    path: str
    base: int
    starts: list[int] = field(default_factory=list)
    ends: list[int] = field(default_factory=list)
    names: list[str] = field(default_factory=list)

    def load_symbols(self) -> None:
        rows = []
        for flags in ([], ["-D"]):  # the full symbol table where the file has one, else the dynamic one
            done = subprocess.run(["nm", "-S", "--defined-only", *flags, self.path], capture_output=True, text=True)
            for line in done.stdout.splitlines():
                parts = line.split()
                if len(parts) == 4 and parts[2] in "tTwW":
                    rows.append((int(parts[0], 16), int(parts[1], 16), parts[3]))
            if rows:
                break
        rows.sort()
        self.starts = [r[0] for r in rows]
        self.ends = [r[0] + r[1] for r in rows]
        self.names = [r[2] for r in rows]

    def function(self, offset: int) -> str:
        i = bisect.bisect_right(self.starts, offset) - 1
        if i >= 0 and offset < max(self.ends[i], self.starts[i] + 1):
            return self.names[i]
        return f"<{Path(self.path).name}+{offset:#x}>"


def read_maps(text: str) -> list[tuple[int, int, Library]]:
    """(start, end, library) of each executable mapping of a file, from a guest's ``/proc/self/maps``."""
    bases: dict[str, int] = {}
    spans = []
    for line in text.splitlines():
        parts = line.split()
        if len(parts) < 6 or not parts[5].startswith("/"):
            continue
        start, end = (int(v, 16) for v in parts[0].split("-"))
        offset = int(parts[2], 16)
        bases.setdefault(parts[5], start - offset)
        if "x" in parts[1]:
            spans.append((start, end, parts[5]))
    libraries = {path: Library(path, base) for path, base in bases.items()}
    return sorted((s, e, libraries[p]) for s, e, p in spans)


@dataclass
class Trace:
    """What a traced process executed: approximate instructions and MKL functions, by library and function."""

    approximate: dict[tuple[str, str], Counter] = field(default_factory=lambda: defaultdict(Counter))
    mkl: set[tuple[str, str]] = field(default_factory=set)
    blocks: int = 0
    #: CPU seconds of each op in the traced process (the emulator's, under QEMU)
    seconds: dict[str, float] = field(default_factory=dict)

    def findings(self, mode: str = "portable") -> list[dict]:
        """One row a CPU-dependent function that ran, with ``breaks``: why it breaks ``mode``'s promise, or None
        (:func:`breaks`)."""
        rows = []
        for lib, fn in sorted(set(self.approximate) | self.mkl):
            row = {"library": Path(lib).name, "function": fn, "approximate": dict(self.approximate.get((lib, fn), {})),
                   "mkl": (lib, fn) in self.mkl}
            row["breaks"] = breaks(row, mode)
            rows.append(row)
        return rows


#: an MKL vector-maths kernel: ``mkl_vml_kernel_sExp_EXHAynn`` is single precision exp on branch ``EX`` (the
#: generic SSE2 code ``MKL_CBWR=COMPATIBLE`` selects on every vendor), high accuracy; ``L9`` is AVX2, ``Z0`` AVX-512
VML_KERNEL = re.compile(r"^mkl_vml_kernel_[sdcz][A-Z][A-Za-z0-9]*_([A-Z][A-Z0-9])[A-Z]{2}")


#: an MKL BLAS kernel of one code branch: ``mkl_blas_cnr_def_xsgemm`` (``COMPATIBLE``), ``mkl_blas_avx2_sgemm_kernel``
BLAS_BRANCH = re.compile(r"^mkl_(?:blas|lapack)_(cnr|avx512_mic|avx512|avx2|avx|mc3|mc|def)_")


def breaks(row: dict, mode: str) -> str | None:
    """Why a function that ran breaks ``mode``'s promise, or None. Any approximate instruction does; so does a VML
    kernel of another branch than ``EX`` (chosen by CPU: ``MKL_CBWR=COMPATIBLE`` was not in force) and, in the avx2
    class, any MKL BLAS or LAPACK call (it routes them to numpy), and elsewhere a BLAS kernel off ``COMPATIBLE``'s
    ``cnr`` branch. MKL's service functions (CPU detection, modes, memory), its dispatchers, ``cnr`` kernels and
    ``EX`` kernels without an approximate instruction run the same code on every vendor."""
    if row["approximate"]:
        return "approximate instruction"
    kernel = VML_KERNEL.match(row["function"])
    if kernel and kernel.group(1) != "EX":
        return f"VML branch {kernel.group(1)}"
    if mode == "avx2" and row["function"].startswith(("mkl_blas", "mkl_lapack")):
        return "MKL BLAS/LAPACK"
    branch = BLAS_BRANCH.match(row["function"])
    if branch and branch.group(1) != "cnr":  # COMPATIBLE's kernels are mkl_blas_cnr_def_*
        return f"MKL BLAS branch {branch.group(1)}"
    return None


def analyse(log: Path, maps_text: str, trace: Trace | None = None) -> Trace:
    """Read a ``-d in_asm`` log into ``trace``: every block start and every approximate instruction, mapped to
    functions."""
    spans = read_maps(maps_text)
    span_starts = [s for s, _, _ in spans]
    loaded: set[str] = set()
    trace = Trace() if trace is None else trace

    def locate(address: int) -> tuple[str, str] | None:
        i = bisect.bisect_right(span_starts, address) - 1
        if i < 0 or address >= spans[i][1]:
            return None
        library = spans[i][2]
        if library.path not in loaded:
            library.load_symbols()
            loaded.add(library.path)
        return library.path, library.function(address - library.base)

    block_start = False
    seen_blocks: set[int] = set()
    with open(log, errors="replace") as handle:
        for line in handle:
            if line.startswith("IN:"):
                block_start = True
                continue
            m = _INSN.match(line)
            if not m:
                continue
            address, mnemonic = int(m.group(1), 16), m.group(2)
            if block_start:
                block_start = False
                if address not in seen_blocks:
                    seen_blocks.add(address)
                    where = locate(address)
                    if where and where[1].startswith("mkl_"):
                        trace.mkl.add(where)
            if APPROXIMATE.match(mnemonic):
                where = locate(address) or ("?", f"{address:#x}")
                trace.approximate[where][mnemonic] += 1
    trace.blocks = len(seen_blocks)
    return trace


def run_traced(mode: str, cpu: str, ops: list[str], work: Path, without: tuple[str, ...] = ()) -> tuple[Trace, dict]:
    """Run ``tools/bits_by_level.py``'s child with ``ops`` in ``mode``'s environment (less the variables named in
    ``without``) under ``qemu-x86_64 -cpu cpu`` (``native``: this CPU, untraced); return its trace and digests."""
    environ = unpinned_environment() | pinned_environment(mode)
    for name in without:
        environ.pop(name, None)
    maps = work / f"maps-{mode}-{cpu}.txt"
    environ["PICKER_MAPS_OUT"] = str(maps)
    log = work / f"in_asm-{mode}-{cpu}.log"
    command = [sys.executable, str(ROOT / "tools" / "bits_by_level.py"), "--child", *ops]
    if cpu != "native":
        command = [qemu(), "-cpu", cpu, "-d", "in_asm", "-D", str(log), *command]
    done = subprocess.run(command, env=environ, capture_output=True, text=True, cwd=ROOT)
    if done.returncode != 0:
        raise RuntimeError(f"{mode} under {cpu}: exit {done.returncode}\n{done.stderr[-3000:]}")
    digests = next(json.loads(line) for line in reversed(done.stdout.splitlines()) if line.startswith("{"))
    seconds = next((json.loads(line[8:]) for line in done.stderr.splitlines() if line.startswith("seconds ")), {})
    trace = Trace(seconds=seconds)
    if cpu != "native":
        analyse(log, maps.read_text(), trace)
        log.unlink()
    return trace, digests


def qemu() -> str:
    found = shutil.which("qemu-x86_64")
    if not found:
        raise SystemExit("cpu_paths: qemu-x86_64 not found; on Debian: apt-get install qemu-user")
    return found


def main() -> int:
    from bits_by_level import OPS  # noqa: PLC0415  (beside this file)

    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--mode", nargs="+", default=["avx2"], metavar="MODE[:MODEL,...]",
                        help=f"the classes whose environment the job runs in ({', '.join(MODES)}), each under --cpu's "
                             "models or under its own list after a colon")
    parser.add_argument("--cpu", nargs="+", default=["Haswell-v4"], help="QEMU CPU models (qemu-x86_64 -cpu help)")
    parser.add_argument("--ops", nargs="+", choices=OPS, default=list(OPS), help="the workload (bits_by_level's ops)")
    parser.add_argument("--without", nargs="*", default=[], metavar="NAME",
                        help="drop these pinned variables from the class's environment (to see what they take away)")
    parser.add_argument("--check", action="store_true",
                        help="exit 1 if a model's bits differ from the native run's or a CPU-dependent path ran")
    parser.add_argument("--jobs", type=int, default=2, help="processes at once")
    parser.add_argument("--json", type=Path, help="write the findings and digests here too")
    opts = parser.parse_args()
    plan: dict[str, list[str]] = {}
    for entry in opts.mode:
        mode, _, models = entry.partition(":")
        if mode not in MODES:
            parser.error(f"--mode {entry!r}: {mode!r} is not a class; accepted: {', '.join(MODES)}")
        plan[mode] = models.split(",") if models else list(opts.cpu)
        if "native" in plan[mode]:
            parser.error(f"--mode {entry!r}: name QEMU models; the native run is always made")
    qemu()
    started = time.monotonic()
    with tempfile.TemporaryDirectory(prefix="cpu-paths-") as tmp, ThreadPoolExecutor(opts.jobs) as pool:
        # the emulated runs first (each takes minutes), the slow portable class's before avx2's, natives last
        order = [(m, c) for m in sorted(plan, key=lambda m: m != "portable") for c in plan[m]]
        order += [(m, "native") for m in plan]
        runs = {key: pool.submit(run_traced, key[0], key[1], opts.ops, Path(tmp), tuple(opts.without)) for key in order}
        results = {key: future.result() for key, future in runs.items()}
    print(f"cpu_paths: {time.monotonic() - started:.0f} s on {opts.jobs} processes")
    report, failed = {}, False
    for mode, models in plan.items():
        ours = {cpu: results[(mode, cpu)] for cpu in ["native", *models]}
        report[mode], mode_failed = report_mode(mode, ours, opts)
        failed |= mode_failed
    if opts.json:
        opts.json.write_text(json.dumps(report, indent=1))
    return 1 if opts.check and failed else 0


def report_mode(mode: str, results: dict[str, tuple[Trace, dict]], opts: argparse.Namespace) -> tuple[dict, bool]:
    """Print one class's table (digests against the native run's) and the functions that ran; (record, failed)."""
    without = f" without {' '.join(opts.without)}" if opts.without else ""
    print(f"cpu_paths: the {mode} class{without} on this CPU ({cpu_name()}) and under qemu-x86_64 -cpu MODEL; "
          "'=': the native run's bits")
    widths = [max(len(op), 6) for op in opts.ops]
    print(f"{'cpu':<14}" + " ".join(f"{op:>{w}}" for op, w in zip(opts.ops, widths)) + "  CPU-dependent functions that ran")
    native = results["native"][1]
    failed = False
    record = {"without": opts.without, "ops": opts.ops, "native": native, "emulated": {}}
    findings = {cpu: trace.findings(mode) for cpu, (trace, _) in results.items()}
    for cpu, (trace, digests) in results.items():
        cells = [digests[op] if cpu == "native" or digests[op] != native[op] else "=" for op in opts.ops]
        rows = findings[cpu]
        broken = [row for row in rows if row["breaks"]]
        found = "-" if cpu == "native" else f"{len(rows)}, {len(broken)} breaking the class"
        print(f"{cpu:<14}" + " ".join(f"{c:>{w}}" for c, w in zip(cells, widths)) + f"  {found}")
        if cpu != "native":
            failed |= bool(broken) or any(c != "=" for c in cells)
            record["emulated"][cpu] = {"digests": digests, "blocks": trace.blocks, "findings": rows,
                                       "seconds": trace.seconds}
    for cpu, (trace, _) in results.items():
        print(f"  CPU seconds under {cpu}: " + ", ".join(f"{op} {v:g}" for op, v in trace.seconds.items()))
    for cpu, rows in findings.items():
        quiet = [row["function"] for row in rows if not row["breaks"] and not row["function"].startswith("mkl_vml_kernel_")]
        if quiet:  # MKL's service code, dispatchers and COMPATIBLE kernels: the same on every vendor, in one line
            print(f"  {cpu:<12} MKL functions kept ({len(quiet)}: service code, dispatchers, COMPATIBLE's cnr "
                  f"kernels): {' '.join(quiet)}")
        for row in rows:
            if row["function"] in quiet:
                continue
            approx = ", ".join(f"{k} x{v}" for k, v in sorted(row["approximate"].items())) or "-"
            verdict = "BREAKS: " + row["breaks"] if row["breaks"] else "kept: COMPATIBLE code, exact ops only"
            print(f"  {cpu:<12} {row['library']:<24} {row['function']:<40} {'MKL' if row['mkl'] else '   '}  "
                  f"{approx:<20} {verdict}")
    if opts.check:
        print(f"cpu_paths: {'FAIL' if failed else 'PASS'}: the {mode} class{without}, "
              f"{'bits or paths differ' if failed else 'the same bits under every model, no CPU-dependent path'}")
    return record, failed


def cpu_name() -> str:
    for line in Path("/proc/cpuinfo").read_text().splitlines():
        if line.startswith("model name"):
            return line.split(":", 1)[1].strip()
    return "?"


if __name__ == "__main__":
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    raise SystemExit(main())
