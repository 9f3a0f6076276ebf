#!/usr/bin/env bash
# Sinew across hosts, in network namespaces on this machine (needs root): a
# master host and three worker hosts on a bridge, CURVE on, every worker link
# delayed (tens of ms with jitter, through sinew-delay-relay) and lossy
# (nftables). During one run: a worker host partitioned for longer than the
# liveness window and healed, a worker host's link made very slow (tbf), and
# the master killed (SIGKILL) and restarted with --resume. The outputs must
# equal a local run's of the same config and seed, byte for byte, with no
# evaluation failed. Everything it made is removed on exit, pass or fail.
#   tests/netns/netns_test.sh BUILD_DIR
set -euo pipefail
src=$(cd "$(dirname "$0")/../.." && pwd)
build=$(cd "$1" && pwd)
sinew=$build/master/sinew
worker=$build/worker/sinew-worker
relay=$build/tests/sinew-delay-relay
# shellcheck source=tests/netns/netns.sh
. "$src/tests/netns/netns.sh"

fail() {
  echo "netns_test: $*" >&2
  for f in "$out"/*.log "$net/log.txt"; do
    [ -f "$f" ] && { echo "--- $f (last 30 lines)"; tail -n 30 "$f"; } >&2
  done
  exit 1
}

netns_require
netns_clean_stale
out=$build/test-scratch/netns-$$
net=$out/net
rm -rf "$out"
mkdir -p "$out"
trap netns_down EXIT
trap 'exit 130' INT TERM

# Heartbeats every 100 ms and a liveness window of 1 s, so the partition
# below need last only 3 s; checkpoints every generation.
generations=20  # the faults below are over by generation 10 or so on a 2-core machine
run_config=("$src/configs/quickstart.yaml" --generations $generations --set ga.population=16
  --set dispatch.heartbeat_interval_ms=100 --set dispatch.liveness=10
  --set dispatch.min_task_deadline_ms=5000 --set checkpoint_every=1)
window_s=1
port=5555
started=$SECONDS

"$sinew" run "${run_config[@]}" --workers 2 --out "$out/reference" -q >"$out/reference.log" 2>&1 ||
  fail "the local reference run failed"

for name in master w1 w2 w3; do
  "$sinew" keygen "$out/$name" >/dev/null
done
cat "$out"/w?.pub >"$out/allowed.txt"

netns_up 3
master_args=(--workers 0 --bind "tcp://$NETNS_MASTER_IP:$port" --curve-key "$out/master.key"
  --allow-workers "$out/allowed.txt" -q)
netns_start master "$NETNS_M" "$out/master1.log" "$sinew" run "${run_config[@]}" \
  --out "$net" "${master_args[@]}"
delays=(0 15 25 35)  # ms one way, plus up to 20 ms of jitter, per worker
for k in 1 2 3; do
  netns_relay "$k" "$port" "${delays[k]}" 20 "$relay" "$out/relay$k.log"
  netns_loss "$k" 3
  netns_start "worker$k" "$(netns_worker "$k")" "$out/w$k.log" "$worker" \
    --connect "$(netns_relay_endpoint "$k")" --id "w$k" \
    --curve-key "$out/w$k.key" --master-key "$out/master.pub"
done

rows() { [ -f "$net/generations.csv" ] && echo $(($(wc -l <"$net/generations.csv") - 1)) || echo 0; }
# wait_for WHAT SECONDS COMMAND...: until COMMAND succeeds, or fail naming WHAT.
wait_for() {
  local what=$1 limit=$2
  shift 2
  local end=$((SECONDS + limit))
  until "$@"; do
    [ "$SECONDS" -lt "$end" ] || fail "timed out after ${limit} s waiting for $what"
    kill -0 "$master" 2>/dev/null || fail "the master exited while waiting for $what"
    sleep 0.05
  done
}
joins() { grep -c "worker $1 joined" "$net/log.txt" 2>/dev/null || true; }
welcomed() { grep -c "welcomed by" "$out/w$1.log" || true; }
has_rows() { [ "$(rows)" -ge "$1" ]; }
has_joined() { [ "$(joins "$1")" -ge "$2" ]; }
has_left() { grep -q "worker $1 left" "$net/log.txt"; }

# 1. A partition longer than the liveness window, then healed.
for k in 1 2 3; do
  wait_for "w$k to join" 30 has_joined "w$k" 1
done
wait_for "generation 1" 60 has_rows 1
netns_partition 1
cut_at=$SECONDS
wait_for "the master to expire the partitioned worker w1" 20 has_left w1
sleep $((3 * window_s))
netns_heal 1
echo "netns_test: w1 partitioned for $((SECONDS - cut_at)) s (window ${window_s} s), healed at generation $(rows)"
wait_for "w1 to join again after the partition" 30 has_joined w1 2

# 2. A very slow link for the rest of the run (tasks are about 1 kB).
netns_slow 2 32kbit
slowed_at=$(rows)
echo "netns_test: w2's link at 32 kbit/s from generation $slowed_at"

# 3. The master killed two generations later and resumed from its checkpoint.
wait_for "two generations over the slow link" 60 has_rows $((slowed_at + 2))
kill -KILL "$master"
wait "$master" 2>/dev/null || true
killed_at=$(rows)
[ "$killed_at" -lt "$generations" ] || fail "the run ended before the master was killed: make it longer"
welcomes=()
for k in 1 2 3; do welcomes[k]=$(welcomed "$k"); done
# Down for a while: the relays accept the workers' connections and close
# them, which the workers must not take for a refusal of their keys.
sleep 2
echo "netns_test: master killed after generation $killed_at; resuming"
netns_start master "$NETNS_M" "$out/master2.log" "$sinew" run --resume "$net" "${master_args[@]}"
end=$((SECONDS + 120))
while kill -0 "$master" 2>/dev/null; do
  [ "$SECONDS" -lt "$end" ] || fail "the resumed master did not finish in 120 s"
  sleep 0.1
done
wait "$master" || fail "the resumed master failed (exit $?)"

# The outputs: byte-identical to the local run's, and nothing failed.
for f in generations.csv config.yaml; do
  cmp -s "$out/reference/$f" "$net/$f" || fail "$f differs from the local run's"
done
diff -r -q "$out/reference/champions" "$net/champions" >&2 || fail "champions/ differ from the local run's"
[ "$(ls "$net/champions" | wc -l)" -gt 0 ] || fail "no champions were written"
for f in "$out/reference/failures.csv" "$net/failures.csv"; do
  [ ! -f "$f" ] || [ "$(wc -l <"$f")" -le 1 ] || fail "evaluations failed: $f"
done
# And the faults really happened: every worker joined the restarted master,
# which ran encrypted.
grep -q "resuming $net after generation" "$net/log.txt" || fail "the log does not show the resume"
for k in 1 2 3; do
  [ "$(welcomed "$k")" -gt "${welcomes[k]}" ] || fail "w$k was not welcomed by the restarted master"
done
[ "$(grep -c "CURVE on" "$net/log.txt")" -ge 2 ] || fail "the master did not say CURVE on twice"
grep -h "^.*dispatch:" "$net/log.txt" | tail -n 1
echo "netns_test: outputs identical to the local run, no evaluation failed ($((SECONDS - started)) s)"
