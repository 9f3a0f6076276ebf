#!/usr/bin/env bash
# Sets up, builds and runs the whole test suite: the release build, then the
# unit tests again under AddressSanitizer and UndefinedBehaviorSanitizer
# (the asan preset leaves out the multi-process tests and benchmarks).
# Set SINEW_SKIP_ASAN=1 to run the release suite alone.
#
# The asan build runs at the lowest CPU priority while the release suite
# runs (its multi-process tests leave a third of the cores idle, waiting on
# their processes), so it takes only the time they leave; it builds only
# what the asan suite runs.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh --with-browser --with-slurm  # chromium, Slurm: the browser and Slurm tests
jobs=$(nproc)
asan_targets=(test_common test_worker test_master test_tasks sinew-no-sockets)

scripts/build.sh release

asan_pid=
if [ "${SINEW_SKIP_ASAN:-0}" != 1 ]; then
  mkdir -p build
  # In a session of its own, so that stopping it stops its compilers too.
  setsid nice -n 19 scripts/build.sh asan --target "${asan_targets[@]}" >build/asan-build.log 2>&1 &
  asan_pid=$!
fi
# Stop the asan build if the release suite fails or the script is interrupted.
trap '[ -z "$asan_pid" ] || kill -- "-$asan_pid" 2>/dev/null || true' EXIT

ctest --preset release -j "$jobs"

if [ -n "$asan_pid" ]; then
  if ! wait "$asan_pid"; then
    asan_pid=
    cat build/asan-build.log
    echo "test.sh: the asan build failed (build/asan-build.log above)" >&2
    exit 1
  fi
  asan_pid=
  tail -n 1 build/asan-build.log
  ctest --preset asan -j "$jobs"
fi
