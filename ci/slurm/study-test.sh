#!/usr/bin/env bash
# study-test.sh — the Slurm integration test of `raildyn study`: a study run as a Slurm array job
# gives the same bytes as the same study run locally.
#
# Usage: ci/slurm/study-test.sh RAILDYN_BINARY
#
# Slurm must be up already (the single-node Slurm of ci/slurm/start.sh); this script neither
# starts nor stops it. RAILDYN_BINARY is the raildyn executable to test (a release or a test-profile
# build); the sbatch script it writes calls that same executable.
# With the small study fixtures/studies/slurm-small.toml (18 short runs) it
#   1. plans the study into two fresh directories A and B under one temporary directory;
#   2. runs A locally: `raildyn study run A --jobs 2`;
#   3. writes B's sbatch script (`raildyn study slurm B --partition debug --time 00:10:00`),
#      submits it with `sbatch --parsable` and waits (at most $RAILDYN_STUDY_TEST_TIMEOUT
#      seconds, default 300) until the array job has left the queue;
#   4. checks that `raildyn study status B --json` reports every run done and none failed;
#   5. compares every runs/*.json of A and B byte for byte;
#   6. prints one line with the timings:
#      slurm study: 18 runs through sbatch in N s, identical to the local run (…)
# On any failure it prints what went wrong (the array tasks' logs when the Slurm side failed),
# cancels its job if it is still queued, keeps the temporary directory for inspection and exits
# non-zero. On success it removes the temporary directory.
#
# Environment: RAILDYN_STUDY_TEST_TIMEOUT (seconds, default 300), RAILDYN_SLURM_PARTITION
# (default debug, the partition of start.sh), TMPDIR (where the temporary directory goes; on a
# real cluster it must be on a filesystem the compute nodes share).

set -euo pipefail

log() { printf 'study-test.sh: %s\n' "$*" >&2; }
fail() { log "FAILED: $*"; exit 1; }

if [[ $# -ne 1 ]]; then
    printf 'usage: %s RAILDYN_BINARY\n' "$0" >&2
    exit 2
fi

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
study="$root/fixtures/studies/slurm-small.toml"
expected_runs=18                                   # 9 CCD runs (2 factors) × 2 Lenoir levels
partition="${RAILDYN_SLURM_PARTITION:-debug}"
timeout="${RAILDYN_STUDY_TEST_TIMEOUT:-300}"

[[ -x "$1" && -f "$1" ]] || fail "'$1' is not an executable file"
# The sbatch script calls the executable that wrote it by its absolute path; resolve ours too.
raildyn="$(cd "$(dirname "$1")" && pwd)/$(basename "$1")"
[[ -f "$study" ]] || fail "no study file $study"
for cmd in sbatch squeue sinfo scancel cmp; do
    command -v "$cmd" >/dev/null 2>&1 || fail "'$cmd' is not on PATH (is Slurm installed? ci/slurm/start.sh)"
done
if [[ -z "$(sinfo -h -p "$partition" -o %P 2>/dev/null || true)" ]]; then
    fail "Slurm does not answer or has no partition '$partition'; start it with ci/slurm/start.sh"
fi

# Wall-clock seconds since the epoch with microseconds (bash 5), and differences of them.
now() { printf '%s' "$EPOCHREALTIME"; }
since() { awk -v a="$1" -v b="$(now)" 'BEGIN { printf "%.1f", b - a }'; }

# An integer field of `raildyn study status DIR --json` (whitespace and layout do not matter).
status_field() {
    local json="$1" key="$2" value
    value="$(printf '%s' "$json" | tr -d ' \n\t' | grep -o "\"$key\":[0-9]*" | cut -d: -f2 || true)"
    [[ "$value" =~ ^[0-9]+$ ]] || fail "no integer '$key' in the status: $json"
    printf '%s' "$value"
}

# True while job $1 is in the queue. `squeue -h -j ID` prints nothing once the job has left it
# and, after MinJobAge, also exits 1 ("Invalid job id"): only its output counts.
queued() { [[ -n "$(squeue -h -j "$1" 2>/dev/null || true)" ]]; }

print_task_logs() {
    local f found=0
    for f in "$B"/slurm/*.out; do
        [[ -e "$f" ]] || continue
        found=1
        printf '===== %s =====\n' "$f" >&2
        cat "$f" >&2 || true
    done
    [[ "$found" -eq 1 ]] || log "no task logs in $B/slurm/"
}

t_start="$(now)"
tmp="$(mktemp -d "${TMPDIR:-/tmp}/raildyn-study-test.XXXXXX")"
A="$tmp/A"
B="$tmp/B"
job=""
cleanup() {
    local rc=$?
    if [[ -n "$job" ]] && queued "$job"; then
        log "cancelling job $job"
        scancel "$job" 2>/dev/null || true
    fi
    if [[ "$rc" -eq 0 ]]; then
        rm -rf "$tmp"
    else
        log "kept $tmp for inspection"
    fi
    exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

# --- 1. plan A and B -----------------------------------------------------------------------------
for dir in "$A" "$B"; do
    "$raildyn" study plan "$study" --dir "$dir" >/dev/null || fail "study plan into $dir"
done
runs="$(status_field "$("$raildyn" study status "$A" --json)" runs)"
[[ "$runs" -eq "$expected_runs" ]] || fail "the plan has $runs runs, expected $expected_runs"

# --- 2. A locally ----------------------------------------------------------------------------------
log "running $runs runs locally (--jobs 2)"
t0="$(now)"
"$raildyn" study run "$A" --jobs 2 >&2 || fail "the local run (study run $A --jobs 2)"
t_local="$(since "$t0")"
st="$("$raildyn" study status "$A" --json)"
done_a="$(status_field "$st" "done")"
failed_a="$(status_field "$st" "failed")"
[[ "$done_a" -eq "$runs" && "$failed_a" -eq 0 ]] || fail "the local run is incomplete: $st"

# --- 3. B through sbatch ---------------------------------------------------------------------------
"$raildyn" study slurm "$B" --partition "$partition" --time 00:10:00 >/dev/null \
    || fail "study slurm $B"
t0="$(now)"
out="$(sbatch --parsable "$B/slurm.sbatch")" || fail "sbatch $B/slurm.sbatch"
job="${out%%;*}"                                   # --parsable prints ID or ID;CLUSTER
[[ "$job" =~ ^[0-9]+$ ]] || fail "sbatch printed '$out', not a job id"
log "submitted array job $job ($runs tasks); waiting at most ${timeout}s"
deadline=$((SECONDS + timeout))
while queued "$job"; do
    if ((SECONDS >= deadline)); then
        squeue -j "$job" >&2 2>/dev/null || true
        print_task_logs
        fail "job $job still queued after ${timeout}s"
    fi
    sleep 0.5
done
t_slurm="$(since "$t0")"

# --- 4. B's status ---------------------------------------------------------------------------------
st="$("$raildyn" study status "$B" --json)" || { print_task_logs; fail "study status $B"; }
done_b="$(status_field "$st" "done")"
failed_b="$(status_field "$st" "failed")"
if [[ "$done_b" -ne "$runs" || "$failed_b" -ne 0 ]]; then
    print_task_logs
    fail "after the array job: $done_b of $runs done, $failed_b failed: $st"
fi

# --- 5. A and B byte for byte ----------------------------------------------------------------------
shopt -s nullglob                                  # no results at all → an empty list
differ=()
for f in "$A"/runs/*.json "$B"/runs/*.json; do
    name="$(basename "$f")"
    [[ -e "$A/runs/$name" && -e "$B/runs/$name" ]] || { differ+=("$name (only in one)"); continue; }
    [[ "$f" == "$A"/* ]] || continue                  # each pair once
    cmp -s "$A/runs/$name" "$B/runs/$name" || differ+=("$name")
done
if [[ ${#differ[@]} -gt 0 ]]; then
    fail "the Slurm results differ from the local ones: ${differ[*]}"
fi
compared="$(find "$A/runs" -maxdepth 1 -name '*.json' | wc -l)"
[[ "$compared" -eq "$runs" ]] || fail "compared $compared result files, expected $runs"

# --- 6. summary ------------------------------------------------------------------------------------
printf 'slurm study: %s runs through sbatch in %s s, identical to the local run (local --jobs 2: %s s, whole test %s s)\n' \
    "$runs" "$t_slurm" "$t_local" "$(since "$t_start")"
