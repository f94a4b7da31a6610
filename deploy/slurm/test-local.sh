#!/usr/bin/env bash
# A real one-node Slurm cluster on this machine, for the deploy files:
# writes a slurm.conf for localhost, starts munged, slurmctld and slurmd
# (its own key, socket, ports and spool under a temporary directory),
# submits deploy/slurm's job arrays and their dependent merge/assemble jobs
# through submit.sh (a still as 1, 2 and 4 shards, an animation as one
# frame per task), waits, checks the results are byte-identical to local
# renders, prints the wall times, and stops the daemons it started (trap).
#
#   deploy/slurm/test-local.sh [TEXL_BINARY]     (default target/ci/texl)
#
# Installs nothing: needs Debian's slurm-wlm and munge (`apt-get install -y
# slurm-wlm munge`), and root (slurmd runs jobs as their user). .ci/run
# installs them and runs it. TEXL_SLURM_SIZE / TEXL_SLURM_SPP set the still.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
repo=$(cd "$here/../.." && pwd)
texl=$(realpath "${1:-$repo/target/ci/texl}")
size=${TEXL_SLURM_SIZE:-256x192}
spp=${TEXL_SLURM_SPP:-16}
for tool in munged mungekey slurmctld slurmd sbatch squeue scontrol sinfo; do
    command -v "$tool" > /dev/null || {
        echo "test-local.sh: $tool not found: apt-get install -y slurm-wlm munge" >&2
        exit 2
    }
done
[ -x "$texl" ] || { echo "test-local.sh: no texl binary at $texl" >&2; exit 2; }
[ "$(id -u)" -eq 0 ] || { echo "test-local.sh: run it as root" >&2; exit 2; }

work=$(mktemp -d /tmp/texl-slurm.XXXXXX)
chmod 755 "$work"
daemons=()
cleanup() {
    local status=$?
    for pid in "${daemons[@]}"; do
        kill "$pid" 2> /dev/null || true
    done
    for pid in "${daemons[@]}"; do
        wait "$pid" 2> /dev/null || true
    done
    if [ "$status" -ne 0 ]; then
        echo "test-local.sh: failed; daemon and job logs:" >&2
        tail -n 20 "$work"/*.out "$work"/run/*.log 2> /dev/null >&2 || true
    fi
    rm -rf "$work"
    exit "$status"
}
trap cleanup EXIT

# munge: a fresh key and a socket of our own.
mkdir -p "$work/munge" "$work/spool" "$work/state" "$work/run"
chmod 700 "$work/munge"
mungekey --create --keyfile="$work/munge/munge.key" --force
socket=$work/munge/munge.socket
munged --foreground --force --socket="$socket" --key-file="$work/munge/munge.key" \
    --pid-file="$work/munge/munged.pid" --log-file="$work/munge/munged.log" \
    --seed-file="$work/munge/munged.seed" > "$work/munged.out" 2>&1 &
daemons+=($!)

node=$(hostname -s)
cpus=$(nproc)
export SLURM_CONF=$work/slurm.conf
cat > "$SLURM_CONF" << EOF
ClusterName=texl-test
SlurmctldHost=$node(127.0.0.1)
SlurmctldPort=16817
SlurmdPort=16818
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$socket
StateSaveLocation=$work/state
SlurmdSpoolDir=$work/spool
SlurmctldPidFile=$work/slurmctld.pid
SlurmdPidFile=$work/slurmd.pid
SlurmctldLogFile=$work/slurmctld.log
SlurmdLogFile=$work/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
SwitchType=switch/none
SchedulerType=sched/backfill
SchedulerParameters=sched_interval=1,sched_min_interval=100000
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
MinJobAge=600
NodeName=$node NodeAddr=127.0.0.1 CPUs=$cpus State=UNKNOWN
PartitionName=texl Nodes=ALL Default=YES MaxTime=INFINITE State=UP
EOF
for _ in $(seq 50); do [ -S "$socket" ] && break; sleep 0.1; done
slurmctld -D -f "$SLURM_CONF" > "$work/slurmctld.out" 2>&1 &
daemons+=($!)
slurmd -D -f "$SLURM_CONF" > "$work/slurmd.out" 2>&1 &
daemons+=($!)
for _ in $(seq 150); do
    state=$(sinfo -h -N -o %T 2> /dev/null || true)
    [ "$state" = idle ] && break
    sleep 0.2
done
[ "$state" = idle ] || { echo "test-local.sh: the node is '$state', not idle" >&2; exit 1; }

now() { date +%s.%N; }
elapsed() { echo "$2 - $1" | bc; }
# Waits for the jobs to leave the queue; fails if one did not complete.
wait_for() {
    while [ -n "$(squeue -h -j "$1,$2" -o %i 2> /dev/null)" ]; do sleep 0.1; done
    for job in "$1" "$2"; do
        states=$(scontrol show job "$job" | grep -o 'JobState=[A-Z_]*' | sort -u)
        [ "$states" = JobState=COMPLETED ] || {
            echo "test-local.sh: job $job ended $states" >&2
            exit 1
        }
    done
}

cd "$work/run"
scene=$repo/examples/marble_sphere.toml
args=(--scene "$scene" --size "$size" --spp "$spp")
start=$(now)
"$texl" render "${args[@]}" --threads "$cpus" -o "$work/local.png" 2> "$work/local.log"
local_time=$(elapsed "$start" "$(now)")
start=$(now)
"$texl" render "${args[@]}" --threads 1 -o "$work/local1.png" 2> "$work/local1.log"
local1_time=$(elapsed "$start" "$(now)")
echo "local render $size at $spp spp: $local_time s on $cpus threads, $local1_time s on 1 thread"
for shards in 1 2 4; do
    start=$(now)
    read -r array merge < <(TEXL=$texl "$here/submit.sh" still "$shards" \
        "$work/shards_$shards" "$work/slurm_$shards.png" "${args[@]}")
    wait_for "$array" "$merge"
    wall=$(elapsed "$start" "$(now)")
    cmp "$work/local.png" "$work/slurm_$shards.png"
    summary=$(grep 'shards,' "texl-merge-$merge.log")
    echo "slurm, $shards array tasks of 1 CPU + merge: $wall s wall; ${summary#*; }"
done

flame=$repo/examples/flame.texl
animation=(--size 64x96 --spp 4)
frames=6
"$texl" animate "$flame" "${animation[@]}" --fps 8 --frames "$frames" -o "$work/local.gif" 2> /dev/null
start=$(now)
read -r array assemble < <(TEXL=$texl "$here/submit.sh" animation "$frames" \
    "$work/frames" "$work/slurm.gif" 8 "$flame" "${animation[@]}")
wait_for "$array" "$assemble"
wall=$(elapsed "$start" "$(now)")
cmp "$work/local.gif" "$work/slurm.gif"
echo "slurm, animation of $frames frames as $frames array tasks + assemble: $wall s wall"
echo "test-local.sh: every Slurm result is byte-identical to the local render"
