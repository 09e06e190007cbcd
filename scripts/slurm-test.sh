#!/usr/bin/env bash
# A real test of the Slurm job array of docs/commands.md, on a one-node cluster that
# lives for the length of this script:
#   1. install Debian's slurm-wlm and munge (skips, exit 0, only if they
#      cannot be installed);
#   2. start munged, slurmctld and slurmd with every file (config, state,
#      spool, logs, pid files, munge socket) in a temporary directory and
#      Slurm on non-default ports;
#   3. submit a small sharded sweep as `sbatch --array=0-(N-1)` and a merge
#      job with `--dependency=afterok:<array job>`, wait (with a timeout);
#   4. check the merged sweep.csv equals an unsharded run byte for byte.
# The daemons it started are stopped by their pid files on every exit.
#
# Usage: scripts/slurm-test.sh   (as root; FLAPOPT=path/to/flapopt to pick
# the binary, KEEP=1 to keep the temporary directory, TIMEOUT=seconds)
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
FLAPOPT=${FLAPOPT:-$ROOT/target/release/flapopt}
TIMEOUT=${TIMEOUT:-600}
SHARDS=3
started=$(date +%s)

say() { echo "slurm-test: $*"; }

if [ ! -x "$FLAPOPT" ]; then
    cargo build --release
fi

# 1. Packages.
if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
    if [ "$(id -u)" != 0 ] || ! command -v apt-get >/dev/null; then
        say "SKIP: slurm-wlm and munge are not installed and cannot be installed here (needs root and apt-get)"
        exit 0
    fi
    say "installing slurm-wlm and munge"
    if ! { apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq slurm-wlm munge >/dev/null; }; then
        say "SKIP: apt-get could not install slurm-wlm and munge"
        exit 0
    fi
fi
if [ "$(id -u)" != 0 ]; then
    say "SKIP: starting slurmd needs root"
    exit 0
fi

# 2. The cluster, all in one temporary directory (world-traversable so that
# munged, running as the munge user, can reach its socket directory).
WORK=$(mktemp -d /tmp/flapopt-slurm.XXXXXX)
chmod 755 "$WORK"
mkdir -p "$WORK"/{munge,state,spool,log,run,jobs}
chown munge:munge "$WORK/munge"
chmod 755 "$WORK/munge"

stop_pidfile() {
    local file=$1 pid
    [ -s "$file" ] || return 0
    pid=$(cat "$file")
    if kill "$pid" 2>/dev/null; then
        for _ in $(seq 50); do
            kill -0 "$pid" 2>/dev/null || return 0
            sleep 0.1
        done
        kill -9 "$pid" 2>/dev/null || true
    fi
}

cleanup() {
    local rc=$?
    stop_pidfile "$WORK/run/slurmd.pid"
    stop_pidfile "$WORK/run/slurmctld.pid"
    stop_pidfile "$WORK/munge/munged.pid"
    if [ "$rc" != 0 ]; then
        say "FAILED (exit $rc); logs:"
        tail -n 20 "$WORK"/log/*.log "$WORK"/jobs/*.err 2>/dev/null || true
    fi
    if [ "${KEEP:-0}" = 1 ]; then
        say "kept $WORK"
    else
        rm -rf "$WORK"
    fi
    exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

# munge: the package's key in /etc/munge (owned by munge, mode 400).
if [ ! -s /etc/munge/munge.key ]; then
    mungekey --create --keyfile=/etc/munge/munge.key
fi
chown munge:munge /etc/munge/munge.key
chmod 400 /etc/munge/munge.key
SOCKET=$WORK/munge/munge.socket
runuser -u munge -- munged --socket="$SOCKET" \
    --pid-file="$WORK/munge/munged.pid" --log-file="$WORK/munge/munged.log" \
    --seed-file="$WORK/munge/munged.seed"
for _ in $(seq 50); do [ -S "$SOCKET" ] && break; sleep 0.1; done
[ -S "$SOCKET" ] || { say "munged did not start"; cat "$WORK/munge/munged.log"; exit 1; }

HOST=$(hostname -s)
CPUS=$(nproc)
MEM=$(awk '/MemTotal/ {print int($2 / 1024 * 0.9)}' /proc/meminfo)
# Ports away from Slurm's defaults (6817/6818), picked per run.
PORT=$((20000 + $$ % 20000))
export SLURM_CONF=$WORK/slurm.conf
cat >"$SLURM_CONF" <<EOF
ClusterName=flapopt-test
SlurmctldHost=$HOST
SlurmctldPort=$PORT
SlurmdPort=$((PORT + 1))
SlurmUser=root
AuthType=auth/munge
AuthInfo=socket=$SOCKET
CredType=cred/munge
StateSaveLocation=$WORK/state
SlurmdSpoolDir=$WORK/spool/%n
SlurmctldPidFile=$WORK/run/slurmctld.pid
SlurmdPidFile=$WORK/run/slurmd.pid
SlurmctldLogFile=$WORK/log/slurmctld.log
SlurmdLogFile=$WORK/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
MpiDefault=none
MailProg=/bin/true
ReturnToService=2
SlurmctldTimeout=30
SlurmdTimeout=30
NodeName=$HOST CPUs=$CPUS RealMemory=$MEM State=UNKNOWN
PartitionName=test Nodes=$HOST Default=YES MaxTime=INFINITE State=UP
EOF
slurmctld -f "$SLURM_CONF"
slurmd -f "$SLURM_CONF"
for _ in $(seq 100); do
    state=$(sinfo -h -N -o %t 2>/dev/null || true)
    [ "$state" = idle ] && break
    sleep 0.2
done
[ "$state" = idle ] || { say "node not idle (state '$state')"; exit 1; }
say "one-node cluster up on $HOST (ports $PORT, $((PORT + 1)))"

# 3. The job array (as in docs/commands.md) and the dependent merge.
SWEEP_ARGS=(--x k_alpha_nm_per_rad=3e-4..1e-3:3:log --y amplitude_deg=50..60:2
    --set numerics.strips=10 --set numerics.steps_per_cycle=100)
OUT=$WORK/jobs
cat >"$OUT/shards.sbatch" <<EOF
#!/bin/bash
#SBATCH --job-name=flapopt-sweep
#SBATCH --array=0-$((SHARDS - 1))
#SBATCH --cpus-per-task=1
#SBATCH --output=$OUT/shard-%a.out
#SBATCH --error=$OUT/shard-%a.err
exec "$FLAPOPT" sweep ${SWEEP_ARGS[*]} --threads 1 \\
    --shard "\$SLURM_ARRAY_TASK_ID/$SHARDS" --out "$OUT/shard-\$SLURM_ARRAY_TASK_ID"
EOF
array=$(sbatch --parsable "$OUT/shards.sbatch")
merge=$(sbatch --parsable --dependency="afterok:$array" --job-name=flapopt-merge \
    --output="$OUT/merge.out" --error="$OUT/merge.err" \
    --wrap="\"$FLAPOPT\" merge $(for i in $(seq 0 $((SHARDS - 1))); do printf '%s ' "$OUT/shard-$i"; done) --out \"$OUT/merged\"")
say "submitted array job $array ($SHARDS shards) and merge job $merge (afterok:$array)"
deadline=$(($(date +%s) + TIMEOUT))
while squeue -h -j "$array,$merge" 2>/dev/null | grep -q .; do
    if [ "$(date +%s)" -gt "$deadline" ]; then
        say "timeout after ${TIMEOUT}s; queue:"
        squeue
        scancel "$array" "$merge" || true
        exit 1
    fi
    if squeue -h -j "$merge" -o %r 2>/dev/null | grep -q DependencyNeverSatisfied; then
        say "a shard job failed, so the merge can never run:"
        cat "$OUT"/shard-*.err || true
        scancel "$merge" || true
        exit 1
    fi
    sleep 1
done
[ -s "$OUT/merged/sweep.csv" ] || { say "the merge job wrote no sweep.csv"; cat "$OUT/merge.err" || true; exit 1; }

# 4. Against an unsharded run.
"$FLAPOPT" sweep "${SWEEP_ARGS[@]}" --out "$OUT/whole" >/dev/null
cmp "$OUT/merged/sweep.csv" "$OUT/whole/sweep.csv"
# sweep.json equal apart from the whole run's thread count (a merge of
# shards run on different nodes records none).
python3 - "$OUT/merged/sweep.json" "$OUT/whole/sweep.json" <<'PY'
import json, sys
merged, whole = (json.load(open(p)) for p in sys.argv[1:])
assert "threads" not in merged and isinstance(whole.pop("threads"), int), "threads"
sys.exit(0 if merged == whole else "merged sweep.json differs from the unsharded one")
PY
rows=$(($(wc -l <"$OUT/merged/sweep.csv") - 1))
[ "$rows" = 6 ] || { say "expected 6 rows, got $rows"; exit 1; }
say "PASS: $SHARDS-shard job array + dependent merge equal the unsharded sweep ($rows rows, byte for byte) in $(($(date +%s) - started)) s"
