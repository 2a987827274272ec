#!/usr/bin/env bash
# The reproducibility classes on CPUs of other vendors, instruction by instruction (issue 36): each class's
# per-op and short-training bits (tools/bits_by_level.py's ops: matrix products, tanh, exp, sqrt, the sampler,
# the orthogonal initialiser, Adam, a few hundred steps of PPO, TRPO, SAC and the picker's DQN, the ant) under
# qemu-x86_64 -cpu MODEL must equal the native run's, and no CPU-dependent path may run on the way (MKL's
# functions, approximate instructions: tools/cpu_paths.py). The models are the ones picker/reproducibility.py's
# CHECKED_ON names; TCG has no AVX-512, so this machine's own CPU (AVX-512 here) is the native case.
# Then the test that the trace can see: without PICKER_VECTOR_MATH, VML's sqrt (rsqrtps) is found and its bits
# differ under an emulated Intel CPU.
#
#   bash tests/portable/emulated.sh        # installs Debian's qemu-user when missing (as root)
set -euo pipefail
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
ROOT="$(cd "$HERE/../.." && pwd)"
PYTHON="${PYTHON:-$ROOT/.venv/bin/python}"
AVX2_MODELS="Haswell-v4 EPYC-v1"             # Intel AVX2 + FMA, no AVX-512; AMD Zen 1
PORTABLE_MODELS="Haswell-v4 EPYC-v1 Nehalem-v2"  # and a pre-AVX Intel
say() { printf 'emulated: %s\n' "$*"; }

if ! command -v qemu-x86_64 >/dev/null; then
    [ "$(id -u)" = 0 ] || { say "qemu-x86_64 missing: apt-get install qemu-user (as root)"; exit 1; }
    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends qemu-user >/dev/null
fi
say "$(qemu-x86_64 --version | head -1)"
# both classes in one pool of 2 processes (7 runs: ~15 min on 2 cores, SAC's 100 gradient steps the longest part)
"$PYTHON" "$ROOT/tools/cpu_paths.py" --mode "avx2:${AVX2_MODELS// /,}" "portable:${PORTABLE_MODELS// /,}" --check 2>&1 \
    | grep -v '^argv\[0\]='

# the check can see a missed path: MKL's vector maths put back (the square root Adam takes) is found, and differs
seen=$("$PYTHON" "$ROOT/tools/cpu_paths.py" --mode avx2 --cpu Haswell-v4 --ops sqrt adam --without PICKER_VECTOR_MATH \
    --check 2>&1 || true)
echo "$seen" | grep -v '^argv\[0\]='
echo "$seen" | grep -q 'mkl_vml_kernel_sSqrt.*MKL.*rsqrtps' && echo "$seen" | grep -q 'cpu_paths: FAIL' \
    || { say "FAIL: without PICKER_VECTOR_MATH the trace did not see VML's sqrt"; exit 1; }
say "PASS: without PICKER_VECTOR_MATH the trace sees VML's sqrt (rsqrtps) and the bits differ"
