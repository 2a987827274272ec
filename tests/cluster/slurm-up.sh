#!/usr/bin/env bash
# Bring up a real single-node SLURM (munged + slurmctld + slurmd) on this machine, for tests.
#
#   bash tests/cluster/slurm-up.sh        # install if missing, configure, start, wait until idle
#   bash tests/cluster/slurm-down.sh      # stop what this script started (by PID)
#
# Idempotent: a cluster this script already started and that is idle is left as it is.
# Exit status: 0 up and idle; 77 SLURM cannot be installed here (the caller skips); 1 failure.
# No systemd: the daemons are started directly and their PIDs kept in $PICKER_SLURM_STATE.
# Slurm reads /etc/slurm/slurm.conf (the executor plugin's job step strips SLURM_CONF, so the
# config must be at the compiled-in path); an existing slurm.conf not written by this script is
# never overwritten.
set -euo pipefail

STATE="${PICKER_SLURM_STATE:-/tmp/picker-slurm}"
# shellcheck source=slurm-conf.sh
source "$(dirname "${BASH_SOURCE[0]}")/slurm-conf.sh"  # CONF, MARKER, conf_is_ours
NODE=localhost
PARTITION="${PICKER_SLURM_PARTITION:-debug}"
PACKAGES="slurmctld slurmd slurm-client munge"

say() { printf 'slurm-up: %s\n' "$*" >&2; }
skip() { say "SKIP: $*"; exit 77; }
die() { say "ERROR: $*"; exit 1; }

as_root() {
    if [ "$(id -u)" -eq 0 ]; then "$@"
    elif command -v sudo >/dev/null 2>&1 && sudo -n true 2>/dev/null; then sudo -n "$@"
    else return 126
    fi
}

alive() {  # alive <pidfile>: the PID in the file is a running process
    [ -s "$1" ] && kill -0 "$(cat "$1")" 2>/dev/null
}

node_state() {
    sinfo -h -n "$NODE" -o %t 2>/dev/null | head -n 1 || true
}

# ---- 1. install (Debian/Ubuntu packages), or skip where that is impossible ----
missing=""
for bin in slurmctld slurmd sinfo sbatch squeue munged; do
    command -v "$bin" >/dev/null 2>&1 || [ -x "/usr/sbin/$bin" ] || missing="$missing $bin"
done
if [ -n "$missing" ]; then
    command -v apt-get >/dev/null 2>&1 || skip "missing${missing} and no apt-get to install $PACKAGES"
    as_root true 2>/dev/null || skip "missing${missing}; installing needs root or passwordless sudo"
    say "installing $PACKAGES (missing:${missing})"
    # Another apt may hold the dpkg lock: wait for it instead of failing.
    if ! as_root env DEBIAN_FRONTEND=noninteractive apt-get -o DPkg::Lock::Timeout=600 install -y \
            --no-install-recommends $PACKAGES >"${TMPDIR:-/tmp}/picker-slurm-apt.log" 2>&1; then
        as_root env DEBIAN_FRONTEND=noninteractive apt-get -o DPkg::Lock::Timeout=600 update \
            >>"${TMPDIR:-/tmp}/picker-slurm-apt.log" 2>&1 || true
        as_root env DEBIAN_FRONTEND=noninteractive apt-get -o DPkg::Lock::Timeout=600 install -y \
            --no-install-recommends $PACKAGES >>"${TMPDIR:-/tmp}/picker-slurm-apt.log" 2>&1 \
            || skip "apt-get install $PACKAGES failed (log: ${TMPDIR:-/tmp}/picker-slurm-apt.log)"
    fi
fi
[ "$(id -u)" -eq 0 ] || skip "starting slurmctld/slurmd/munged needs root (uid $(id -u))"
export PATH="$PATH:/usr/sbin:/sbin"

# ---- 2. already up? ----
if alive "$STATE/munged.pid" && alive "$STATE/slurmctld.pid" && alive "$STATE/slurmd.pid" \
        && [ "$(node_state)" = idle ]; then
    say "already up (node $NODE idle, state in $STATE)"
    exit 0
fi

# ---- 3. configuration ----
mkdir -p "$STATE/ctld" "$STATE/d" "$STATE/log" /run/munge /var/log/munge /var/lib/munge
if [ -e "$CONF" ] && ! conf_is_ours; then
    die "$CONF exists and was not written by this script; refusing to overwrite a real cluster's config"
fi
cpus="$(nproc)"
# RealMemory must not exceed what slurmd detects: 80% of the total, and a per-CPU default below it.
real_mem="$(awk '/^Mem:/ {print int($2 * 0.8)}' <(free -m))"
def_mem=$(( real_mem / cpus < 2000 ? real_mem / cpus : 2000 ))
mkdir -p /etc/slurm
tmp_conf="$(mktemp /etc/slurm/.slurm.conf.XXXXXX)"
cat >"$tmp_conf" <<CONF
$MARKER
# Single-node test cluster: no accounting, no cgroups, no systemd.
ClusterName=picker-test
SlurmctldHost=$NODE
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
StateSaveLocation=$STATE/ctld
SlurmdSpoolDir=$STATE/d
SlurmctldPidFile=$STATE/slurmctld.pid
SlurmdPidFile=$STATE/slurmd.pid
SlurmctldLogFile=$STATE/log/slurmctld.log
SlurmdLogFile=$STATE/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
MpiDefault=none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
# Finished jobs stay visible to squeue well beyond the executor's status interval.
MinJobAge=300
ReturnToService=2
SchedulerType=sched/backfill
DefMemPerCPU=$def_mem
NodeName=$NODE CPUs=$cpus RealMemory=$real_mem State=UNKNOWN
PartitionName=$PARTITION Nodes=$NODE Default=YES MaxTime=INFINITE State=UP
CONF
chmod 644 "$tmp_conf"
mv -f "$tmp_conf" "$CONF"

# ---- 4. munge ----
if [ ! -s /etc/munge/munge.key ]; then
    mungekey --create --keyfile=/etc/munge/munge.key
fi
chown munge:munge /etc/munge/munge.key /run/munge /var/log/munge /var/lib/munge 2>/dev/null || true
chmod 400 /etc/munge/munge.key
if ! alive "$STATE/munged.pid"; then
    # munged refuses to run as root; its socket is the default one slurm's auth/munge uses.
    mkdir -p "$STATE/munge" && chown munge:munge "$STATE/munge" && chmod 700 "$STATE/munge"
    runuser -u munge -- munged --pid-file="$STATE/munge/munged.pid" --log-file="$STATE/munge/munged.log" \
        || die "munged failed to start (log: $STATE/munge/munged.log)"
    ln -sf "$STATE/munge/munged.pid" "$STATE/munged.pid"
fi
for _ in $(seq 50); do munge -n </dev/null | unmunge >/dev/null 2>&1 && break; sleep 0.1; done
munge -n </dev/null | unmunge >/dev/null 2>&1 || die "munge credentials do not round-trip (log: $STATE/munge/munged.log)"

# ---- 5. slurmctld, slurmd ----
if ! alive "$STATE/slurmctld.pid"; then
    slurmctld || die "slurmctld failed to start (log: $STATE/log/slurmctld.log)"
fi
if ! alive "$STATE/slurmd.pid"; then
    slurmd -N "$NODE" || die "slurmd failed to start (log: $STATE/log/slurmd.log)"
fi

# ---- 6. wait until the node is idle ----
state=""
for i in $(seq 120); do
    state="$(node_state)"
    case "$state" in
        idle) break ;;
        down*|drain*|unk*) [ "$i" -gt 10 ] && scontrol update nodename="$NODE" state=resume 2>/dev/null || true ;;
    esac
    sleep 0.5
done
[ "$state" = idle ] || die "node $NODE is '${state:-not reported}' after 60 s, not idle (logs: $STATE/log/)"
say "up: node $NODE idle, $cpus CPUs, ${real_mem} MB, partition $PARTITION (state in $STATE)"
