#!/usr/bin/env bash
# Sinew on a real single-node Slurm cluster (docs/slurm.md): this test starts
# munged, slurmctld and slurmd from Debian's packages itself, in a scratch
# folder with its own munge key and ports, and submits
# deploy/slurm/sinew.sbatch:
#   1. a short run (CURVE keys made by the script), whose outputs must be
#      byte-identical to a local `sinew run` of the same config and seed;
#   2. the same command into another folder, scancel'ed once a generation is
#      recorded (the master must checkpoint and say it was interrupted),
#      submitted again and stopped by SIGTERM to the job script alone (as at a
#      time limit), then submitted a third time: its outputs equal the local
#      run's;
#   3. that command with another seed into the finished run's folder: refused
#      (exit 2), the run untouched; with --generations N, it extends the run;
#   4. a study of 2 runs (SINEW_INSECURE=1, SINEW_MASTER_CPUS=1: one worker
#      process), equal to a local `sinew experiment` with two;
#   5. workers that cannot start: the job fails at once with exit 1.
# After each job no process of it may be left, and at the end the daemons are
# stopped by their pids (also on failure) and nothing of the cluster may be
# left running. Needs root; fails, never skips, without it or without Slurm.
#   tests/slurm/slurm_test.sh BUILD_DIR
set -euo pipefail
src=$(cd "$(dirname "$0")/../.." && pwd)
build=$(cd "$1" && pwd)
sinew=$build/master/sinew
worker=$build/worker/sinew-worker
script=$src/deploy/slurm/sinew.sbatch
out=$build/slurm-test
started=$(date +%s)

fail() {
  echo "slurm_test: FAILED: $*" >&2
  exit 1
}
[ "$(id -u)" = 0 ] || fail "needs root: it starts munged, slurmctld and slurmd itself (CI runs as root)"
for c in munged slurmctld slurmd sbatch srun squeue scancel sinfo scontrol; do
  command -v "$c" >/dev/null || fail "$c is missing: run scripts/setup.sh --with-slurm (Debian's slurm-wlm and munge)"
done
for p in "$sinew" "$worker"; do
  [ -x "$p" ] || fail "$p is missing: build the release preset"
done
rm -rf "$out"
mkdir -p "$out"
# The daemons' folder: short, for munge's socket path; kept on failure.
D=$(mktemp -d /tmp/sinew-slurm.XXXXXX)
chmod 755 "$D"  # munged wants its socket folder searchable by all
conf=$D/slurm.conf
# Every Slurm command, daemon and job gets the config by SLURM_CONF; this
# shell does not export it, so a process whose environment holds it belongs
# to this test's cluster.
# A client command that finds no slurmctld retries for long: bound it.
sl() { SLURM_CONF=$conf timeout 30 "$@"; }
sld() { SLURM_CONF=$conf "$@"; } # a daemon
# ours [VAR=VALUE]: the pids of the processes whose environment holds
# SLURM_CONF=$conf (or VAR=VALUE, e.g. SLURM_JOB_ID=7).
ours() {
  grep -lzxF "${1:-SLURM_CONF=$conf}" /proc/[0-9]*/environ 2>/dev/null | cut -d/ -f3 || true
}

# stop NAME...: SIGTERM to the daemons whose pids are in D/NAME.pid, then
# waits (10 s at most) until none is left.
stop() {
  local pids name
  pids=$(for name in "$@"; do cat "$D/$name.pid" 2>/dev/null; done | xargs)
  [ -n "$pids" ] || return 0
  # shellcheck disable=SC2086
  kill -TERM $pids 2>/dev/null
  for _ in $(seq 100); do
    # shellcheck disable=SC2086
    kill -0 $pids 2>/dev/null || return 0 # true while any is left
    sleep 0.1
  done
}

stop_daemons() {
  local status=$? jobs left
  set +e
  if [ -S "$D/munge.socket" ] && kill -0 "$(cat "$D/slurmctld.pid" 2>/dev/null)" 2>/dev/null; then
    jobs=$(sl squeue -h -o %i 2>/dev/null)
    if [ -n "$jobs" ]; then
      # shellcheck disable=SC2086
      sl scancel $jobs
      for _ in $(seq 50); do
        [ -z "$(sl squeue -h -o %i 2>/dev/null)" ] && break
        sleep 0.2
      done
    fi
  fi
  # Slurm's daemons together, then munged, which they authenticate with.
  stop slurmd slurmctld
  stop munged
  left=$(ours)
  if [ -n "$left" ]; then
    echo "slurm_test: FAILED: processes of the test cluster left after stopping it, killed:" >&2
    # shellcheck disable=SC2086
    ps -o pid,args -p "$(echo $left | tr ' ' ,)" >&2
    # shellcheck disable=SC2086
    kill -KILL $left 2>/dev/null
    status=1
  fi
  if [ "$status" = 0 ]; then
    rm -rf "$D"
    echo "slurm_test: passed in $(($(date +%s) - started)) s"
  else
    echo "slurm_test: the daemons' logs and config are in $D, the jobs' outputs in $out" >&2
  fi
  exit "$status"
}
trap stop_daemons EXIT
trap 'fail "interrupted"' INT TERM

# A free port for a daemon, below the kernel's ephemeral ports and used by
# no socket now (other tests run at the same time: a port can still be
# taken before the daemon binds it, so the cluster is started up to 3 times).
free_port() {
  local low p
  low=$(cut -f1 /proc/sys/net/ipv4/ip_local_port_range)
  while :; do
    p=$((10000 + RANDOM % (low - 10000)))
    if [ "$p" != "${1:-}" ] &&
      ! awk 'NR > 1 { split($2, a, ":"); print a[2] }' /proc/net/tcp /proc/net/tcp6 2>/dev/null |
      grep -qix "$(printf %04x "$p")"; then
      echo "$p"
      return
    fi
  done
}
host=$(hostname -s)
# The workers connect to the master by this name, as on a cluster.
getent hosts "$(hostname)" >/dev/null || fail "this host's name $(hostname) does not resolve (add it to /etc/hosts)"
# This machine as slurmd sees it (CPUs, sockets, cores, threads), without
# RealMemory: the test asks for no memory.
node=$(slurmd -C | head -1 | sed 's/ RealMemory=[0-9]*//')
write_conf() {
  cat >"$conf" <<EOF
ClusterName=sinewtest
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$D/munge.socket
StateSaveLocation=$D/state
SlurmdSpoolDir=$D/spool
SlurmctldPidFile=$D/slurmctld.pid
SlurmdPidFile=$D/slurmd.pid
SlurmctldLogFile=$D/slurmctld.log
SlurmdLogFile=$D/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
SlurmctldPort=$1
SlurmdPort=$2
MpiDefault=none
KillWait=20
$node
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
}
mkdir -p "$D/state" "$D/spool"
# A munge key of its own, owned by root as munged (run as root) wants.
head -c 128 /dev/urandom >"$D/munge.key"
chmod 400 "$D/munge.key"
sld munged --socket="$D/munge.socket" --pid-file="$D/munged.pid" --log-file="$D/munged.log" \
  --seed-file="$D/munged.seed" --key-file="$D/munge.key" ||
  fail "munged did not start: see $D/munged.log"
# start_slurm: starts slurmctld and slurmd on free ports and waits (20 s at
# most) for the node to be idle; stops them again if they do not get there.
start_slurm() {
  local deadline=$((SECONDS + 20)) name
  ctld_port=$(free_port)
  slurmd_port=$(free_port "$ctld_port")
  write_conf "$ctld_port" "$slurmd_port"
  rm -f "$D/slurmctld.pid" "$D/slurmd.pid"
  { sld slurmctld -c && sld slurmd; } || return 1
  while [ $SECONDS -lt $deadline ]; do
    for name in slurmctld slurmd; do # a pid file appears once the daemon runs
      [ ! -s "$D/$name.pid" ] || kill -0 "$(cat "$D/$name.pid")" 2>/dev/null || break 2
    done
    [ "$(SLURM_CONF=$conf timeout 3 sinfo -h -o %T 2>/dev/null)" = idle ] && return 0
    sleep 0.2
  done
  stop slurmctld slurmd
  return 1
}
for attempt in 1 2 3; do
  start_slurm && break
  { grep -qs "Address already in use" "$D/slurmctld.log" "$D/slurmd.log" && [ $attempt -lt 3 ]; } ||
    fail "Slurm did not come up (attempt $attempt): $(tail -n 3 "$D/slurmctld.log" "$D/slurmd.log" 2>&1)"
  echo "slurm_test: a port was taken (attempt $attempt); again on others"
  mv "$D/slurmctld.log" "$D/slurmctld.$attempt.log"
  mv "$D/slurmd.log" "$D/slurmd.$attempt.log" 2>/dev/null
done
echo "slurm_test: cluster up (slurmctld port $ctld_port, slurmd $slurmd_port) after $(($(date +%s) - started)) s"

# The run: the quick start's quadruped, short.
gens=16
shape=(--set ga.population=10 --set scenario.duration=2)
run_opts=(--generations "$gens" "${shape[@]}" --seed 5)
"$sinew" run "$src/configs/quickstart.yaml" "${run_opts[@]}" --workers 2 -q \
  --out "$out/local" >"$out/local.log" 2>&1 || { cat "$out/local.log"; fail "the local run failed"; }

export SINEW=$sinew SINEW_WORKER=$worker SINEW_KEYS=$out/keys
# submit NAME ARGS...: submits the script from $out, its output in NAME.out.
submit() {
  local name=$1
  shift
  (cd "$out" && sl sbatch --parsable --nodes=1 --time=10 --output="$out/$name.out" "$script" "$@")
}
# finish JOB: waits (at most 90 s) until the job has ended; prints its state
# and exit code ("COMPLETED 0:0"); fails if a process of it is left.
finish() {
  local state
  local deadline=$((SECONDS + 90))
  while [ $SECONDS -lt $deadline ]; do
    [ -z "$(sl squeue -h -j "$1" -o %T 2>/dev/null)" ] && break
    sleep 0.2
  done
  state=$(sl scontrol show job "$1" | grep -o 'JobState=[A-Z_]*\|ExitCode=[0-9:]*' | cut -d= -f2 | xargs)
  [ -z "$(sl squeue -h -j "$1" -o %T 2>/dev/null)" ] || fail "job $1 still $state after 90 s"
  [ -z "$(ours "SLURM_JOB_ID=$1")" ] || fail "job $1 ended but left processes: $(ours "SLURM_JOB_ID=$1" | xargs)"
  echo "$state"
}
# same_run A B: the deterministic outputs of two runs are byte-identical.
same_run() {
  local f n=0
  for f in config.yaml generations.csv; do
    cmp "$1/$f" "$2/$f" || fail "$2/$f differs from $1/$f"
  done
  diff -r "$1/champions" "$2/champions" >/dev/null || fail "$2/champions differs from $1/champions"
  n=$(find "$1/champions" -name 'gen_*.json' | wc -l)
  [ "$n" -ge 2 ] || fail "$1 holds $n champions"
}
expect_state() {
  [ "$2" = "$3" ] || { cat "$out/$1.out" >&2; fail "job $1 ended $2, expected $3"; }
}

# 1. A run, submitted once.
job=$(submit whole run "$src/configs/quickstart.yaml" "$out/whole" "${run_opts[@]}")
expect_state whole "$(finish "$job")" "COMPLETED 0:0"
grep -q "CURVE on: 1 allowed worker key" "$out/whole/log.txt" || fail "the master of job $job did not run with CURVE"
same_run "$out/local" "$out/whole"
echo "slurm_test: 1. a run under Slurm equals the local run ($(($(date +%s) - started)) s)"

# rows DIR: the generations recorded in DIR/generations.csv.
rows() {
  local n
  n=$(wc -l 2>/dev/null <"$1/generations.csv") || n=1
  echo $((n - 1))
}
# interrupt JOB DIR HOW: once DIR has a generation more than now, holds the
# job's workers (SIGSTOP: the run cannot end before the signal reaches it,
# however fast this machine; Slurm sends them SIGCONT before SIGTERM), then
# either scancel's the job or, as the time limit's --signal=B:TERM does,
# sends SIGTERM to its batch script alone (the master's parent).
interrupt() {
  local p want master='' held=()
  want=$(($(rows "$2") + 1))
  for _ in $(seq 1500); do
    [ "$(rows "$2")" -ge "$want" ] && break
    sleep 0.02
  done
  for p in $(ours "SLURM_JOB_ID=$1"); do
    case $(readlink "/proc/$p/exe") in
      "$worker") kill -STOP "$p" && held+=("$p") ;;
      "$sinew") master=$p ;;
    esac
  done
  if [ "$3" = scancel ]; then
    sl scancel "$1"
  else
    [ -n "$master" ] || fail "job $1: no master running"
    kill -TERM "$(ps -o ppid= -p "$master" | tr -d ' ')"
    # Once the master is gone, the script signals the workers: let them go.
    for _ in $(seq 300); do
      kill -0 "$master" 2>/dev/null || break
      sleep 0.05
    done
    kill -CONT "${held[@]}"
  fi
}
# expect_interrupted NAME JOB STATE: the job ended in STATE, its master
# having checkpointed and said so, with 1 to gens-1 generations recorded.
expect_interrupted() {
  local n
  expect_state "$1" "$(finish "$2")" "$3"
  n=$(grep -c "interrupted after generation" "$out/cut/log.txt")
  { [ "$n" = "$4" ] && [ -s "$out/cut/checkpoint.pb" ]; } ||
    fail "the master of job $2 did not checkpoint and stop: $(tail -3 "$out/cut/log.txt")"
  n=$(rows "$out/cut")
  { [ "$n" -ge 1 ] && [ "$n" -lt "$gens" ]; } ||
    fail "job $2 was stopped with $n generations recorded; want 1 to $((gens - 1))"
  echo "$n"
}

# 2. scancel'ed after its first generation, submitted again and stopped as a
# time limit stops it, then submitted a third time.
job=$(submit cut run "$src/configs/quickstart.yaml" "$out/cut" "${run_opts[@]}")
interrupt "$job" "$out/cut" scancel
first=$(expect_interrupted cut "$job" "CANCELLED 130:0" 1)
job=$(submit cut-2 run "$src/configs/quickstart.yaml" "$out/cut" "${run_opts[@]}")
interrupt "$job" "$out/cut" batch-signal
second=$(expect_interrupted cut-2 "$job" "FAILED 130:0" 2)
grep -q "holds this run: resuming it" "$out/cut-2.out" || fail "job $job did not resume"
[ "$(grep -c "stopped$" "$out/cut/workers/slurm-$job-$(hostname -s).log")" = 2 ] ||
  fail "job $job: the script did not stop its 2 worker processes with SIGTERM: $(tail -3 "$out/cut/workers/slurm-$job-"*)"
job=$(submit cut-3 run "$src/configs/quickstart.yaml" "$out/cut" "${run_opts[@]}")
expect_state cut-3 "$(finish "$job")" "COMPLETED 0:0"
same_run "$out/local" "$out/cut"
echo "slurm_test: 2. scancel'ed after $first generations, SIGTERM to the script after $second, resubmitted: equal ($(($(date +%s) - started)) s)"

# 3. The same folder with another seed: refused before anything runs.
before=$(cat "$out/whole/generations.csv" "$out/whole/config.yaml" | sha256sum)
job=$(submit other-seed run "$src/configs/quickstart.yaml" "$out/whole" --generations "$gens" "${shape[@]}" --seed 6)
expect_state other-seed "$(finish "$job")" "FAILED 2:0"
grep -q "holds a run of another config" "$out/other-seed.out" || fail "job $job: $(cat "$out/other-seed.out")"
[ "$before" = "$(cat "$out/whole/generations.csv" "$out/whole/config.yaml" | sha256sum)" ] ||
  fail "job $job changed the run it was refused"
# ... and --generations on the same command extends the finished run, as
# sinew run --resume --generations extends the local one.
"$sinew" run --resume "$out/local" --generations $((gens + 2)) --workers 2 -q >>"$out/local.log" 2>&1 ||
  { cat "$out/local.log"; fail "extending the local run failed"; }
job=$(submit longer run "$src/configs/quickstart.yaml" "$out/whole" --generations $((gens + 2)) "${shape[@]}" --seed 5)
expect_state longer "$(finish "$job")" "COMPLETED 0:0"
same_run "$out/local" "$out/whole"
echo "slurm_test: 3. another seed into the same folder is refused; --generations extends ($(($(date +%s) - started)) s)"

# 4. A study of 2 runs, without CURVE.
study_opts=(--replicates 2 --generations 3 --set ga.population=8 --set scenario.duration=2)
plan=$src/tests/slurm/two_runs.plan.yaml
"$sinew" experiment "$plan" "${study_opts[@]}" --workers 2 -q --out "$out/study-local" \
  >"$out/study-local.log" 2>&1 || { cat "$out/study-local.log"; fail "the local study failed"; }
# One CPU of the node's two left to the master: one worker process.
job=$(SINEW_INSECURE=1 SINEW_MASTER_CPUS=1 submit study experiment "$plan" "$out/study" "${study_opts[@]}")
expect_state study "$(finish "$job")" "COMPLETED 0:0"
[ "$(grep -c "joined (host" "$out/study/log.txt")" = 1 ] ||
  fail "SINEW_MASTER_CPUS=1 on 2 CPUs: want 1 worker process, got: $(grep "joined (host" "$out/study/log.txt")"
for f in summary.csv curves.csv comparison.md; do
  cmp "$out/study-local/$f" "$out/study/$f" || fail "the study's $f differs from the local study's"
done
for r in seed_1 seed_2; do  # first_seed 1
  same_run "$out/study-local/quadruped/$r" "$out/study/quadruped/$r"
done
echo "slurm_test: 4. a study under Slurm equals the local study ($(($(date +%s) - started)) s)"

# 5. Workers that cannot start (here: as if a library were missing on the
# nodes): the script stops the master instead of waiting for the time limit.
printf '#!/bin/sh\necho "sinew-worker: error while loading shared libraries" >&2\nexit 127\n' >"$out/broken-worker"
chmod +x "$out/broken-worker"
job=$(SINEW_WORKER=$out/broken-worker submit broken run "$src/configs/quickstart.yaml" "$out/broken" "${run_opts[@]}")
expect_state broken "$(finish "$job")" "FAILED 1:0"
grep -q "workers' job step ended (status 127)" "$out/broken.out" || fail "job $job: $(tail -5 "$out/broken.out")"
echo "slurm_test: 5. workers that cannot start end the job with exit 1 ($(($(date +%s) - started)) s)"
