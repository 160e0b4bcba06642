#!/usr/bin/env bash
# start.sh — start a real single-node Slurm on THIS machine, for CI jobs and tests.
#
# What it does (Debian bookworm, run as root, no systemd, no cgroups):
#   1. installs Debian's `slurm-wlm` and `munge` with apt, unless `sbatch`, `slurmctld`, `slurmd`
#      and `munged` are already on PATH;
#   2. writes a munge key (1024 random bytes, mode 0400, owner munge) if there is none;
#   3. writes a minimal /etc/slurm/slurm.conf for one node (this host, all its CPUs, one
#      partition `debug`);
#   4. starts `munged`, `slurmctld` and `slurmd` directly as daemons and records their PIDs in
#      the state directory ($RAILDYN_SLURM_STATE, default /tmp/raildyn-slurm);
#   5. waits (at most $RAILDYN_SLURM_TIMEOUT seconds, default 60) until `sinfo` shows the node
#      `idle`; on timeout it prints the daemons' logs and exits non-zero.
# It is idempotent: when the daemons of a previous start are alive and the node is idle it only
# prints the ready line. The last line it prints is
#   slurm ready: partition=<name> cpus=<n>
# Stop everything again with ci/slurm/stop.sh (same RAILDYN_SLURM_STATE).
#
# Using an existing cluster instead: there is nothing to start. On a login node of the cluster
# `sbatch`, `squeue` and `sinfo` already talk to the site's controller; submit the job script with
# `sbatch` from a directory on a shared filesystem and do not run this script (or stop.sh).

set -euo pipefail

state="${RAILDYN_SLURM_STATE:-/tmp/raildyn-slurm}"   # PIDs, logs, spool and controller state live here
timeout="${RAILDYN_SLURM_TIMEOUT:-60}"               # seconds to wait for the node to become idle
conf=/etc/slurm/slurm.conf
key=/etc/munge/munge.key
host="$(hostname -s)"                                # SlurmctldHost and NodeName must be the short name
partition=debug

log() { printf 'start.sh: %s\n' "$*" >&2; }

# True when the PID recorded in $state/<name>.pid belongs to a live process running <name>.
# Checking the command name guards against a PID reused by an unrelated process.
alive() {
    local name="$1" pid
    [[ -s "$state/$name.pid" ]] || return 1
    pid="$(<"$state/$name.pid")"
    [[ "$pid" =~ ^[0-9]+$ ]] || return 1
    # `comm stat` of the PID, e.g. "slurmd S"; a zombie (Z) has exited even if not yet reaped.
    read -r comm stat < <(ps -o comm=,stat= -p "$pid" 2>/dev/null || true) || true
    [[ "${comm:-}" == "$name" && "${stat:-Z}" != Z* ]]
}

# The node's state as sinfo prints it (e.g. `idle`, `down*`, `unknown*`), empty when unreachable.
node_state() {
    sinfo -h -n "$host" -o %T 2>/dev/null | head -n 1 || true
}

ready_line() {
    local cpus
    cpus="$(sinfo -h -p "$partition" -o %C 2>/dev/null | awk -F/ '{print $4}' || true)"  # %C = alloc/idle/other/total
    printf 'slurm ready: partition=%s cpus=%s\n' "$partition" "${cpus:-$(nproc)}"
}

if [[ "$(id -u)" -ne 0 ]]; then
    log "must run as root (it writes /etc/slurm and starts the daemons)"
    exit 1
fi

# --- idempotence: a previous start is still up --------------------------------------------------
if alive munged && alive slurmctld && alive slurmd && [[ "$(node_state)" == idle ]]; then
    log "daemons from a previous start are running and $host is idle"
    ready_line
    exit 0
fi

# --- 1. packages ---------------------------------------------------------------------------------
# Debian puts the daemons in /usr/sbin, which a non-login root shell may lack on PATH.
export PATH="$PATH:/usr/sbin:/sbin"
missing=0
for cmd in sbatch slurmctld slurmd munged; do
    command -v "$cmd" >/dev/null 2>&1 || missing=1
done
if [[ "$missing" -eq 1 ]]; then
    log "installing slurm-wlm and munge with apt-get"
    export DEBIAN_FRONTEND=noninteractive            # no debconf prompts in CI
    apt-get update
    apt-get install -y --no-install-recommends slurm-wlm munge
fi

# A half-started previous run (some daemons dead, or node not idle) is cleaned up first, so that
# the daemons below are the only ones and their PIDs are the ones recorded.
if [[ -d "$state" ]]; then
    "$(dirname "${BASH_SOURCE[0]}")/stop.sh" >/dev/null 2>&1 || true
fi

# Keep the previous run's logs in log.prev, so that a timeout below prints only this run's logs.
if [[ -d "$state/log" ]]; then
    rm -rf "$state/log.prev"
    mv "$state/log" "$state/log.prev"
fi
mkdir -p "$state/log" "$state/ctld" "$state/spool"  # StateSaveLocation and SlurmdSpoolDir must exist

# --- 2. munge key --------------------------------------------------------------------------------
if [[ ! -s "$key" ]]; then
    log "writing $key"
    install -d -m 0700 -o munge -g munge /etc/munge
    (umask 0377 && dd if=/dev/urandom of="$key" bs=1024 count=1 status=none)
    chown munge:munge "$key"
    chmod 0400 "$key"
fi
# munged refuses to start unless its run and log directories exist and belong to munge.
install -d -m 0755 -o munge -g munge /run/munge /var/log/munge /var/lib/munge

# --- 3. slurm.conf -------------------------------------------------------------------------------
cpus="$(nproc)"
# RealMemory must not exceed what slurmd detects, or the node is drained as "Low RealMemory";
# 95 % of MemTotal leaves margin.
mem_mb="$(awk '/^MemTotal:/ {printf "%d", $2 / 1024 * 0.95}' /proc/meminfo)"
mkdir -p /etc/slurm
cat >"$conf" <<CONF
# Written by ci/slurm/start.sh: a single-node Slurm for CI and tests. Do not use in production.
ClusterName=raildyn-ci
SlurmctldHost=$host
SlurmUser=root
AuthType=auth/munge
CredType=cred/munge
StateSaveLocation=$state/ctld
SlurmdSpoolDir=$state/spool
SlurmctldPidFile=$state/slurmctld.daemon.pid
SlurmdPidFile=$state/slurmd.daemon.pid
SlurmctldLogFile=$state/log/slurmctld.log
SlurmdLogFile=$state/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
# No cgroups on this machine: track processes through /proc and bind no tasks.
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
# No mail on this machine; without this slurmctld logs "Configured MailProg is invalid".
MailProg=/bin/true
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
# A node that was down (e.g. after a restart) comes back as soon as its slurmd registers.
ReturnToService=2
# Finished jobs are purged from the controller (and so from \`squeue -j\`) 10 s after they end
# instead of the default 300 s, so a test polling squeue does not wait five minutes.
MinJobAge=10
# Start batch jobs at once (the default batch_sched_delay leaves 3 s between array tasks).
SchedulerParameters=batch_sched_delay=0
NodeName=$host CPUs=$cpus RealMemory=$mem_mb State=UNKNOWN
PartitionName=$partition Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF

# --- 4. daemons ----------------------------------------------------------------------------------
# munged: --force accepts ownership/permission warnings about its directories; -F stays in the
# foreground so that $! is the daemon's own PID (we background it ourselves).
nohup munged -F --force >"$state/log/munged.out" 2>&1 &
echo $! >"$state/munged.pid"
# munged needs a moment to create its socket; slurmctld fails to authenticate without it.
for _ in $(seq 1 50); do
    [[ -S /run/munge/munge.socket.2 ]] && break
    sleep 0.1
done

# -D keeps each Slurm daemon in the foreground for the same reason (its $! is its PID);
# `-c` makes slurmctld start from a clean state (no jobs or node states left from an earlier run).
nohup slurmctld -D -c >"$state/log/slurmctld.out" 2>&1 &
echo $! >"$state/slurmctld.pid"
nohup slurmd -D >"$state/log/slurmd.out" 2>&1 &
echo $! >"$state/slurmd.pid"

# --- 5. wait for the node ------------------------------------------------------------------------
deadline=$((SECONDS + timeout))
st=""
while ((SECONDS < deadline)); do
    st="$(node_state)"
    [[ "$st" == idle ]] && break
    for name in munged slurmctld slurmd; do
        alive "$name" || { st="$name died"; break 2; }  # no point waiting for a dead daemon
    done
    sleep 0.5
done

if [[ "$st" != idle ]]; then
    log "node $host not idle after ${timeout}s (last state: '${st:-no answer}'); logs follow"
    for f in "$state"/log/* /var/log/munge/munged.log; do
        printf '===== %s =====\n' "$f" >&2
        tail -n 50 "$f" >&2 || true
    done
    exit 1
fi
ready_line
