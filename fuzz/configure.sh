#!/usr/bin/env bash
# The sanitized build shared by fuzz/run.sh and fuzz/sanitize.sh (sourced by both): clang-14, every
# target with ASan + UBSan and libFuzzer's coverage (-DSTAIRLAB_FUZZ=ON), asserts on, -O1.
# BUILD (default build-sanitize) is the build folder, JOBS (default 2) the parallel compile jobs.
set -euo pipefail
SOURCE_DIR="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD="${BUILD:-$SOURCE_DIR/build-sanitize}"
JOBS="${JOBS:-2}"
CLANGXX="${CLANGXX:-clang++-14}"
if ! command -v "$CLANGXX" >/dev/null || ! ls /usr/lib/llvm-14/lib/clang/*/lib/linux/libclang_rt.fuzzer-x86_64.a >/dev/null 2>&1; then
  echo "fuzz: $CLANGXX and its libFuzzer runtime are needed: apt-get install -y clang-14 libclang-rt-14-dev" >&2
  exit 2
fi
launcher=()
if command -v ccache >/dev/null; then launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache); fi
cmake -S "$SOURCE_DIR" -B "$BUILD" -DCMAKE_CXX_COMPILER="$CLANGXX" -DSTAIRLAB_FUZZ=ON -DSTAIRLAB_TESTS=ON \
  -DCMAKE_BUILD_TYPE=Debug "-DCMAKE_CXX_FLAGS_DEBUG=-O1 -gline-tables-only" "${launcher[@]}" >/dev/null
# Reports abort with a stack; leaks are reported at exit.
export ASAN_OPTIONS="${ASAN_OPTIONS:-abort_on_error=1:detect_leaks=1:strict_string_checks=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
export LSAN_OPTIONS="${LSAN_OPTIONS:-suppressions=$SOURCE_DIR/fuzz/lsan.supp:print_suppressions=0}"
