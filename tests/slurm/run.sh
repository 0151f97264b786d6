#!/usr/bin/env bash
# The Slurm test of `stairlab slurm`, `sweep --shard` and `merge` on a real Slurm: starts a
# single-node cluster on localhost (munged, slurmctld, slurmd as root; no cgroups, no slurmdbd;
# every state folder, log and the munge socket under one temporary folder; free ports of its
# own), runs a small sweep as a 4-task job array plus its merge job, runs the same sweep locally,
# and checks that the merged database holds the same runs with bit-identical metrics (per config
# hash), one experiment row, and that merging the shards again changes nothing; then that an
# array with a cancelled task is reported by --wait and completed by the same command again. It stops
# only the daemons it started, by their recorded PIDs.
#
#   tests/slurm/run.sh            (as root; from anywhere; uses build/stairlab)
#   STAIRLAB=path/to/stairlab KEEP=1 tests/slurm/run.sh   (KEEP=1: leave the folder for a look)
# Installs slurmctld slurmd slurm-client munge (Debian) when absent. About 30 s on 2 cores.
set -euo pipefail

ROOT=$(cd "$(dirname "$0")/../.." && pwd)
STAIRLAB=${STAIRLAB:-$ROOT/build/stairlab}
EXPERIMENT=$ROOT/experiments/ci-sanity.yaml
# 8 short runs (2 s simulated each: the stand and the first steps): 2 rises x 2 kp x 2 ki.
WORDS=(scene.step_height_m=0.12,0.185 stabilizer.dcm.kp=4,5 stabilizer.dcm.ki=10,20 simulation.duration_s=2)
RUNS=8
TASKS=4

say() { echo "[tests/slurm $(date +%T)] $*" >&2; }
fail() { say "FAIL: $*"; exit 1; }

[ "$(id -u)" = 0 ] || fail "needs root (the daemons run as root, like the CI machine)"
[ -x "$STAIRLAB" ] || fail "$STAIRLAB: not built (run make build or tools/build.sh)"

packages=(slurmctld slurmd slurm-client munge)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  say "installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null ||
    { apt-get update -qq && apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null; }
fi

BASE=$(mktemp -d /tmp/stairlab-slurm-test.XXXXXX)
chmod 755 "$BASE"  # munged wants every folder above its socket searchable
CONF=$BASE/etc/slurm.conf
SOCK=$BASE/run/munge.sock
export SLURM_CONF=$CONF
mkdir -p "$BASE/etc" "$BASE/state" "$BASE/spool" "$BASE/log" "$BASE/run" "$BASE/munge" "$BASE/work"
chmod 700 "$BASE/munge"

# A daemon's PID as recorded at its start, if that process is still ours (alive, not a zombie,
# its command line names $BASE): a PID reused by another process is never signalled.
our_pid() {
  local pid state
  pid=$(cat "$BASE/run/$1.pid.recorded" 2>/dev/null) || return 1
  state=$(awk '{print $3}' "/proc/$pid/stat" 2>/dev/null) || return 1
  [ -n "$state" ] && [ "$state" != Z ] || return 1
  tr '\0' ' ' <"/proc/$pid/cmdline" 2>/dev/null | grep -qF -- "$BASE" || return 1
  echo "$pid"
}

stop_daemon() {
  local pid i
  pid=$(our_pid "$1") || return 0
  kill -TERM "$pid" 2>/dev/null || true
  for ((i = 0; i < 100; i++)); do our_pid "$1" >/dev/null || return 0; sleep 0.1; done
  pid=$(our_pid "$1") && { say "$1 ($pid) ignored SIGTERM for 10 s: SIGKILL"; kill -KILL "$pid" 2>/dev/null || true; }
}

status=1
cleanup() {
  local i
  if our_pid slurmctld >/dev/null; then
    scancel --quiet --user=root 2>/dev/null || true
    for ((i = 0; i < 100; i++)); do [ -z "$(squeue --noheader -o %i 2>/dev/null)" ] && break; sleep 0.1; done
  fi
  stop_daemon slurmd
  stop_daemon slurmctld
  stop_daemon munged
  if [ "$status" != 0 ]; then
    for f in "$BASE"/log/slurmctld.log "$BASE"/log/slurmd.log "$BASE"/work/out.slurm/logs/*; do
      [ -f "$f" ] && { echo "--- $f" >&2; tail -n 15 "$f" >&2; }
    done
  fi
  if [ "${KEEP:-0}" = 1 ] || [ "$status" != 0 ]; then say "left $BASE"; else rm -rf "$BASE"; fi
}
trap cleanup EXIT

port_free() { ! ss -Htln "sport = :$1" 2>/dev/null | grep -q .; }
pick_port() { # first free TCP port from $1 upwards
  local p=$1
  while ! port_free "$p"; do p=$((p + 1)); done
  echo "$p"
}
CTLD_PORT=$(pick_port $((20000 + $$ % 20000)))
SLURMD_PORT=$(pick_port $((CTLD_PORT + 1)))

mungekey --create --keyfile="$BASE/munge/munge.key"
chmod 400 "$BASE/munge/munge.key"
cat >"$CONF" <<CONF
ClusterName=stairlabtest
SlurmctldHost=localhost
SlurmctldPort=$CTLD_PORT
SlurmdPort=$SLURMD_PORT
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$SOCK
StateSaveLocation=$BASE/state
SlurmdSpoolDir=$BASE/spool
SlurmctldPidFile=$BASE/run/slurmctld.pid
SlurmdPidFile=$BASE/run/slurmd.pid
SlurmctldLogFile=$BASE/log/slurmctld.log
SlurmdLogFile=$BASE/log/slurmd.log
MailProg=/bin/true
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/filetxt
JobCompLoc=$BASE/log/jobcomp.txt
MpiDefault=none
SchedulerType=sched/backfill
SchedulerParameters=batch_sched_delay=0,sched_min_interval=0,bf_interval=1
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
NodeName=localhost CPUs=$(nproc) RealMemory=1000 State=UNKNOWN
PartitionName=test Nodes=ALL Default=YES MaxTime=INFINITE State=UP
CONF

wait_file() { local i; for ((i = 0; i < $2 * 10; i++)); do [ -s "$1" ] && return 0; sleep 0.1; done; return 1; }
start_daemon() { # name pidfile command...
  local name=$1 pidfile=$2
  shift 2
  "$@"
  wait_file "$pidfile" 15 || fail "$name did not start (see $BASE/log)"
  cp "$pidfile" "$BASE/run/$name.pid.recorded"
}
start_daemon munged "$BASE/run/munged.pid" munged --key-file="$BASE/munge/munge.key" --socket="$SOCK" \
  --pid-file="$BASE/run/munged.pid" --log-file="$BASE/log/munged.log" --seed-file="$BASE/munge/seed"
start_daemon slurmctld "$BASE/run/slurmctld.pid" slurmctld -f "$CONF"
start_daemon slurmd "$BASE/run/slurmd.pid" slurmd -f "$CONF" -N localhost
for ((i = 0; i < 300; i++)); do [ "$(sinfo --noheader -n localhost -o %T 2>/dev/null)" = idle ] && break; sleep 0.1; done
[ "$(sinfo --noheader -n localhost -o %T)" = idle ] || fail "node not idle: $(sinfo --noheader -n localhost -o %T)"
say "cluster up in $BASE (ports $CTLD_PORT, $SLURMD_PORT)"

WORK=$BASE/work
t0=$(date +%s.%N)
"$STAIRLAB" slurm "$EXPERIMENT" "${WORDS[@]}" --db "$WORK/out.db" --tasks $TASKS --max-parallel 2 --cpus-per-task 1 \
  --time 10 --submit --wait --poll 0.2 || fail "stairlab slurm --submit --wait exited $?"
say "array and merge done in $(awk -v a="$t0" -v b="$(date +%s.%N)" 'BEGIN{printf "%.1f", b-a}') s"
nice -n 10 "$STAIRLAB" sweep "$EXPERIMENT" "${WORDS[@]}" --db "$WORK/local.db" --jobs 1 2>/dev/null ||
  fail "the local sweep failed"

q() { sqlite3 -batch -noheader "$@"; }
# Every metric but the wall-time ones (their doc in `stairlab outputs` says "wall time").
wall_time=$("$STAIRLAB" outputs | awk '/wall time/ {printf "%s'\''%s'\''", (n++ ? ", " : ""), $1}')
metrics_sql="SELECT r.config_hash, m.name, quote(m.value_real), quote(m.value_text) FROM runs r
  JOIN metrics m ON m.run_id = r.id WHERE r.status = 'done' AND m.name NOT IN ($wall_time) ORDER BY 1, 2"
[ "$(q "$WORK/out.db" "SELECT COUNT(*) FROM runs WHERE status = 'done'")" = $RUNS ] || fail "merged: not $RUNS done runs"
[ "$(q "$WORK/out.db" "SELECT COUNT(*) FROM experiments")" = 1 ] || fail "merged: experiment rows duplicated"
for ((i = 0; i < TASKS; i++)); do
  n=$(q "$WORK/out.slurm/shards/shard-$i.db" "SELECT COUNT(*) FROM runs WHERE status = 'done'")
  [ "$n" = $((RUNS / TASKS)) ] || fail "shard $i holds $n done runs, expected $((RUNS / TASKS))"
done
diff <(q "$WORK/local.db" "$metrics_sql") <(q "$WORK/out.db" "$metrics_sql") >&2 ||
  fail "the merged database's metrics differ from the local sweep's"
[ "$(q "$WORK/out.db" "$metrics_sql" | wc -l)" -gt $((RUNS * 10)) ] || fail "too few metric rows compared"
diff <(q "$WORK/local.db" "SELECT config_hash, seed, config_json FROM runs ORDER BY 1") \
  <(q "$WORK/out.db" "SELECT config_hash, seed, config_json FROM runs ORDER BY 1") >&2 ||
  fail "the merged runs' configs differ from the local sweep's"
dump() { q "$1" "SELECT * FROM experiments; SELECT * FROM runs ORDER BY id; SELECT * FROM parameters ORDER BY 1, 2;
  SELECT * FROM metrics ORDER BY 1, 2; SELECT * FROM result_columns ORDER BY 1; SELECT * FROM results ORDER BY 1"; }
before=$(dump "$WORK/out.db" | sha256sum)
"$STAIRLAB" merge "$WORK/out.db" "$WORK"/out.slurm/shards/shard-*.db 2>/dev/null || fail "merging again exited $?"
[ "$(dump "$WORK/out.db" | sha256sum)" = "$before" ] || fail "merging the shards again changed the database"
[ "$(ls "$WORK"/out.slurm/logs/task-*.out | wc -l)" = $TASKS ] || fail "expected $TASKS task logs"

# A partly failed array: task 3 is cancelled while it waits; --wait reports the missing runs
# (exit 1), and the same command again runs only what is missing.
"$STAIRLAB" slurm "$EXPERIMENT" "${WORDS[@]}" --db "$WORK/resume.db" --tasks $TASKS --max-parallel 1 --submit --wait \
  --poll 0.2 2>"$WORK/resume-1.err" &
waiter=$!
wait_file "$WORK/resume.slurm/jobs.txt" 30 || fail "no jobs.txt"
array=$(awk '/^array/ {print $2}' "$WORK/resume.slurm/jobs.txt")
scancel "${array}_3"
first=0
wait "$waiter" || first=$?
[ "$first" = 1 ] || { cat "$WORK/resume-1.err" >&2; fail "--wait with a cancelled task exited $first, expected 1"; }
grep -q "$((RUNS - RUNS / TASKS)) of $RUNS runs done, 0 failed, 0 interrupted, $((RUNS / TASKS)) missing" "$WORK/resume-1.err" ||
  { cat "$WORK/resume-1.err" >&2; fail "--wait did not report the cancelled task's runs as missing"; }
"$STAIRLAB" slurm "$EXPERIMENT" "${WORDS[@]}" --db "$WORK/resume.db" --tasks $TASKS --submit --wait --poll 0.2 2>/dev/null ||
  fail "the resumed array exited $?"
array=$(awk '/^array/ {print $2}' "$WORK/resume.slurm/jobs.txt")
now=$(cat "$WORK"/resume.slurm/logs/task-"${array}"_*.out | sed -n 's/.* done (\([0-9]*\) now.*/\1/p' | awk '{n += $1} END {print n + 0}')
[ "$now" = $((RUNS / TASKS)) ] || fail "the resumed array ran $now runs, expected only the $((RUNS / TASKS)) missing ones"
diff <(q "$WORK/local.db" "$metrics_sql") <(q "$WORK/resume.db" "$metrics_sql") >&2 ||
  fail "the resumed array's metrics differ from the local sweep's"

# Without --submit: the scripts only; submit.sh submits them as a user would.
script=$("$STAIRLAB" slurm "$EXPERIMENT" "${WORDS[@]}" --db "$WORK/manual.db" --tasks 2 2>/dev/null)
[ "$script" = "$WORK/manual.slurm/submit.sh" ] || fail "stairlab slurm printed '$script', expected the submit script"
"$script" >/dev/null
for ((i = 0; i < 600; i++)); do [ -z "$(squeue --noheader -o %i)" ] && break; sleep 0.2; done
[ "$(q "$WORK/manual.db" "SELECT COUNT(*) FROM runs WHERE status = 'done'")" = $RUNS ] || fail "submit.sh: not $RUNS done runs"
status=0
say "OK: $RUNS runs as a $TASKS-task array on Slurm $(sinfo -V | cut -d' ' -f2) equal the local sweep's, per config hash"
