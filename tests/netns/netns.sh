# Hosts in network namespaces on one machine, for tests/netns/netns_test.sh
# and bench/latency.sh (source this file; bash). Needs root, iproute2 and
# nftables (scripts/setup.sh installs them).
#
# netns_up N makes a master host and N worker hosts:
#
#   master  $NETNS_M   br0 10.77.0.1/24, a bridge with one port per worker link
#   worker  $NETNS_W1  eth0 10.77.0.2/24 ... wK at 10.77.0.(K+1)
#
# Every link is a veth pair created inside the namespaces: nothing of it, and
# no address, appears on the machine's own interfaces. Names carry this
# shell's pid, so parallel runs do not clash, and netns_clean_stale removes
# what a run killed before its own cleanup left behind. This kernel has no
# netem: delay and jitter come from sinew-delay-relay (a TCP relay in the
# master host, one port per worker), loss from nftables in the worker host,
# slow links from tbf, partitions from the link going down.

NETNS_TAG="sinew-netns-$$"
NETNS_M="$NETNS_TAG-m"
NETNS_SUBNET=10.77.0
NETNS_MASTER_IP=$NETNS_SUBNET.1
NETNS_WORKERS=0

netns_fail() {
  echo "netns: $*" >&2
  exit 1
}

# Fails (never skips) when this cannot work here, saying why.
netns_require() {
  [ "$(id -u)" -eq 0 ] ||
    netns_fail "needs root to create network namespaces (run as root, e.g. sudo ctest -R NetworkNamespaces)"
  local tool
  for tool in ip tc nft; do
    command -v "$tool" >/dev/null ||
      netns_fail "$tool is missing: run scripts/setup.sh (it installs iproute2 and nftables)"
  done
  ip netns add "$NETNS_TAG-probe" 2>/dev/null ||
    netns_fail "cannot create a network namespace (ip netns add): the container needs CAP_SYS_ADMIN and CAP_NET_ADMIN"
  ip netns del "$NETNS_TAG-probe"
}

netns_worker() { echo "$NETNS_TAG-w$1"; }
netns_worker_ip() { echo "$NETNS_SUBNET.$(($1 + 1))"; }

# Kills every process in namespace $1 (only processes this run started live
# there), then deletes it.
netns_delete() {
  local ns=$1 pids
  pids=$(ip netns pids "$ns" 2>/dev/null || true)
  if [ -n "$pids" ]; then
    # shellcheck disable=SC2086
    { kill -KILL $pids && wait $pids; } 2>/dev/null || true  # wait: no "Killed" notices
    for _ in $(seq 50); do
      [ -z "$(ip netns pids "$ns" 2>/dev/null)" ] && break
      sleep 0.1
    done
  fi
  ip netns del "$ns" 2>/dev/null || true
}

# Namespaces of earlier runs whose shell is gone (killed before its trap ran).
netns_clean_stale() {
  local ns pid
  for ns in $(ip netns list | awk '{print $1}' | grep -E '^sinew-netns-[0-9]+-' || true); do
    pid=${ns#sinew-netns-}
    pid=${pid%%-*}
    if ! kill -0 "$pid" 2>/dev/null; then
      netns_delete "$ns"
    fi
  done
}

# Everything of this run: processes, links, namespaces. Safe to call twice.
netns_down() {
  local ns
  for ns in $(ip netns list | awk '{print $1}' | grep -E "^$NETNS_TAG-" || true); do
    netns_delete "$ns"
  done
}

netns_up() {
  local n=$1 k ns
  NETNS_WORKERS=$n
  ip netns add "$NETNS_M"
  ip -n "$NETNS_M" link set lo up
  ip -n "$NETNS_M" link add br0 type bridge
  ip -n "$NETNS_M" addr add "$NETNS_MASTER_IP/24" dev br0
  ip -n "$NETNS_M" link set br0 up
  for k in $(seq "$n"); do
    ns=$(netns_worker "$k")
    ip netns add "$ns"
    ip -n "$ns" link set lo up
    ip link add eth0 netns "$ns" type veth peer name "w$k" netns "$NETNS_M"
    ip -n "$NETNS_M" link set "w$k" master br0
    ip -n "$NETNS_M" link set "w$k" up
    ip -n "$ns" addr add "$(netns_worker_ip "$k")/24" dev eth0
    ip -n "$ns" link set eth0 up
  done
  # The bridge forwards once its ports are up (no STP: at once).
  for k in $(seq "$n"); do
    netns_wait_reachable "$k"
  done
}

# Waits until worker host $1 reaches the master host (at most 10 s): a TCP
# connection to a port nobody listens on is refused once the link works.
netns_wait_reachable() {
  local ns out
  ns=$(netns_worker "$1")
  for _ in $(seq 20); do
    out=$(timeout 0.5 ip netns exec "$ns" bash -c "exec 3<>/dev/tcp/$NETNS_MASTER_IP/9" 2>&1) &&
      return 0
    [[ $out == *refused* ]] && return 0
    sleep 0.1
  done
  netns_fail "worker host $1 cannot reach $NETNS_MASTER_IP: $out"
}

# netns_start VAR NS LOG COMMAND...: starts COMMAND in namespace NS in the
# background, output to LOG, and sets VAR to its pid (ip netns exec execs
# the command, so the pid is the command's own).
netns_start() {
  local var=$1 ns=$2 log=$3
  shift 3
  ip netns exec "$ns" "$@" >"$log" 2>&1 &
  printf -v "$var" '%s' "$!"
}

# A relay for worker K's link: port 6000+K of the master host, forwarding
# to PORT there after DELAY ms plus up to JITTER ms, each way.
# Its pid goes in NETNS_RELAY_PIDS[K].
NETNS_RELAY_PIDS=()
netns_relay() {
  local k=$1 port=$2 delay=$3 jitter=$4 relay=$5 log=$6 pid
  netns_start pid "$NETNS_M" "$log" "$relay" --listen "$NETNS_MASTER_IP:$((6000 + k))" \
    --to "$NETNS_MASTER_IP:$port" --delay-ms "$delay" --jitter-ms "$jitter" --seed "$k"
  NETNS_RELAY_PIDS[k]=$pid
  for _ in $(seq 100); do
    grep -q "delay-relay: " "$log" 2>/dev/null && return 0
    sleep 0.05
  done
  netns_fail "relay for worker $k did not start: $(cat "$log")"
}
netns_relay_endpoint() { echo "tcp://$NETNS_MASTER_IP:$((6000 + $1))"; }

# Drops PERCENT of the packets into and out of worker host K, at random.
netns_loss() {
  local k=$1 percent=$2
  ip netns exec "$(netns_worker "$k")" nft -f - <<EOF
table inet sinew_loss {
  chain in { type filter hook input priority 0; policy accept; iifname "eth0" numgen random mod 100 < $percent drop; }
  chain out { type filter hook output priority 0; policy accept; oifname "eth0" numgen random mod 100 < $percent drop; }
}
EOF
}

# Worker host K's link down (a partition) and up again.
netns_partition() { ip -n "$(netns_worker "$1")" link set eth0 down; }
netns_heal() { ip -n "$(netns_worker "$1")" link set eth0 up; }

# Worker host K's link limited to RATE (tc's units, e.g. 32kbit) each way.
netns_slow() {
  local k=$1 rate=$2
  ip netns exec "$(netns_worker "$k")" tc qdisc replace dev eth0 root tbf rate "$rate" burst 2kb latency 5s
  ip netns exec "$NETNS_M" tc qdisc replace dev "w$k" root tbf rate "$rate" burst 2kb latency 5s
}

# Worker host K's loss rules gone.
netns_no_loss() { ip netns exec "$(netns_worker "$1")" nft delete table inet sinew_loss 2>/dev/null || true; }
