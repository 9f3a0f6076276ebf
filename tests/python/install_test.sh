#!/usr/bin/env bash
# `cmake --install` of the build into a scratch prefix, then the installed
# package imported from there (not from the build tree): it starts the
# installed programs and evaluates the golden champion as the build's does.
# Run by ctest (PythonPackageInstalls):
#   tests/python/install_test.sh BUILD_DIR PYTHON SITE_DIR
set -euo pipefail
src=$(cd "$(dirname "$0")/../.." && pwd)
build=$(cd "$1" && pwd)
python=$2
site=$3
prefix=$build/python-install-test
rm -rf "$prefix"
cmake --install "$build" --prefix "$prefix" >"$build/python-install-test.log"
for program in sinew sinew-worker sinew-eval sinew-neat-bench; do
  [ -x "$prefix/bin/$program" ] || { echo "install_test: $prefix/bin/$program is missing" >&2; exit 1; }
done
cd "$prefix"  # nowhere near the build tree's package
PYTHONPATH="$prefix/$site" "$python" - "$prefix" "$src" <<'PY'
import pathlib, sys
prefix, src = pathlib.Path(sys.argv[1]), pathlib.Path(sys.argv[2])
import sinew
from sinew import _programs
assert pathlib.Path(sinew.__file__).is_relative_to(prefix), sinew.__file__
for p in (_programs.SINEW, _programs.SINEW_WORKER, _programs.SINEW_EVAL):
    assert pathlib.Path(p).is_relative_to(prefix) and pathlib.Path(p).exists(), p
e = sinew.evaluate({"name": "golden"}, src / "tests/python/data/chapter6_golden.champion.json")
assert e.fitness == 0.09554021647745263, e.fitness
print(f"install_test: {sinew.__file__} starts {_programs.SINEW}; golden fitness {e.fitness!r}")
PY
