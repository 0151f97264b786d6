#!/usr/bin/env bash
# The unit tests (tests/unit: no simulator) built with AddressSanitizer and UndefinedBehaviorSanitizer
# (fuzz/configure.sh: clang-14, the build fuzz/run.sh shares) and run with ctest; any report fails.
# SANITIZE_TESTS (a regex over the tests/unit executables, default all) trims the set. The
# allocation-counting tests count through ASan's allocation hook (tests/AllocationCounter.h).
set -euo pipefail
source "$(dirname "$0")/configure.sh"
SANITIZE_TESTS="${SANITIZE_TESTS:-.}"
# Left out by default: QpSolver.AgreesWithAlglib compares the solution point itself with ALGLIB's
# (polished on its active set); in this clang -O1 build trials 219 and 231 (wrench problems) give
# another point of no worse objective (its objective check passes), with no ASan or UBSan report,
# and the test passes in the g++ Release build (under valgrind too). Not yet explained.
SANITIZE_EXCLUDE="${SANITIZE_EXCLUDE-^QpSolver\.AgreesWithAlglib$}"  # SANITIZE_EXCLUDE= runs it too
targets=()
for src in "$SOURCE_DIR"/tests/unit/test_*.cpp; do
  name=$(basename "$src" .cpp)
  if [[ $name =~ $SANITIZE_TESTS ]]; then targets+=("$name"); fi
done
cmake --build "$BUILD" -j "$JOBS" --target "${targets[@]}"
# The discovered GoogleTest cases of the executables built (the others show as *_NOT_BUILT).
ctest --test-dir "$BUILD" -L unit -E "^rooms\\.|_NOT_BUILT${SANITIZE_EXCLUDE:+|$SANITIZE_EXCLUDE}" -j "$JOBS" --output-on-failure --no-tests=error
