#!/usr/bin/env bash
# Portable reproducibility by emulation (issue 21): the jobs up to the pickers of config/smoke-portable.yaml,
# each in a scratch copy of the tree, under this CPU's native dispatch level and under an emulated older CPU
# (torch's baseline kernels, numpy's baseline loops, MKL's and oneDNN's SSE4 paths), in both modes:
#   portable: every result file and every checkpoint must be identical (the pins of picker/reproducibility.py
#             reach every job whatever the caller's environment);
#   golden:   the portable run's digest (python -m picker verify --digest) must equal tests/portable/golden-portable.txt,
#             recorded on another machine: CI machines differ from run to run, so this checks real CPUs too;
#   machine:  expected to differ (the CPU's kernels change the numbers; why portable mode exists). Equal
#             results are reported, and fail the check only where this CPU has a level above the baseline.
#
#   bash tests/portable/run.sh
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

# the emulated older CPU, as a caller's environment: what an x86-64 machine without AVX2/AVX-512 dispatches to
NPY_BASELINE=$("$PYTHON" -c 'from picker.reproducibility import PORTABLE_ENV; print(PORTABLE_ENV["NPY_DISABLE_CPU_FEATURES"])')
EMULATED=(ATEN_CPU_CAPABILITY=default "NPY_DISABLE_CPU_FEATURES=$NPY_BASELINE" MKL_CBWR=SSE4_2 ONEDNN_MAX_CPU_ISA=SSE41
          DNNL_MAX_CPU_ISA=SSE41)
PINNED=$("$PYTHON" -c 'from picker.reproducibility import PORTABLE_ENV; print(" ".join(PORTABLE_ENV))')
unpinned=()
for var in $PINNED; do unpinned+=(-u "$var"); done

run() {  # run NAME MODE native|emulated: the DAG up to the pickers in $WORK/NAME
    local name="$1" mode="$2" cpu="$3" dir="$WORK/$1" started
    copy_tree "$ROOT" "$dir"
    local caller=("${unpinned[@]}")  # nothing pinned by whoever called this script
    [ "$cpu" = emulated ] && caller+=("${EMULATED[@]}")
    started=$(date +%s)
    (cd "$dir" && env "${caller[@]}" "$SNAKEMAKE" --cores 2 --configfile "$CONFIG" --config "reproducibility=$mode" \
        --until pickers --quiet >"$WORK/$name.log" 2>&1) || { tail -n 30 "$WORK/$name.log"; fail "$name run"; }
    say "$name: $mode mode, $cpu CPU level, $(( $(date +%s) - started )) s"
}
compare() {  # compare A B: exit status of compare_results.py over tables and model files
    "$PYTHON" "$ROOT/tests/cluster/compare_results.py" "$WORK/$1" "$WORK/$2" --models --json "$WORK/$1-vs-$2.json" \
        >"$WORK/$1-vs-$2.log" 2>&1
}

mkdir -p "$WORK"
run portable-native portable native
run portable-emulated portable emulated
if compare portable-native portable-emulated; then
    say "PASS: portable mode, native vs emulated CPU: $(grep -m1 identical "$WORK/portable-native-vs-portable-emulated.log" | sed 's/^compare: //')"
else
    tail -n 30 "$WORK/portable-native-vs-portable-emulated.log"
    fail "portable mode gave other results under the emulated CPU level"
fi

golden="$ROOT/tests/portable/golden-portable.txt"
if [ -n "${PICKER_GOLDEN_UPDATE:-}" ]; then  # record it again (a change meant to change results): keep the header
    { grep '^#' "$golden"; (cd "$ROOT" && "$PYTHON" -m picker verify --digest "$WORK/portable-native") | grep -v -e '^verify:' -e '^argv'; } \
        >"$WORK/golden.new" && mv "$WORK/golden.new" "$golden"
    say "recorded $golden again"
fi
if (cd "$ROOT" && "$PYTHON" -m picker verify --digest "$WORK/portable-native" --against "$golden") >"$WORK/golden.log" 2>&1; then
    say "PASS: golden digest: $(grep -m1 'the digest equals' "$WORK/golden.log" | sed 's/^verify: //')"
else
    grep -e '^verify:' -e '^digest' "$WORK/golden.log" | sed 's/^/    /'
    fail "portable mode gave other results than the golden digest recorded on another machine (above: the first file that differs, this CPU and versions)"
fi

run machine-native machine native
run machine-emulated machine emulated
native_level=$(env "${unpinned[@]}" "$PYTHON" -c 'from picker.reproducibility import effective_settings as e; r = e("machine"); print(r["torch_cpu_capability"], len(r["numpy_dispatch_active"]))')
if compare machine-native machine-emulated; then
    if [ "$native_level" = "DEFAULT 0" ]; then
        say "machine mode: identical, as expected on a CPU whose native level is the baseline ($native_level)"
    else
        fail "machine mode gave identical results under native ($native_level) and emulated CPU levels: the emulation changed nothing, so the portable check above proves nothing"
    fi
else
    differing=$(grep -c "DIFFERS" "$WORK/machine-native-vs-machine-emulated.log" || true)
    say "machine mode, native ($native_level) vs emulated CPU: $differing files differ, as expected; for example"
    grep -m3 "DIFFERS" "$WORK/machine-native-vs-machine-emulated.log" | sed 's/^/    /'
fi
rm -rf "$WORK"/portable-native "$WORK"/portable-emulated "$WORK"/machine-native "$WORK"/machine-emulated
