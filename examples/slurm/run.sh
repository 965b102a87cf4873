#!/usr/bin/env bash
# `oprc batch --shard` on a real Slurm: starts a single-node Slurm on this machine (munged,
# slurmctld and slurmd, all in a temporary folder and on their own ports), runs a batch as a
# job array of N shards (batch-array.sbatch), merges the shards and checks that they hold the
# same lines as the batch run in one piece, apart from wall_ms. Stops the daemons it started.
#
# usage: examples/slurm/run.sh [--shards N] [--policy P] [--drones D] [--seeds A..B] [MAPS]
#   defaults: 4 shards, online, 3 drones, seeds 0..2, environments/oprc_env/nominal
#   OPRC=path/to/oprc uses that binary (default: cargo build --release, target/release/oprc)
#   KEEP=1 keeps the temporary folder (configuration, logs, result lines)
#
# Needs Debian's slurmctld, slurmd, slurm-client and munge; run as root (say in a container),
# it installs them with apt-get when they are missing. Exit 0 when the merge matches.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)

shards=4 policy=online drones=3 seeds=0..2 maps=$root/environments/oprc_env/nominal
while [ $# -gt 0 ]; do
  case $1 in
    --shards) shards=$2; shift 2 ;;
    --policy) policy=$2; shift 2 ;;
    --drones) drones=$2; shift 2 ;;
    --seeds) seeds=$2; shift 2 ;;
    -h | --help) sed -n '2,14p' "$0"; exit 0 ;;
    -*) echo "run.sh: unknown option $1 (see --help)" >&2; exit 2 ;;
    *) maps=$(cd "$(dirname "$1")" && pwd)/$(basename "$1"); shift ;;
  esac
done
case $shards in '' | *[!0-9]* | 0) echo "run.sh: --shards wants a positive integer" >&2; exit 2 ;; esac

say() { echo "== $*"; }

if [ -z "${OPRC:-}" ]; then
  (cd "$root" && cargo build --release --quiet)
  OPRC=$root/target/release/oprc
fi
OPRC=$(cd "$(dirname "$OPRC")" && pwd)/$(basename "$OPRC")
export OPRC

missing=()
for tool in munged slurmctld slurmd sbatch; do
  command -v "$tool" >/dev/null 2>&1 || missing+=("$tool")
done
if [ ${#missing[@]} -gt 0 ]; then
  if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
    say "installing slurm-wlm and munge (missing: ${missing[*]})"
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends \
      slurmctld slurmd slurm-client munge >/dev/null
  else
    echo "run.sh: ${missing[*]} not found; install them: apt-get install slurmctld slurmd slurm-client munge" >&2
    exit 1
  fi
fi

work=$(mktemp -d /tmp/oprc-slurm.XXXXXX)
# munged wants every folder above its socket open to all (execute permission).
chmod 755 "$work"
stop() {
  # Only the daemons this script started, by the pids they wrote (read before they exit and
  # remove their files).
  pids=()
  for daemon in slurmd slurmctld munged; do
    pid=$(cat "$work/$daemon.pid" 2>/dev/null || true)
    [ -n "$pid" ] && pids+=("$pid") && kill "$pid" 2>/dev/null || true
  done
  for pid in "${pids[@]}"; do
    for _ in $(seq 50); do
      kill -0 "$pid" 2>/dev/null || break
      sleep 0.1
    done
  done
  if [ "${KEEP:-0}" = 1 ]; then echo "kept $work"; else rm -rf "$work"; fi
}
trap stop EXIT

fail() {
  echo "run.sh: $*" >&2
  for log in "$work"/*.log; do
    [ -f "$log" ] && { echo "--- $log" >&2; tail -n 20 "$log" >&2; }
  done
  exit 1
}

say "munge (authentication between the Slurm daemons and clients)"
head -c 1024 /dev/urandom >"$work/munge.key"
chmod 600 "$work/munge.key"
munged --key-file="$work/munge.key" --socket="$work/munge.socket" \
  --pid-file="$work/munged.pid" --log-file="$work/munged.log" --seed-file="$work/munged.seed" ||
  fail "munged did not start"

# This host's name and cores, as slurmd itself sees them (its first line, e.g.
# "NodeName=vm CPUs=2 Boards=1 SocketsPerBoard=1 CoresPerSocket=2 ThreadsPerCore=1 RealMemory=24105").
node=$(slurmd -C | head -n 1)
host=$(hostname -s)
case $node in "NodeName=$host "*) ;; *) fail "slurmd -C names another host: $node" ;; esac
# Ports of our own, so that a Slurm already on this machine is not disturbed.
port=$((20000 + $$ % 20000))
user=$(id -un)
mkdir -p "$work/state" "$work/spool"
cat >"$work/slurm.conf" <<CONF
ClusterName=oprc-local
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$port
SlurmdPort=$((port + 1))
SlurmUser=$user
SlurmdUser=$user
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$work/munge.socket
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
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
MpiDefault=none
MailProg=/bin/true
ReturnToService=2
$node NodeAddr=127.0.0.1 State=UNKNOWN
PartitionName=local Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF=$work/slurm.conf

say "slurmctld and slurmd on $host (ports $port and $((port + 1)))"
slurmctld -f "$SLURM_CONF" || fail "slurmctld did not start"
slurmd -f "$SLURM_CONF" || fail "slurmd did not start"
for _ in $(seq 100); do
  state=$(sinfo -h -n "$host" -o %T 2>/dev/null || true)
  [ "$state" = idle ] && break
  sleep 0.2
done
[ "$state" = idle ] || fail "the node did not come up (state '${state:-none}')"
sinfo

settings="--policy $policy --drones $drones --seeds $seeds"
say "job array: oprc batch $maps $settings --shard I/$shards, I = 1..$shards"
start=$(date +%s%3N)
job=$(OPRC_MAPS=$maps OPRC_POLICY=$policy OPRC_DRONES=$drones OPRC_SEEDS=$seeds OPRC_OUT=$work \
  sbatch --parsable --array=1-"$shards" --output="$work/shard-%a.log" "$here/batch-array.sbatch") ||
  fail "sbatch refused the job array"
echo "submitted job array $job"
# `sbatch --wait` polls at growing intervals (tens of seconds); ask squeue twice a second.
while [ -n "$(squeue -h -j "$job" -o %i 2>/dev/null)" ]; do sleep 0.5; done
end=$(date +%s%3N)
# Finished jobs stay known to slurmctld for MinJobAge (300 s), long enough to read their ends.
scontrol -o show job "$job" | awk '{
    for (i = 1; i <= NF; i++) { split($i, kv, "="); f[kv[1]] = kv[2] }
    printf "task %s (job %s): %s, exit %s, run time %s\n", f["ArrayTaskId"], f["JobId"], f["JobState"], f["ExitCode"], f["RunTime"]
  }' | sort -k2n
if scontrol -o show job "$job" | grep -v 'JobState=COMPLETED' | grep -q .; then
  fail "a task of the job array did not complete"
fi
for i in $(seq "$shards"); do
  echo "shard $i/$shards: $(wc -l <"$work/part-$i.jsonl") lines; $(tail -n 1 "$work/shard-$i.log")"
done
echo "job array done in $(((end - start) / 1000)).$(printf %03d $(((end - start) % 1000))) s"

say "the same batch in one piece"
"$OPRC" batch "$maps" --policy "$policy" --drones "$drones" --seeds "$seeds" --out "$work/whole.jsonl"

say "merge and compare"
cat "$work"/part-*.jsonl >"$work/merged.jsonl"
# Lines come in completion order and wall_ms is a measurement: compare sorted, without it.
without_wall() { sed -E 's/"wall_ms":[^,}]*,?//' "$1" | sort; }
lines=$(wc -l <"$work/whole.jsonl")
if ! diff <(without_wall "$work/whole.jsonl") <(without_wall "$work/merged.jsonl") >"$work/diff.txt"; then
  head -n 20 "$work/diff.txt" >&2
  fail "the merged shards differ from the batch run in one piece (diff above)"
fi
[ "$lines" -gt 0 ] || fail "the batch wrote no line"
echo "merged $shards shards: $(wc -l <"$work/merged.jsonl") lines, equal to the $lines lines of the unsharded batch apart from wall_ms"
"$OPRC" summarize "$work/merged.jsonl"
