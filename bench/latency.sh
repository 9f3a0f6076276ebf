#!/usr/bin/env bash
# What latency and loss do to throughput (docs/scaling.md, "What latency
# does"): a master host and two worker hosts in network namespaces (needs
# root; tests/netns/netns.sh), each worker link delayed by sinew-delay-relay
# and, for some settings, lossy (nftables). For each setting a short
# quickstart run (8 generations of 24, one evaluation process per worker
# host); settings alternate within each repeat. Prints one line per run:
# one-way delay, loss, dispatch.prefetch (a fixed queue: dispatch.queue_ms 0),
# evaluations per second and mean
# pool utilisation over generations 1 to 7 (timings.csv; generation 0 waits
# for the workers to join), then the medians.
#
#   bench/latency.sh [BUILD_DIR] [REPEATS] [SETTINGS...]
#   a setting is DELAY_MS:LOSS_PERCENT:PREFETCH (default: 0:0:1 20:0:1
#   100:0:1 100:0:4 100:0:8 20:5:1)
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
build=$(cd "${1:-build/release}" && pwd)
repeats=${2:-3}
settings=("${@:3}")
[ ${#settings[@]} -gt 0 ] || settings=(0:0:1 20:0:1 100:0:1 100:0:4 100:0:8 20:5:1)
sinew=$build/master/sinew
worker=$build/worker/sinew-worker
relay=$build/tests/sinew-delay-relay
for p in "$sinew" "$worker" "$relay"; do
  [ -x "$p" ] || { echo "latency.sh: $p not built" >&2; exit 2; }
done
# shellcheck source=tests/netns/netns.sh
. "$here/tests/netns/netns.sh"
netns_require
netns_clean_stale
work=$(mktemp -d)
trap 'netns_down; rm -rf "$work"' EXIT
netns_up 2
port=5555

# run SETTING OUT: one run; prints "evaluations/s utilisation".
run() {
  local delay loss prefetch k master w pids=()
  IFS=: read -r delay loss prefetch <<<"$1"
  for k in 1 2; do
    netns_relay "$k" "$port" "$delay" 0 "$relay" "$2.relay$k.log"
    pids+=("${NETNS_RELAY_PIDS[k]}")
    netns_no_loss "$k"
    [ "$loss" = 0 ] || netns_loss "$k" "$loss"
  done
  netns_start master "$NETNS_M" "$2.log" "$sinew" run "$here/configs/quickstart.yaml" \
    --generations 8 --set ga.population=24 --set "dispatch.prefetch=$prefetch" --set dispatch.queue_ms=0 --workers 0 \
    --bind "tcp://$NETNS_MASTER_IP:$port" --insecure --out "$2" -q
  for k in 1 2; do
    netns_start w "$(netns_worker "$k")" "$2.w$k.log" "$worker" \
      --connect "$(netns_relay_endpoint "$k")" --id "w$k"
    pids+=("$w")
  done
  wait "$master" || { cat "$2.log" >&2; exit 1; }
  { kill "${pids[@]}" && wait "${pids[@]}"; } 2>/dev/null || true
  # Generations 1 on: evaluations over wall seconds, and mean utilisation.
  awk -F, 'NR > 2 { wall += $2; evals += $2 * $3; util += $7; n++ }
    END { printf "%.2f %.3f\n", evals / wall, util / n }' "$2/timings.csv"
}

printf '%-9s %-6s %-9s %8s %6s\n' delay_ms loss_% prefetch evals/s util
for r in $(seq "$repeats"); do
  for s in "${settings[@]}"; do
    read -r rate util < <(run "$s" "$work/run-$r-${s//:/-}")
    IFS=: read -r delay loss prefetch <<<"$s"
    printf '%-9s %-6s %-9s %8s %6s\n' "$delay" "$loss" "$prefetch" "$rate" "$util" | tee -a "$work/all"
  done
done
median() { sort -n | awk '{ v[NR] = $1 } END { print v[int((NR + 1) / 2)] }'; }
echo "medians of $repeats:"
for s in "${settings[@]}"; do
  IFS=: read -r delay loss prefetch <<<"$s"
  mine=$(awk -v d="$delay" -v l="$loss" -v p="$prefetch" '$1 == d && $2 == l && $3 == p' "$work/all")
  printf '%-9s %-6s %-9s %8s %6s\n' "$delay" "$loss" "$prefetch" \
    "$(awk '{ print $4 }' <<<"$mine" | median)" "$(awk '{ print $5 }' <<<"$mine" | median)"
done
