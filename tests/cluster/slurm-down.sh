#!/usr/bin/env bash
# Stop the single-node SLURM that tests/cluster/slurm-up.sh started: cancel its jobs, then
# stop slurmd, slurmctld and munged by the PIDs in $PICKER_SLURM_STATE. Idempotent: daemons
# that are not running are skipped. Installed packages stay; /etc/slurm/slurm.conf goes if slurm-up.sh wrote it
# (it writes it again on every start). A config that names a stopped controller costs every Snakemake process on the
# machine ~9 s: the SLURM executor plugin runs `scontrol show config` when Snakemake loads its plugins, and scontrol
# retries the controller for that long; with no config it fails at once.
set -uo pipefail

STATE="${PICKER_SLURM_STATE:-/tmp/picker-slurm}"
export PATH="$PATH:/usr/sbin:/sbin"
say() { printf 'slurm-down: %s\n' "$*" >&2; }

stop() {  # stop <name>: TERM the PID in $STATE/<name>.pid, wait up to 10 s, then KILL
    local pidfile="$STATE/$1.pid" pid
    [ -s "$pidfile" ] || return 0
    pid="$(cat "$pidfile")"
    if kill -0 "$pid" 2>/dev/null; then
        kill -TERM "$pid" 2>/dev/null || true
        for _ in $(seq 100); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
        if kill -0 "$pid" 2>/dev/null; then
            say "$1 (pid $pid) ignored TERM; killing"
            kill -KILL "$pid" 2>/dev/null || true
        fi
        say "stopped $1 (pid $pid)"
    fi
    rm -f "$pidfile"
}

# Jobs on this test cluster are ours (submitted by the tests); cancel them while slurmctld runs.
if [ -s "$STATE/slurmctld.pid" ] && kill -0 "$(cat "$STATE/slurmctld.pid")" 2>/dev/null \
        && command -v scancel >/dev/null 2>&1; then
    jobs="$(squeue -h -o %i 2>/dev/null || true)"
    if [ -n "$jobs" ]; then
        say "cancelling jobs: $(echo $jobs)"
        # shellcheck disable=SC2086
        scancel $jobs 2>/dev/null || true
        for _ in $(seq 50); do [ -z "$(squeue -h -o %i -t R,CG 2>/dev/null)" ] && break; sleep 0.2; done
    fi
fi
stop slurmd
stop slurmctld
stop munged
# shellcheck source=slurm-conf.sh
source "$(dirname "${BASH_SOURCE[0]}")/slurm-conf.sh"
if conf_is_ours; then
    rm -f "$CONF" && say "removed $CONF (written by slurm-up.sh)"
fi
exit 0
