#!/usr/bin/env bash
# Reproducibility classes by emulation and by golden digest (issues 21, 32): the jobs up to the pickers of
# config/smoke-portable.yaml, each in a scratch copy of the tree, under this CPU's native dispatch level and under
# an emulated lower CPU level, in each mode:
#   portable: every result file and checkpoint identical under native and an emulated pre-AVX CPU (torch's
#             baseline kernels, numpy's baseline loops, MKL's and oneDNN's SSE4 paths);
#   avx2:     identical under native and an emulated AVX2 CPU without AVX-512 (torch's and numpy's AVX2 kernels,
#             OpenBLAS's Haswell ones, MKL's AVX2 branch);
#   golden:   each class's digest (python -m picker verify --digest) must equal tests/portable/golden-<mode>.txt,
#             recorded on another machine: CI machines differ from run to run, so this checks real CPUs too;
#   machine:  the jobs up to the sub-policies, expected to differ under the emulated pre-AVX level (the CPU's kernels
#             change the numbers; why the classes exist). Equal results fail the check only where this CPU has a
#             level above the baseline.
#
#   bash tests/portable/run.sh                          # PICKER_GOLDEN_UPDATE=1: record the golden digests again
#
# Environment: PICKER_PORTABLE_WORK (scratch, default /tmp/picker-bench-portable).
set -euo pipefail
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
ROOT="$(cd "$HERE/../.." && pwd)"
WORK="${PICKER_PORTABLE_WORK:-/tmp/picker-bench-portable}"
CONFIG=config/smoke-portable.yaml
SNAKEMAKE="${SNAKEMAKE:-$ROOT/.venv/bin/snakemake}"
PYTHON="${PYTHON:-$(dirname "$SNAKEMAKE")/python}"
# shellcheck source=../cluster/tree.sh
source "$ROOT/tests/cluster/tree.sh"
say() { printf 'portable: %s\n' "$*"; }
fail() { say "FAIL: $*"; exit 1; }

# the emulated CPUs, as a caller's environment: what an x86-64 machine without AVX (old) or without AVX-512 (avx2)
# dispatches to
NPY_BASELINE=$("$PYTHON" -c 'from picker.reproducibility import PORTABLE_ENV; print(PORTABLE_ENV["NPY_DISABLE_CPU_FEATURES"])')
NPY_AVX2=$("$PYTHON" -c 'from picker.reproducibility import AVX2_ENV; print(AVX2_ENV["NPY_DISABLE_CPU_FEATURES"])')
EMULATED_OLD=(ATEN_CPU_CAPABILITY=default "NPY_DISABLE_CPU_FEATURES=$NPY_BASELINE" MKL_CBWR=SSE4_2 ONEDNN_MAX_CPU_ISA=SSE41
              DNNL_MAX_CPU_ISA=SSE41)
EMULATED_AVX2=(ATEN_CPU_CAPABILITY=avx2 "NPY_DISABLE_CPU_FEATURES=$NPY_AVX2" OPENBLAS_CORETYPE=Haswell MKL_CBWR=AVX2
               MKL_ENABLE_INSTRUCTIONS=AVX2 ONEDNN_MAX_CPU_ISA=AVX2 DNNL_MAX_CPU_ISA=AVX2)
PINNED=$("$PYTHON" -c 'from picker.reproducibility import PINNED_NAMES; print(" ".join(PINNED_NAMES))')
unpinned=()
for var in $PINNED; do unpinned+=(-u "$var"); done

run() {  # run NAME MODE native|old|avx2 [STAGE]: the DAG up to STAGE (default the pickers) in $WORK/NAME
    local name="$1" mode="$2" cpu="$3" until="${4:-pickers}" dir="$WORK/$1" started
    copy_tree "$ROOT" "$dir"
    local caller=("${unpinned[@]}")  # nothing pinned by whoever called this script
    [ "$cpu" = old ] && caller+=("${EMULATED_OLD[@]}")
    [ "$cpu" = avx2 ] && caller+=("${EMULATED_AVX2[@]}")
    started=$(date +%s)
    (cd "$dir" && env "${caller[@]}" "$SNAKEMAKE" --cores 2 --configfile "$CONFIG" --config "reproducibility=$mode" \
        --until "$until" --quiet >"$WORK/$name.log" 2>&1) || { tail -n 30 "$WORK/$name.log"; fail "$name run"; }
    say "$name: $mode mode, $cpu CPU level, up to the $until, $(( $(date +%s) - started )) s"
}
compare() {  # compare A B: exit status of compare_results.py over tables and model files
    "$PYTHON" "$ROOT/tests/cluster/compare_results.py" "$WORK/$1" "$WORK/$2" --models --json "$WORK/$1-vs-$2.json" \
        >"$WORK/$1-vs-$2.log" 2>&1
}
same() {  # same A B WHAT: A and B must be identical
    if compare "$1" "$2"; then
        say "PASS: $3: $(grep -m1 identical "$WORK/$1-vs-$2.log" | sed 's/^compare: //')"
    else
        tail -n 30 "$WORK/$1-vs-$2.log"
        fail "$3: the results differ"
    fi
}
golden() {  # golden NAME MODE: NAME's digest must equal tests/portable/golden-MODE.txt
    local file="$ROOT/tests/portable/golden-$2.txt"
    if [ -n "${PICKER_GOLDEN_UPDATE:-}" ]; then  # record it again (a change meant to change results): keep the header
        { grep '^#' "$file"; (cd "$ROOT" && "$PYTHON" -m picker verify --digest "$WORK/$1") | grep -v -e '^verify:' -e '^argv'; } \
            >"$WORK/golden.new" && mv "$WORK/golden.new" "$file"
        say "recorded $file again"
    fi
    if (cd "$ROOT" && "$PYTHON" -m picker verify --digest "$WORK/$1" --against "$file") >"$WORK/golden-$2.log" 2>&1; then
        say "PASS: golden digest, $2: $(grep -m1 'the digest equals' "$WORK/golden-$2.log" | sed 's/^verify: //')"
    else
        grep -e '^verify:' -e '^digest' "$WORK/golden-$2.log" | sed 's/^/    /'
        fail "$2 mode gave other results than the golden digest recorded on another machine (above: the first file that differs, this CPU and versions)"
    fi
}

mkdir -p "$WORK"
run portable-native portable native
run portable-old portable old
same portable-native portable-old "portable mode, native vs emulated pre-AVX CPU"
golden portable-native portable

if "$PYTHON" -c 'from picker.reproducibility import check_cpu; check_cpu("avx2")' 2>/dev/null; then
    run avx2-native avx2 native
    run avx2-emulated avx2 avx2
    same avx2-native avx2-emulated "avx2 mode, native vs emulated AVX2 CPU"
    golden avx2-native avx2
else
    say "avx2 mode: skipped, this CPU lacks AVX2 or FMA (the class refuses it)"
fi

# machine mode needs only to differ somewhere: the sub-policies (SAC's updates among them) are where it does
run machine-native machine native subpolicies
run machine-old machine old subpolicies
native_level=$(env "${unpinned[@]}" "$PYTHON" -c 'from picker.reproducibility import effective_settings as e; r = e("machine"); print(r["torch_cpu_capability"], len(r["numpy_dispatch_active"]))')
if compare machine-native machine-old; then
    if [ "$native_level" = "DEFAULT 0" ]; then
        say "machine mode: identical, as expected on a CPU whose native level is the baseline ($native_level)"
    else
        fail "machine mode gave identical results under native ($native_level) and emulated CPU levels: the emulation changed nothing, so the checks above prove nothing"
    fi
else
    differing=$(grep -c "DIFFERS" "$WORK/machine-native-vs-machine-old.log" || true)
    say "machine mode, native ($native_level) vs emulated pre-AVX CPU: $differing files differ, as expected; for example"
    grep -m3 "DIFFERS" "$WORK/machine-native-vs-machine-old.log" | sed 's/^/    /'
fi
rm -rf "$WORK"/portable-native "$WORK"/portable-old "$WORK"/avx2-native "$WORK"/avx2-emulated "$WORK"/machine-native \
    "$WORK"/machine-old
