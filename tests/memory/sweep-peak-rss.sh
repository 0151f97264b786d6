#!/bin/bash
# The memory of a real 10^6-point sweep (tests/memory/million-point-sweep.yaml): runs it with
# --jobs 2 for about S seconds (the summary line gives the time it ran), stops it with SIGINT,
# resumes it as long and stops it again, printing for each phase the exit status, the sweep
# process's largest VmRSS (sampled every second), the peak RSS of /usr/bin/time -v (the sweep and
# its children) and the summary line; then the runs by status.
# Usage: tests/memory/sweep-peak-rss.sh BUILD_DIR [S=60] [DB=/tmp/million-point-sweep.db]
set -euo pipefail
set -m  # background jobs keep SIGINT (a non-interactive shell would ignore it in them)
build=$(cd "$1" && pwd)
seconds=${2:-60}
db=${3:-/tmp/million-point-sweep.db}
here=$(cd "$(dirname "$0")" && pwd)
experiment="$here/million-point-sweep.yaml"
rm -f "$db" "$db-wal" "$db-shm"
log=$(mktemp)
for phase in run resume; do
  /usr/bin/time -v "$build/stairlab" sweep "$experiment" --db "$db" --jobs 2 >/dev/null 2>"$log" &
  timer=$!
  sleep 1
  sweep=$(pgrep -P "$timer" -x stairlab)
  largest=0
  for ((t = 1; t < seconds; ++t)); do
    rss=$(awk '/^VmRSS/ {print $2}' "/proc/$sweep/status" 2>/dev/null || echo 0)
    ((rss > largest)) && largest=$rss
    sleep 1
  done
  kill -INT "$sweep"
  status=0
  wait "$timer" || status=$?
  peak=$(awk -F': ' '/Maximum resident set size/ {print $2}' "$log")
  summary=$(grep -E '^million-point-sweep: ' "$log" | tail -1)
  echo "$phase: exit $status; sweep VmRSS at most ${largest} kB; peak RSS (time -v) ${peak} kB"
  echo "  $summary"
done
"$build/stairlab" query "$db" "SELECT status, count(*) AS runs FROM runs GROUP BY status"
rm -f "$log"
