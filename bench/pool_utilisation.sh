#!/usr/bin/env bash
# Pool utilisation and scaling of `sinew experiment` (docs/scaling.md,
# docs/performance.md "Pool utilisation"): a study of 6 short quickstart
# runs, run with 1 and 2 local workers, one run at a time (-j 1) and several
# at once (-j 4 and the default), alternating, REPEATS times each. Prints
# one line per study: workers, concurrency, wall seconds, busy worker
# seconds and utilisation (from the study's pool.csv).
#
#   bench/pool_utilisation.sh [BUILD_DIR] [REPEATS]
set -euo pipefail
build=${1:-build/release}
repeats=${2:-3}
sinew="$build/master/sinew"
[ -x "$sinew" ] || { echo "pool_utilisation.sh: $sinew not built" >&2; exit 2; }
here=$(cd "$(dirname "$0")/.." && pwd)
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cat >"$work/six.plan.yaml" <<PLAN
name: six
replicates: 6
treatments:
  - name: quick
    config: $here/configs/quickstart.yaml
    set: [generations=10, ga.population=40, scenario.duration=4]
PLAN
printf '%-8s %-12s %8s %8s %8s\n' workers concurrency wall_s busy_s util
for r in $(seq "$repeats"); do
  for workers in 1 2; do
    for j in 1 4 0; do
      out="$work/study-$r-$workers-$j"
      args=(experiment "$work/six.plan.yaml" -o "$out" -w "$workers" --quiet)
      [ "$j" != 0 ] && args+=(-j "$j")
      start=$(date +%s.%N)
      "$sinew" "${args[@]}" >/dev/null 2>"$out.err" || { cat "$out.err" >&2; exit 1; }
      end=$(date +%s.%N)
      IFS=, read -r _ busy util _ < <(sed -n 2p "$out/pool.csv")
      printf '%-8s %-12s %8.2f %8.2f %8.3f\n' "$workers" "$([ "$j" = 0 ] && echo auto || echo "$j")" \
        "$(awk "BEGIN { print $end - $start }")" "$busy" "$util"
    done
  done
done
