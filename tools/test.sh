#!/usr/bin/env bash
# Sets up (packages + build) and runs the whole test suite with CTest.
#   tools/test.sh               Release build in build/, every test
#   tools/test.sh --sanitize    ASan+UBSan build in build-sanitize/, every test
# Long studies and benchmarks are not tests: see docs/performance.md and `cmake --build build --target bench`.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="$here/build"; extra=()
if [ "${1:-}" = "--sanitize" ]; then
  build="$here/build-sanitize"; extra=(-DANGIO_SANITIZE=ON -DANGIO_BUILD_BENCH=OFF); shift
  export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1" UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
fi
ANGIO_BUILD_TYPE="${ANGIO_BUILD_TYPE:-Release}" "$here/tools/setup.sh" "$build" "${extra[@]}"
jobs="$(nproc 2>/dev/null || echo 2)"
exec ctest --test-dir "$build" --output-on-failure --timeout 600 -j "$jobs" "$@"
