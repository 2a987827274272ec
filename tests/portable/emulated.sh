#!/usr/bin/env bash
# The reproducibility classes on CPUs of other vendors, instruction by instruction (issue 36): each class's
# per-op and short-training bits (tools/bits_by_level.py's ops: matrix products, tanh, exp, sqrt, the sampler,
# the orthogonal initialiser, Adam, a few hundred steps of PPO, TRPO, SAC and the picker's DQN, the ant) under
# qemu-x86_64 -cpu MODEL must equal the native run's, and no CPU-dependent path may run on the way (MKL's
# functions, approximate instructions: tools/cpu_paths.py). The models are the ones picker/reproducibility.py's
# CHECKED_ON names; TCG has no AVX-512, so this machine's own CPU (AVX-512 here) is the native case.
# That the trace can see a missed path (without PICKER_VECTOR_MATH, VML's sqrt and its rsqrtps are found and the bits
# differ under an emulated Intel CPU) is tests/test_cpu_paths.py's, in the test suite.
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
# both classes in one pool of 2 processes (5 models and the 2 native runs; the DQN's and SAC's
# steps are the longest part)
"$PYTHON" "$ROOT/tools/cpu_paths.py" --mode "avx2:${AVX2_MODELS// /,}" "portable:${PORTABLE_MODELS// /,}" --check 2>&1 \
    | grep -v '^argv\[0\]='

