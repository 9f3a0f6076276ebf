#!/usr/bin/env bash
# Sets up, builds and runs the default experiment (configs/quickstart.yaml:
# the chapter 6 DMM quadruped) with one local worker per core, then prints
# where the results are. Extra arguments go to `sinew run`, e.g.
#   scripts/quickstart.sh --workers 4 --generations 10
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
scripts/build.sh release --target sinew sinew-worker sinew-eval sinew-neat-bench
exec build/release/master/sinew run configs/quickstart.yaml "$@"
