#!/usr/bin/env bash
# Runs a small sweep on a real, single-node Slurm brought up on this machine, and checks that the
# merged table equals a one-process run of the same sweep (timing columns aside).
#
#   bash scripts/slurm_check.sh [SOFTLEG_BINARY]     (default: target/release/softleg)
#
# It installs Debian's slurm-wlm and munge through apt-get where it can (root, apt-get present);
# where it cannot, it says "slurm check skipped: ..." and exits 0. It writes munge's key and
# Slurm's configuration into a temporary directory, starts munged, slurmctld and slurmd on
# localhost (ports 16817/16818), submits the sweep with scripts/sweep_submit.sh (a job array, one
# shard per task, and a merge job that waits for it with --dependency=afterok), and stops every
# daemon it started by its pid, whatever happens.
set -euo pipefail
cd "$(dirname "$0")/.."
repo=$(pwd)
softleg=$(realpath "${1:-target/release/softleg}")

skip() {
    echo "slurm check skipped: $*"
    exit 0
}

[ -x "$softleg" ] || { echo "slurm check: no softleg binary at $softleg" >&2; exit 1; }
if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
    [ "$(id -u)" = 0 ] || skip "slurm-wlm and munge are not installed and this is not root"
    command -v apt-get >/dev/null || skip "slurm-wlm and munge are not installed and there is no apt-get"
    echo "installing slurm-wlm and munge (apt-get)"
    export DEBIAN_FRONTEND=noninteractive
    if ! { apt-get update -qq && apt-get install -y -qq --no-install-recommends slurm-wlm munge; } \
        >/tmp/softleg-slurm-apt.log 2>&1; then
        skip "apt-get could not install slurm-wlm and munge (see /tmp/softleg-slurm-apt.log)"
    fi
fi
[ "$(id -u)" = 0 ] || skip "the daemons are started as root here, and this is not root"

dir=$(mktemp -d /tmp/softleg-slurm.XXXXXX)
chmod 0700 "$dir"
pids=()
stop_daemons() {
    for pidfile in "$dir/slurmd.pid" "$dir/slurmctld.pid" "$dir/munged.pid"; do
        if [ -s "$pidfile" ]; then
            kill "$(cat "$pidfile")" 2>/dev/null || true
        fi
    done
    # Wait for each to go, so that a second run finds the ports free.
    for pidfile in "$dir/slurmd.pid" "$dir/slurmctld.pid" "$dir/munged.pid"; do
        if [ -s "$pidfile" ]; then
            pid=$(cat "$pidfile")
            for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
        fi
    done
}
finish() {
    stop_daemons
    rm -rf "$dir"
}
trap finish EXIT

# munge: its own key, socket, pid and log in the temporary directory.
dd if=/dev/urandom of="$dir/munge.key" bs=1024 count=1 status=none
chmod 0600 "$dir/munge.key"
munged --force --key-file="$dir/munge.key" --socket="$dir/munge.socket" \
    --pid-file="$dir/munged.pid" --log-file="$dir/munged.log" --seed-file="$dir/munged.seed" || {
    cat "$dir/munged.log" >&2 2>/dev/null || true
    skip "munged would not start here (its log above)"
}

host=$(hostname -s)
mkdir -p "$dir/spool/ctld" "$dir/spool/d"
cat >"$dir/slurm.conf" <<EOF
ClusterName=softleg-check
SlurmctldHost=$host
SlurmctldPort=16817
SlurmdPort=16818
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$dir/munge.socket
CredType=cred/munge
StateSaveLocation=$dir/spool/ctld
SlurmdSpoolDir=$dir/spool/d
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/slurmctld.log
SlurmdLogFile=$dir/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
SlurmdTimeout=30
NodeName=$host CPUs=$(nproc) State=UNKNOWN
PartitionName=check Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF=$dir/slurm.conf
slurmctld -f "$SLURM_CONF" || skip "slurmctld would not start here"
slurmd -f "$SLURM_CONF" || skip "slurmd would not start here"

# Wait for the node to take work.
for _ in $(seq 60); do
    state=$(sinfo -h -o %t 2>/dev/null || true)
    case "$state" in idle*|mix*|alloc*) break ;; esac
    sleep 0.5
done
case "${state:-}" in
    idle*|mix*|alloc*) echo "slurm up: node $host $state" ;;
    *) # This machine cannot host the daemons (a container without what slurmd needs, say):
       # that is not a fault of the sweep, which is what this checks.
       tail -n 20 "$dir/slurmctld.log" "$dir/slurmd.log" >&2 || true
       skip "the Slurm node did not come up here (state '${state:-none}'; logs above)" ;;
esac

# The sweep: 2 payloads x 2 caps of the knee on the closed-form joint (fast), in 2 shards.
sweep=$dir/sweep.toml
cat >"$sweep" <<EOF
base = "knee_45kg"
heatmaps = ["completed", "peak_pressure_kpa"]

[axes]
load = ["closed-form"]
payload_kg = [20.0, 45.0]
cap_kpa = [40.0, 72.0]
EOF
out=$dir/out
PATH="$(dirname "$softleg"):$PATH" bash scripts/sweep_submit.sh "$sweep" "$out" 2 --cpus-per-task=1 \
    | tee "$dir/submit.log"
merge_job=$(tail -n 1 "$dir/submit.log" | sed -n 's/^merge job \([0-9]*\).*/\1/p')
[ -n "$merge_job" ] || { echo "slurm check: no merge job id" >&2; exit 1; }

# Wait for the merge job to leave the queue (at most 3 minutes).
for _ in $(seq 360); do
    squeue -h -j "$merge_job" 2>/dev/null | grep -q . || break
    sleep 0.5
done
[ -s "$out/all/results.csv" ] || {
    echo "slurm check: the merge wrote no table" >&2
    cat "$out"/logs/*.log >&2 2>/dev/null || true
    exit 1
}

# Each shard's own line: its runs and the wall time they took inside the job.
for log in "$out"/logs/shard_*.log; do
    echo "$(basename "$log" .log): $(grep -h '; ran ' "$log" || echo 'no summary line')"
done
# The same sweep in one process, and the two tables compared without their timing columns.
"$softleg" sweep "$sweep" --out "$dir/one" >/dev/null
python3 - "$out/all/results.csv" "$dir/one/results.csv" <<'PY'
import csv, sys
def table(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    timing = {c for c in rows[0] if c.endswith("wall_s") or c in ("wall_s", "elapsed_s")}
    return sorted(tuple((k, v) for k, v in r.items() if k not in timing) for r in rows)
merged, one = table(sys.argv[1]), table(sys.argv[2])
if merged != one:
    print("slurm check: the merged table differs from the one-process run", file=sys.stderr)
    sys.exit(1)
print(f"slurm check passed: {len(merged)} rows, merged from the job array, equal to one process")
PY
