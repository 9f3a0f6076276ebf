#!/usr/bin/env bash
# End-to-end test of the container path: builds the images (scripts/docker-up.sh),
# runs docker/compose.yaml with a short quickstart, and checks what lands on
# the host. Not part of CI (`scripts/test.sh`): building the image alone takes
# minutes. Run it by hand, as root (or a docker user):
#
#   tests/docker/compose_test.sh
#
# Checks:
#   1. master + 2 worker containers finish, and compose returns the master's 0;
#   2. the run directory is on the host, owned by the uid the master ran as,
#      with config.yaml, generations.csv (3 generations of 20) and champions;
#   3. sinew-eval in a container reproduces the champion's recorded fitness;
#   4. the same run with 1 worker container gives a byte-identical
#      generations.csv (determinism across worker counts, in containers);
#   5. genomes that crash their worker are scored failed and the run goes on
#      (a worker container that exited would stop them all).
#
# Environment: SINEW_TEST_PORT (default 15555), SINEW_TEST_UID (default 1000:
# the master runs as a non-root user, as scripts/docker-up.sh does for you).
set -euo pipefail

repo="$(cd "$(dirname "$0")/../.." && pwd)"
cd "$repo"

passed=0
failed=0
check() {
  local name="$1"
  shift
  if "$@"; then
    echo "PASS $name"
    passed=$((passed + 1))
  else
    echo "FAIL $name"
    failed=$((failed + 1))
  fi
}

tmp="$(mktemp -d /tmp/sinew-compose-test.XXXXXX)"
trap 'rm -rf "$tmp"' EXIT
uid="${SINEW_TEST_UID:-1000}"
port="${SINEW_TEST_PORT:-15555}"

# One run: N workers, into its own runs folder owned by $uid, with the
# `sinew run` arguments in $run_args.
run_args=(--generations 3 --set ga.population=20)
run() {
  local name="$1" workers="$2"
  mkdir -p "$tmp/$name"
  chown "$uid:$uid" "$tmp/$name"
  SINEW_RUNS_DIR="$tmp/$name" SINEW_UID="$uid" SINEW_GID="$uid" \
    SINEW_PORT="$port" SINEW_MASTER="127.0.0.1:$port" SINEW_COMPOSE_PROJECT="sinew-test" \
    "${@:3}" scripts/docker-up.sh "$workers" -- "${run_args[@]}" >"$tmp/$name.log" 2>&1
}

t0=$(date +%s)
rc=0
run two 2 || rc=$?
echo "run with 2 workers: exit $rc, $(($(date +%s) - t0))s (includes the image builds)"
[ "$rc" -eq 0 ] || tail -n 40 "$tmp/two.log"
check "compose exits with the master's code 0" test "$rc" -eq 0

dir="$(find "$tmp/two" -mindepth 1 -maxdepth 1 -type d | head -n 1)"
check "a run directory appeared on the host" test -n "$dir"
dir="${dir:-$tmp/two/none}"
check "config.yaml" test -s "$dir/config.yaml"
check "generations.csv has a header and 3 rows" test "$(wc -l <"$dir/generations.csv" 2>/dev/null)" = 4
check "60 evaluations in all" test "$(tail -n 1 "$dir/generations.csv" 2>/dev/null | cut -d, -f2)" = 60
check "champions/best.json" test -s "$dir/champions/best.json"
check "files belong to uid $uid" test "$(stat -c %u "$dir/generations.csv" 2>/dev/null)" = "$uid"
check "both workers joined" grep -q "2 workers joined" "$tmp/two.log"

# The champion's fitness as sinew-eval recomputes it, against the CSV's best.
rel="runs/$(basename "$dir")"
eval_fitness="$(docker run --rm --network host -v "$tmp/two:/sinew/runs:ro" sinew:latest \
  sinew-eval --config "$rel/config.yaml" --champion "$rel/champions/best.json" 2>/dev/null |
  awk '$1 == "fitness" { print $2 }')"
csv_best="$(cut -d, -f3 "$dir/generations.csv" 2>/dev/null | tail -n +2 | sort -g | tail -n 1)"
echo "champion: sinew-eval $eval_fitness, generations.csv $csv_best"
check "sinew-eval reproduces the champion's fitness" \
  awk -v a="$eval_fitness" -v b="$csv_best" 'BEGIN { exit !(a != "" && a + 0 == b + 0) }'

t0=$(date +%s)
rc=0
run one 1 env SINEW_NO_BUILD=1 || rc=$?
echo "run with 1 worker: exit $rc, $(($(date +%s) - t0))s"
check "1-worker run exits 0" test "$rc" -eq 0
one="$(find "$tmp/one" -mindepth 1 -maxdepth 1 -type d | head -n 1)"
check "generations.csv is the same with 1 and 2 workers" cmp -s "$dir/generations.csv" "${one:-/nonexistent}/generations.csv"

t0=$(date +%s)
rc=0
run_args=(--generations 1 --set ga.population=24 --set scenario.fault_injection.crash_worker=true
  --set scenario.fault_injection.crash_gene_above=0.85)
run crash 2 env SINEW_NO_BUILD=1 || rc=$?
echo "run whose genomes crash their workers: exit $rc, $(($(date +%s) - t0))s"
[ "$rc" -eq 0 ] || tail -n 40 "$tmp/crash.log"
check "genomes that crash their workers do not stop the run" test "$rc" -eq 0
crash="$(find "$tmp/crash" -mindepth 1 -maxdepth 1 -type d | head -n 1)"
check "failures.csv lists the 2 genomes that crash their workers" \
  test "$(grep -c 'gave up after 3 attempts' "${crash:-/nonexistent}/failures.csv" 2>/dev/null)" = 2

echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
