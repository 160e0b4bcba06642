#!/usr/bin/env bash
# stop.sh — stop the single-node Slurm that ci/slurm/start.sh started on this machine (CI/tests).
#
# It signals the daemons by the PIDs start.sh recorded in the state directory
# ($RAILDYN_SLURM_STATE, default /tmp/raildyn-slurm), in reverse start order (slurmd, slurmctld,
# munged), and waits for each to exit: SIGTERM first, SIGKILL after $RAILDYN_SLURM_STOP_TIMEOUT
# seconds (default 20). Missing PID files and already-dead processes are fine. It never kills by
# name, so daemons it did not start are left alone.
#
# With an existing cluster there is nothing to stop: do not run start.sh or this script.

set -euo pipefail

state="${RAILDYN_SLURM_STATE:-/tmp/raildyn-slurm}"
timeout="${RAILDYN_SLURM_STOP_TIMEOUT:-20}"

log() { printf 'stop.sh: %s\n' "$*" >&2; }

# Stop the daemon whose PID is in $state/<name>.pid, if it is still that daemon.
# True while <pid> is a live (not zombie) process.
running() {
    local stat
    stat="$(ps -o stat= -p "$1" 2>/dev/null || true)"
    [[ -n "$stat" && "$stat" != Z* ]]
}

stop_one() {
    local name="$1" pidfile="$state/$1.pid" pid deadline
    [[ -s "$pidfile" ]] || { log "$name: no PID recorded"; return 0; }
    pid="$(<"$pidfile")"
    # Only signal the PID if it still runs the named program (guards against PID reuse).
    if [[ ! "$pid" =~ ^[0-9]+$ ]] || [[ "$(ps -o comm= -p "$pid" 2>/dev/null || true)" != "$name" ]] \
        || ! running "$pid"; then
        log "$name: not running"
        rm -f "$pidfile"
        return 0
    fi
    kill -TERM "$pid" 2>/dev/null || true             # it may exit between the check and here
    deadline=$((SECONDS + timeout))
    while running "$pid" && ((SECONDS < deadline)); do
        sleep 0.2
    done
    if running "$pid"; then
        log "$name ($pid) ignored SIGTERM for ${timeout}s; sending SIGKILL"
        kill -KILL "$pid" 2>/dev/null || true
        while running "$pid"; do sleep 0.1; done
    fi
    log "$name ($pid) stopped"
    rm -f "$pidfile"
}

for name in slurmd slurmctld munged; do
    stop_one "$name"
done
