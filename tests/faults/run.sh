#!/usr/bin/env bash
# Fault injection on the smoke DAG, each in a scratch working copy (results never collide). Each copy holds the
# reference run's results, logs and benchmarks less one scenario's pickers of one variant, so that its run has
# those 4 pickers (2 terms x 2 seeds), the statistics and the report to do (the sub-policies, scenarios and baselines are the reference's, as on a
# machine that resumes a run; training them again would repeat the reference's smoke for no new check):
#   1. SIGKILL to the whole DAG (Snakemake's session: it and every running job) mid-run, then
#      `snakemake --unlock` and a rerun: results identical to an uninterrupted run;
#   2. SIGKILL to one running picker job under --keep-going: the rerun redoes that job and only
#      what depends on it (the statistics and the report), and the results are identical again;
#   3. a truncated intermediate output (a picker's evaluations.npz, a sub-policy's summary.json):
#      its consumer refuses it with a message naming the file instead of computing on it.
#
#   bash tests/faults/run.sh            # after a complete smoke run in the repo root (.ci/run's)
#
# Environment: PICKER_FAULT_REFERENCE (the uninterrupted run's project root, default the repo root;
# run there first if incomplete), PICKER_FAULT_WORK (scratch, default /tmp/picker-bench-faults).
set -euo pipefail
HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
ROOT="$(cd "$HERE/../.." && pwd)"
REF="${PICKER_FAULT_REFERENCE:-$ROOT}"
WORK="${PICKER_FAULT_WORK:-/tmp/picker-bench-faults}"
CONFIG=config/smoke.yaml
SNAKEMAKE="${SNAKEMAKE:-$ROOT/.venv/bin/snakemake}"
PYTHON="${PYTHON:-$(dirname "$SNAKEMAKE")/python}"
# shellcheck source=../cluster/tree.sh
source "$ROOT/tests/cluster/tree.sh"
say() { printf 'faults: %s\n' "$*"; }
fail() { say "FAIL: $*"; exit 1; }
smk() { (cd "$1" && shift && "$SNAKEMAKE" --configfile "$CONFIG" "$@"); }
mkdir -p "$WORK"

if ! smk "$REF" -n --quiet 2>&1 | grep -q "Nothing to be done"; then
    say "reference run in $REF incomplete: running it first"
    smk "$REF" --cores 2 >"$WORK/reference.log" 2>&1 || { tail -n 30 "$WORK/reference.log"; fail "reference run"; }
fi

start_dag() {  # start_dag DIR LOG [args]: the smoke DAG in its own session; DAG_PID = its pid = session id
    local dir="$1" log="$2"
    shift 2
    (cd "$dir" && exec setsid "$SNAKEMAKE" --configfile "$CONFIG" --cores 2 "$@" >"$log" 2>&1) &
    DAG_PID=$!
}
wait_for() {  # wait_for SECONDS COMMAND...: poll every 0.2 s until COMMAND succeeds
    local deadline=$(( $(date +%s) + $1 ))
    shift
    until "$@"; do
        [ "$(date +%s)" -lt "$deadline" ] || return 1
        sleep 0.2
    done
}
finished_at_least() { [ "$(grep -c "Finished job" "$1" 2>/dev/null || true)" -ge "$2" ]; }
job_counts() {  # job_counts DIR: "rule count" lines of a dry run
    smk "$1" -n --quiet rules 2>/dev/null | awk '/^[a-z_]+ +[0-9]+$/ && $1 != "total" {print $1, $2}' | sort -u
}
resumed_copy() {  # resumed_copy DIR SCENARIO/VARIANT: the tree and the reference's run less those pickers
    local dir="$1" scenario="$2" part
    copy_tree "$ROOT" "$dir"
    (cd "$REF" && tar -cf - results logs benchmarks) | tar -C "$dir" -xf -  # tar keeps the files' times
    for part in results/Pendulum-v1/pickers logs/pickers/Pendulum-v1 benchmarks/pickers/Pendulum-v1; do
        rm -rf "${dir:?}/$part/$scenario"
    done
    local got expected=$'all 1\npickers 4\nreport 1\nstats 1'
    got="$(job_counts "$dir")"
    [ "$got" = "$expected" ] || fail "the copy less $scenario's pickers would run: $(echo "$got" | tr '\n' ' '); expected: $(echo "$expected" | tr '\n' ' ')"
}

# ---- 1. kill the whole DAG, unlock, rerun ----
wc="$WORK/kill-dag"
resumed_copy "$wc" similar/paper
start_dag "$wc" "$WORK/kill-dag.1.log"
sid="$DAG_PID"
wait_for 600 finished_at_least "$WORK/kill-dag.1.log" 1 || fail "the DAG did not get 1 of its 7 jobs done in 10 min"
running="$(pgrep -s "$sid" -f "python -m picker" | wc -l || true)"
pkill -KILL -s "$sid" || true
wait "$sid" 2>/dev/null || true
wait_for 60 bash -c "! pgrep -s $sid >/dev/null" || fail "processes of the killed DAG are still alive"
done_before="$(grep -c "Finished job" "$WORK/kill-dag.1.log" || true)"
say "1. killed the whole DAG (session $sid) after $done_before finished jobs, with $running job(s) running"
smk "$wc" --unlock >/dev/null 2>&1
smk "$wc" --cores 2 >"$WORK/kill-dag.2.log" 2>&1 || { tail -n 30 "$WORK/kill-dag.2.log"; fail "rerun after the kill"; }
"$PYTHON" "$ROOT/tests/cluster/compare_results.py" "$REF" "$wc" >"$WORK/kill-dag.compare.log" \
    || { tail -n 30 "$WORK/kill-dag.compare.log"; fail "results after kill + unlock + rerun differ from the reference"; }
say "1. PASS: after --unlock and a rerun, $(grep -m1 identical "$WORK/kill-dag.compare.log")"

# ---- 2. kill one running job; the rerun redoes it and what depends on it ----
wc2="$WORK/kill-job"
resumed_copy "$wc2" differ/smdp
target="picker pickers --env Pendulum-v1 --scenario results/Pendulum-v1/scenarios/differ.json --term 6 --update smdp .* --seed 1 "
start_dag "$wc2" "$WORK/kill-job.1.log" --keep-going
sid="$DAG_PID"
wait_for 900 pgrep -s "$sid" -f "$target" >/dev/null || fail "the target picker job never started"
pkill -KILL -s "$sid" -f "$target"
if wait "$sid"; then fail "the run with a killed job reported success"; fi
grep -q "Error in rule pickers" "$WORK/kill-job.1.log" || fail "Snakemake did not report the killed job"
expected=$'all 1\npickers 1\nreport 1\nstats 1'
got="$(job_counts "$wc2")"
[ "$got" = "$expected" ] || fail "after killing one picker job the rerun would run: $(echo "$got" | tr '\n' ' '); expected: $(echo "$expected" | tr '\n' ' ')"
say "2. killed one picker job (differ smdp k6 seed 1); the rerun redoes exactly: $(echo "$got" | tr '\n' ' ')"
smk "$wc2" --cores 2 >"$WORK/kill-job.2.log" 2>&1 || { tail -n 30 "$WORK/kill-job.2.log"; fail "rerun after the killed job"; }
"$PYTHON" "$ROOT/tests/cluster/compare_results.py" "$REF" "$wc2" >"$WORK/kill-job.compare.log" \
    || { tail -n 30 "$WORK/kill-job.compare.log"; fail "results after the killed job differ from the reference"; }
say "2. PASS: $(grep -m1 identical "$WORK/kill-job.compare.log")"

# ---- 3. truncated intermediate outputs are refused by their consumers ----
npz="results/Pendulum-v1/pickers/similar/paper/k1/seed0/evaluations.npz"
head -c 200 "$wc/$npz" >"$wc/$npz.part" && mv "$wc/$npz.part" "$wc/$npz"
if smk "$wc" --cores 2 --forcerun stats >"$WORK/truncated-npz.log" 2>&1; then
    fail "the statistics were computed on a truncated $npz"
fi
grep -q "$npz: not a readable .npz" "$wc/logs/stats.log" \
    || { tail -n 20 "$wc/logs/stats.log"; fail "stats did not name the truncated $npz"; }
say "3. PASS: truncated $npz refused: $(grep -m1 "not a readable" "$wc/logs/stats.log")"
summary="results/Pendulum-v1/subpolicies/ppo-mlp/seed0/summary.json"
head -c 100 "$wc2/$summary" >"$wc2/$summary.part" && mv "$wc2/$summary.part" "$wc2/$summary"
if smk "$wc2" --cores 2 >"$WORK/truncated-summary.log" 2>&1; then
    fail "the DAG went on with a truncated $summary"
fi
grep -rq "$summary: not valid JSON, truncated or damaged" "$wc2/logs/scenarios" \
    || { grep -r "" "$wc2/logs/scenarios" | tail -n 20; fail "scenarios did not name the truncated $summary"; }
say "3. PASS: truncated $summary refused: $(grep -rhm1 "not valid JSON" "$wc2/logs/scenarios" | head -n 1)"
rm -rf "$wc" "$wc2"
say "PASS: every fault case"
