#!/usr/bin/env bash
# Builds the libFuzzer targets of fuzz/ (fuzz/configure.sh) and runs each for FUZZ_SECONDS
# (default 20) from its seed corpus (fuzz/make_corpus.py: experiments/, assets/, the tests), first
# replaying the inputs of fuzz/regressions/<target>/ (crashes found before). Any crash, leak,
# sanitizer report, broken contract, timeout (FUZZ_TIMEOUT s per input, default 10) or out-of-memory
# fails: the input is left in BUILD/fuzz-artifacts/ and the script exits 1. FUZZ_JOBS targets
# (default 2) run at once; FUZZ_TARGETS (default: all six) picks some. docs/fuzzing.md.
set -euo pipefail
source "$(dirname "$0")/configure.sh"
FUZZ_SECONDS="${FUZZ_SECONDS:-20}"
# libFuzzer's random seed, fixed so that a CI run can be repeated (FUZZ_SEED=0: a new one each run).
FUZZ_SEED="${FUZZ_SEED:-1}"
FUZZ_TIMEOUT="${FUZZ_TIMEOUT:-10}"
FUZZ_JOBS="${FUZZ_JOBS:-2}"
FUZZ_TARGETS="${FUZZ_TARGETS:-fuzz_experiment_yaml fuzz_sweep_spec fuzz_urdf fuzz_resolved_config fuzz_trace_table fuzz_sql_guard}"
# shellcheck disable=SC2086
cmake --build "$BUILD" -j "$JOBS" --target $FUZZ_TARGETS

seeds="$BUILD/fuzz-seeds"
rm -rf "$seeds"
/usr/bin/python3 "$SOURCE_DIR/fuzz/make_corpus.py" "$SOURCE_DIR" "$seeds" >/dev/null
if [[ " $FUZZ_TARGETS " == *" fuzz_resolved_config "* ]]; then
  STAIRLAB_FUZZ_WRITE_SEEDS="$seeds/fuzz_resolved_config" "$BUILD/fuzz/fuzz_resolved_config"
fi
mkdir -p "$BUILD/fuzz-artifacts" "$BUILD/fuzz-logs"

run_one() {
  local target=$1 work="$BUILD/fuzz-corpus/$1" log="$BUILD/fuzz-logs/$1.log" regressions="$SOURCE_DIR/fuzz/regressions/$1"
  mkdir -p "$work"
  local common=(-timeout="$FUZZ_TIMEOUT" -rss_limit_mb=2048 -artifact_prefix="$BUILD/fuzz-artifacts/$target-")
  if [ -d "$regressions" ] && [ -n "$(ls -A "$regressions")" ]; then
    if ! "$BUILD/fuzz/$target" "${common[@]}" "$regressions"/* >"$log" 2>&1; then
      echo "fuzz: $target: a regression input fails again (log: $log)" >&2
      tail -n 30 "$log" >&2
      return 1
    fi
  fi
  if ! "$BUILD/fuzz/$target" "${common[@]}" -max_total_time="$FUZZ_SECONDS" -seed="$FUZZ_SEED" -dict="$seeds/$target.dict" \
      -print_final_stats=1 "$work" "$seeds/$target" >"$log" 2>&1; then
    echo "fuzz: $target: crashed (log: $log; input: $(grep -o "$BUILD/fuzz-artifacts/[^ ]*" "$log" | tail -n 1))" >&2
    tail -n 40 "$log" >&2
    return 1
  fi
  echo "fuzz: $target: $(grep -m1 -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$') inputs in ${FUZZ_SECONDS} s, no crash"
}
export -f run_one
export BUILD SOURCE_DIR FUZZ_SECONDS FUZZ_SEED FUZZ_TIMEOUT seeds
# shellcheck disable=SC2086
printf '%s\n' $FUZZ_TARGETS | xargs -P "$FUZZ_JOBS" -I{} bash -c 'run_one {}'
