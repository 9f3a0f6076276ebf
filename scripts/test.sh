#!/usr/bin/env bash
# Sets up, builds and runs the whole test suite: the release build, then the
# unit tests again under AddressSanitizer and UndefinedBehaviorSanitizer
# (the asan preset leaves out the multi-process tests and benchmarks).
# Set SINEW_SKIP_ASAN=1 to run the release suite alone.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh --with-browser --with-slurm  # chromium, Slurm: the browser and Slurm tests
jobs=$(nproc)

scripts/build.sh release
ctest --preset release -j "$jobs"

if [ "${SINEW_SKIP_ASAN:-0}" != 1 ]; then
  scripts/build.sh asan
  ctest --preset asan -j "$jobs"
fi
