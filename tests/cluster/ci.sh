#!/usr/bin/env bash
# CI step: run the smoke DAG through SLURM (--executor slurm, on a real single-node slurmd) and
# check that its result tables equal the local run's: determinism across executors.
#
#   bash tests/cluster/ci.sh
#
# 1. the local smoke run in the repo root (which .ci/run does before this step) is reused; if it
#    is missing or incomplete, it is run here first;
# 2. tests/cluster/slurm-up.sh installs SLURM if missing and brings it up (exit 77 from it: SLURM
#    cannot be installed here, and this step is SKIPPED with a message, exit 0);
# 3. a separate working copy of the tree (tracked and untracked, not ignored, files; no results)
#    runs the same config with --workflow-profile profiles/slurm, so results never collide;
# 4. tests/cluster/compare_results.py compares every result table of both runs;
# 5. SLURM is stopped again on every exit path (trap), if this script started it.
# Prints both wall times and the job counts (submitted by Snakemake, completed by slurmctld).
#
# Environment: PICKER_CI_CONFIG (config file, default config/smoke.yaml), PICKER_SLURM_WORK
# (scratch folder, default /tmp/picker-bench-slurm-ci; wiped each run), PICKER_LOCAL_ROOT (where the
# local run's results are, default the repo root), PICKER_LOCAL_WALL_S
# (the local run's wall time, if the caller measured it), PICKER_SLURM_REUSE (paths of the local run the SLURM run
# starts from), SNAKEMAKE, PYTHON.
set -euo pipefail

HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
ROOT="$(cd "$HERE/../.." && pwd)"
# Where the local run's results are (and where it runs if they are missing): the repo root.
LOCAL="${PICKER_LOCAL_ROOT:-$ROOT}"
CONFIG="${PICKER_CI_CONFIG:-config/smoke.yaml}"
WORK="${PICKER_SLURM_WORK:-/tmp/picker-bench-slurm-ci}"
WC="$WORK/wc"
STATE="${PICKER_SLURM_STATE:-/tmp/picker-slurm}"
export PICKER_SLURM_STATE="$STATE"

pick() {  # pick <name> <fallback>: the command on PATH, else the fallback if executable
    if command -v "$1" >/dev/null 2>&1; then command -v "$1"; elif [ -x "$2" ]; then echo "$2"; else echo "$1"; fi
}
# The project's own venv first (install.sh makes .venv; .ci/run uses it), then PATH.
if [ -z "${SNAKEMAKE:-}" ] && [ -x "$ROOT/.venv/bin/snakemake" ]; then SNAKEMAKE="$ROOT/.venv/bin/snakemake"; fi
SNAKEMAKE="${SNAKEMAKE:-$(pick snakemake /work/venv/bin/snakemake)}"
PYTHON="${PYTHON:-$(dirname "$SNAKEMAKE")/python}"
[ -x "$PYTHON" ] || PYTHON="$(pick python3 /work/venv/bin/python)"

say() { printf 'cluster-ci: %s\n' "$*"; }
now() { date +%s.%N; }
since() { awk -v a="$1" -v b="$(now)" 'BEGIN {printf "%.1f", b - a}'; }

[ -f "$ROOT/$CONFIG" ] || { say "ERROR: config $CONFIG (PICKER_CI_CONFIG) not found under $ROOT"; exit 1; }
[ -d "$LOCAL" ] || { say "ERROR: local root $LOCAL (PICKER_LOCAL_ROOT) is not a folder"; exit 1; }
mkdir -p "$WORK"

# ---- 1. the local run ----
# Wall time of the last completed (non-dry) Snakemake run in the root: log file name = start time,
# its modification time = end.
local_wall_from_log() {
    local log start end
    for log in $(ls -t "$LOCAL"/.snakemake/log/*.snakemake.log 2>/dev/null); do
        grep -q "steps (100%) done" "$log" || continue
        start="$(basename "$log" | sed -E 's/^([0-9-]+)T([0-9]{2})([0-9]{2})([0-9]{2}).*/\1 \2:\3:\4/')"
        end="$(stat -c %Y "$log")"
        awk -v a="$(date -d "$start" +%s)" -v b="$end" 'BEGIN {printf "%.0f", b - a}'
        return 0
    done
    return 1
}
local_wall="${PICKER_LOCAL_WALL_S:-}"
local_source="given by the caller (PICKER_LOCAL_WALL_S)"
if [ -z "$local_wall" ]; then
    local_wall="$(local_wall_from_log || true)"
    local_source="from the root's last complete Snakemake log"
fi
dry="$(cd "$LOCAL" && "$SNAKEMAKE" --configfile "$CONFIG" --workflow-profile none -n --quiet 2>&1 || true)"
if ! grep -q "Nothing to be done" <<<"$dry"; then
    say "local results for $CONFIG missing or incomplete in $LOCAL: running the local DAG first"
    t0="$(now)"
    (cd "$LOCAL" && "$SNAKEMAKE" --configfile "$CONFIG" --cores "$(nproc)") >"$WORK.local.log" 2>&1 \
        || { tail -n 40 "$WORK.local.log"; say "ERROR: local run failed (log: $WORK.local.log)"; exit 1; }
    local_wall="$(since "$t0")"
    local_source="measured here"
fi
say "local run: complete in $LOCAL (wall ${local_wall:-unknown} s, ${local_source})"

# ---- 2. SLURM up (and down on every exit, if started here) ----
started_here=0
cleanup() {
    local rc=$?
    if [ "$started_here" = 1 ]; then bash "$HERE/slurm-down.sh" || true; fi
    exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT TERM
if [ "$(sinfo -h -n localhost -o %t 2>/dev/null | head -n 1)" != idle ]; then started_here=1; fi
t0="$(now)"
set +e
bash "$HERE/slurm-up.sh"
up_rc=$?
set -e
if [ "$up_rc" = 77 ]; then
    started_here=0
    say "SKIPPED: SLURM cannot be installed or started on this machine (see slurm-up message above)"
    exit 0
fi
[ "$up_rc" = 0 ] || { say "ERROR: slurm-up.sh failed (exit $up_rc; logs in $STATE/log)"; exit 1; }
say "SLURM up in $(since "$t0") s: $(sinfo -h -o '%P %D node(s) %c CPUs %m MB %t' | head -n 1)"

# ---- 3. a separate working copy, then the SLURM run ----
# shellcheck source=tree.sh
source "$HERE/tree.sh"
copy_tree "$ROOT" "$WC"
# PICKER_SLURM_REUSE: space-separated paths (results, logs, benchmarks) copied from the local root into the working
# copy, file times kept, as a resumed run holds them: their jobs do not run again under SLURM (CI: the sub-policies)
if [ -n "${PICKER_SLURM_REUSE:-}" ]; then
    # shellcheck disable=SC2086  # the list is split on spaces on purpose
    (cd "$LOCAL" && tar -cf - $PICKER_SLURM_REUSE) | tar -C "$WC" -xf -
    say "SLURM run: reusing $(wc -w <<<"$PICKER_SLURM_REUSE") paths of the local run (PICKER_SLURM_REUSE)"
fi
ctld_log="$STATE/log/slurmctld.log"
ctld_before="$(wc -l <"$ctld_log" 2>/dev/null || echo 0)"
say "SLURM run: $CONFIG in $WC"
t0="$(now)"
set +e
(cd "$WC" && "$SNAKEMAKE" --workflow-profile profiles/slurm --configfile "$CONFIG" \
    --slurm-status-command squeue --slurm-init-seconds-before-status-checks 1 \
    --slurm-keep-successful-logs --jobs "$(nproc)" --retries 0 --keep-going) >"$WORK/slurm-run.log" 2>&1
run_rc=$?
set -e
slurm_wall="$(since "$t0")"
submitted="$(grep -c "has been submitted with SLURM jobid" "$WORK/slurm-run.log" || true)"
completed="$(tail -n +"$((ctld_before + 1))" "$ctld_log" | grep -c "_job_complete: JobId=[0-9]* done" || true)"
failed="$(tail -n +"$((ctld_before + 1))" "$ctld_log" | grep -c "_job_complete: JobId=[0-9]* WEXITSTATUS [1-9]" || true)"
local_jobs="$(cd "$WC" && "$SNAKEMAKE" --configfile "$CONFIG" --workflow-profile none -n -F --quiet rules 2>/dev/null \
    | awk '$1 == "total" {print $2; exit}')"
if [ "$run_rc" != 0 ]; then
    tail -n 60 "$WORK/slurm-run.log"
    say "ERROR: SLURM run failed (exit $run_rc; log $WORK/slurm-run.log; job logs $WC/.snakemake/slurm_logs/)"
    exit 1
fi
say "SLURM run: complete in $slurm_wall s; $submitted jobs submitted by Snakemake (DAG: ${local_jobs:-?} jobs incl. local rule all), $completed completed by slurmctld, $failed failed"
if [ "$submitted" -lt 1 ] || [ "$completed" -lt "$submitted" ]; then
    say "ERROR: expected every submitted job to complete under slurmctld ($submitted submitted, $completed completed)"
    exit 1
fi

# ---- 4. compare ----
"$PYTHON" "$HERE/compare_results.py" "$LOCAL" "$WC" --json "$WORK/comparison.json"
say "PASS: SLURM results equal the local results; wall time local ${local_wall:-unknown} s, SLURM $slurm_wall s; $submitted SLURM jobs"
