#!/bin/bash
# Sinew on a Slurm cluster: one run or one study per job (docs/slurm.md).
#
#SBATCH --job-name=sinew
#SBATCH --nodes=2
#SBATCH --ntasks-per-node=1
#SBATCH --exclusive
#SBATCH --time=1-00:00:00
#SBATCH --signal=B:TERM@120
#SBATCH --output=sinew-%j.out
#SBATCH --open-mode=append
# Edit the lines above for your cluster (add --partition and --account if it
# wants them), or override them on the command line: sbatch -N 8 -t 2-0 ...
# Without --exclusive, ask for the cores: --cpus-per-task=C (one task a node).
# --requeue is safe: a requeued job continues where it stopped.
# --signal=B:TERM@120 asks Slurm to warn this script 120 s before the time
# limit, so the master checkpoints and the job can be resubmitted.

usage() {
  cat <<'EOF'
usage: sbatch [SBATCH OPTIONS] sinew.sbatch run CONFIG OUT_DIR [RUN OPTIONS]
       sbatch [SBATCH OPTIONS] sinew.sbatch experiment PLAN OUT_DIR [STUDY OPTIONS]

Runs the Sinew master on the job's first node (sinew run or sinew experiment,
with --workers 0) and one `sinew-worker --processes N` per allocated node
(srun), N the node's allocated CPUs. OUT_DIR is the run (or study) directory;
put it on storage every node of the job can reach.

Submitting the same command again continues: `run` resumes the run in OUT_DIR
from its checkpoint (after scancel, a time limit or a crash; --generations N
extends a finished run), and `experiment` skips finished runs and resumes the
others. A run directory holding another config (other CONFIG, --set or
--seed) is refused.

RUN OPTIONS: --set KEY=VALUE, --seed N, --generations N, --log-level, -q
STUDY OPTIONS: those of `sinew experiment`: -r N, -g N, -j N, --set, -q, ...
(--workers, --bind, --out, --resume and the CURVE options are this script's.)

Environment (sbatch passes it on to the job):
  SINEW, SINEW_WORKER  the programs (default: sinew and sinew-worker on PATH)
  SINEW_KEYS        CURVE keys, made by the first job that needs them:
                    master.key/.pub, worker.key/.pub, workers.txt (default:
                    ~/.sinew/slurm-keys; keep it private, on shared storage)
  SINEW_INSECURE=1  no CURVE: any host that reaches the master's port may join
                    as a worker (a trusted cluster network only)
  SINEW_BIND        where the master listens (default tcp://0.0.0.0:*, a free
                    port); SINEW_MASTER_HOST the name workers connect to
                    (default: the first node's hostname)
  SINEW_PROCESSES   worker processes per node (default: SLURM_CPUS_ON_NODE)
  SINEW_MASTER_CPUS CPUs left to the master on its node (default 0; a master
                    feeding hundreds of cores wants 1 or 2: docs/slurm.md)

Exit status: the master's (0 done, 1 failed, 2 usage or input error, 130
interrupted: resubmit to continue).
EOF
}

set -uo pipefail
me=sinew.sbatch
die() {
  echo "$me: $*" >&2
  exit 2
}

mode=${1:-}
case $mode in
  run | experiment) ;;
  -h | --help | help)
    usage
    exit 0
    ;;
  *)
    usage >&2
    exit 2
    ;;
esac
[ "$mode" = run ] && what=CONFIG || what=PLAN
[ $# -ge 3 ] || die "$mode: give $what and OUT_DIR (see --help)"
input=$2
out=$(realpath -m "$3")
shift 3
[ -n "${SLURM_JOB_ID:-}" ] || die "not inside a Slurm job: submit this script with sbatch (see --help)"
[ -f "$input" ] || die "$input: no such file"

# The options sinew gets from this script, not from its command line.
for a in "$@"; do
  case $a in
    -w | --workers* | -b | --bind* | -o | --out* | --resume* | --curve-key* | --allow-workers* | --insecure)
      die "$a: set by this script (--workers 0, --bind \$SINEW_BIND, OUT_DIR, CURVE from \$SINEW_KEYS or SINEW_INSECURE=1)"
      ;;
  esac
done

sinew=${SINEW:-$(command -v sinew)} || die "sinew is not on PATH: set SINEW=/path/to/sinew"
worker=${SINEW_WORKER:-$(command -v sinew-worker)} ||
  die "sinew-worker is not on PATH: set SINEW_WORKER=/path/to/sinew-worker"
for p in "$sinew" "$worker"; do
  [ -x "$p" ] || die "$p: not an executable program"
done
sinew=$(realpath "$sinew")
worker=$(realpath "$worker")

# CURVE: one key pair for the master, one shared by this user's workers, made
# once in a private folder. A concurrent job that makes them too loses the
# rename and uses the winner's.
listen=()
keys_for_workers=()
if [ "${SINEW_INSECURE:-0}" = 1 ]; then
  listen=(--insecure)
else
  keys=${SINEW_KEYS:-$HOME/.sinew/slurm-keys}
  if [ ! -f "$keys/master.key" ]; then
    mkdir -p "$(dirname "$keys")" || die "$keys: cannot create its folder"
    fresh=$(mktemp -d "$keys.new.XXXXXX") || die "$keys: cannot create a folder beside it"
    if ! { "$sinew" keygen "$fresh/master" && "$sinew" keygen "$fresh/worker" &&
      cp "$fresh/worker.pub" "$fresh/workers.txt"; } >/dev/null; then
      die "$keys: sinew keygen failed"
    fi
    if mv -T "$fresh" "$keys" 2>/dev/null; then
      echo "$me: made CURVE keys in $keys"
    else
      rm -rf "$fresh"
    fi
  fi
  for f in master.key master.pub worker.key workers.txt; do
    [ -r "$keys/$f" ] || die "$keys/$f: missing or unreadable (remove $keys to make new keys)"
  done
  listen=(--curve-key "$keys/master.key" --allow-workers "$keys/workers.txt")
  keys_for_workers=(--curve-key "$keys/worker.key" --master-key "$keys/master.pub")
fi
listen+=(--workers 0 --bind "${SINEW_BIND:-tcp://0.0.0.0:*}")

# The master's command. A run directory that holds a run is resumed, after
# checking it is this command's run: its config.yaml must be what CONFIG,
# --set and --seed resolve to, but for the generations (--generations N
# extends a run; sinew refuses to shorten one).
master_command() {
  if [ "$mode" = experiment ]; then
    command=("$sinew" experiment "$input" --out "$out" "${listen[@]}" "$@")
    return
  fi
  if [ ! -f "$out/config.yaml" ]; then
    command=("$sinew" run "$input" --out "$out" "${listen[@]}" "$@")
    return
  fi
  local define=() keep=()
  while [ $# -gt 0 ]; do
    case $1 in
      -s | --set) define+=(--set "${2:-}") && shift ;;
      --set=*) define+=(--set "${1#--set=}") ;;
      --seed) define+=(--set "seed=${2:-}") && shift ;;
      --seed=*) define+=(--set "seed=${1#--seed=}") ;;
      -g | --generations) keep+=("$1" "${2:-}") && shift ;;
      *) keep+=("$1") ;;
    esac
    shift
  done
  local want
  want=$("$sinew" config "$input" "${define[@]}") || exit 2
  if ! diff -q <(grep -v '^generations:' <<<"$want") <(grep -v '^generations:' "$out/config.yaml") >/dev/null; then
    die "$out holds a run of another config than $input ${define[*]}: give another OUT_DIR (compare: sinew config $input ${define[*]} | diff - $out/config.yaml)"
  fi
  echo "$me: $out holds this run: resuming it"
  command=("$sinew" run --resume "$out" "${listen[@]}" "${keep[@]}")
}
master_command "$@"

# The master announces its endpoint in OUT_DIR/log.txt: read what this start
# appends, from the log's size now.
log=$out/log.txt
offset=$(stat -c %s "$log" 2>/dev/null || echo 0)
signalled=
master=
# shellcheck disable=SC2317  # called by the traps below
forward() {
  signalled=$1
  echo "$me: SIG$1: stopping the master (it checkpoints; resubmit to continue)" >&2
  [ -z "$master" ] || kill -"$1" "$master" 2>/dev/null
}
trap 'forward TERM' TERM
trap 'forward INT' INT
trap 'forward HUP' HUP

echo "$me: job $SLURM_JOB_ID on $SLURM_JOB_NUM_NODES node(s) ($SLURM_JOB_NODELIST): ${command[*]}"
"${command[@]}" &
master=$!

endpoint=
while [ -z "$endpoint" ] && kill -0 "$master" 2>/dev/null; do
  endpoint=$(tail -c +$((offset + 1)) "$log" 2>/dev/null | grep -m1 -o 'master listening on tcp://[^ ]*')
  [ -n "$endpoint" ] || { sleep 0.2 & wait $!; }
done

workers=
if [ -n "$endpoint" ]; then
  endpoint=${endpoint#master listening on }
  port=${endpoint##*:}
  host=${endpoint#tcp://}
  host=${host%:*}
  case $host in
    0.0.0.0 | '*' | '[::]') host=${SINEW_MASTER_HOST:-$(hostname)} ;;
  esac
  connect=tcp://$host:$port
  mkdir -p "$out/workers"
  echo "$me: workers connect to $connect; their logs: $out/workers/slurm-$SLURM_JOB_ID-NODE.log"
  # One worker per node, its processes the CPUs this job has there (read in
  # the task: nodes may differ), less SINEW_MASTER_CPUS on the master's node.
  # shellcheck disable=SC2016  # expanded by the task's bash
  srun --job-name=sinew-workers --nodes="$SLURM_JOB_NUM_NODES" --ntasks-per-node=1 --kill-on-bad-exit=0 \
    --output="$out/workers/slurm-%j-%N.log" \
    bash -c 'n=${SINEW_PROCESSES:-$SLURM_CPUS_ON_NODE}
      [ "$SLURMD_NODENAME" != "$2" ] || n=$((n - ${SINEW_MASTER_CPUS:-0}))
      exec "$0" --connect "$1" --processes "$((n > 0 ? n : 1))" "${@:3}"' \
    "$worker" "$connect" "$SLURMD_NODENAME" "${keys_for_workers[@]}" &
  workers=$!
fi

# Wait for the master; if every worker is gone (a bad key, a crash), stop it.
lost_workers=
while kill -0 "$master" 2>/dev/null; do
  if [ -n "$workers" ] && ! kill -0 "$workers" 2>/dev/null; then
    wait "$workers"
    step_status=$?
    workers=
    if [ -z "$signalled" ]; then
      echo "$me: the workers' job step ended (status $step_status) while the master runs: stopping the master; see $out/workers/" >&2
      lost_workers=1
      kill -TERM "$master" 2>/dev/null
    fi
  fi
  sleep 0.5 &
  wait $!
done
while :; do
  wait "$master"
  status=$?
  kill -0 "$master" 2>/dev/null || break # else a signal cut the wait short
done
# Stop the workers: SIGTERM to their tasks (they finish the evaluation in
# hand and exit 0); SIGTERM to srun would have Slurm SIGKILL them.
if [ -n "$workers" ]; then
  step=$(squeue -h -s -j "$SLURM_JOB_ID" -o '%i %j' 2>/dev/null | awk '$2 == "sinew-workers" { print $1; exit }')
  [ -z "$step" ] || scancel --signal=TERM "$step" 2>/dev/null
  for _ in $(seq 100); do
    kill -0 "$workers" 2>/dev/null || break
    sleep 0.1
  done
  kill -TERM "$workers" 2>/dev/null
  wait "$workers"
fi
if [ -n "$lost_workers" ] && [ "$status" = 130 ]; then
  echo "$me: the master stopped (checkpointed) for want of workers; fix them (see $out/workers/) and submit again" >&2
  exit 1
fi
case $status in
  0) echo "$me: done: $out" ;;
  130) echo "$me: interrupted; submit the same command again to continue $out" ;;
  *) echo "$me: the master exited with status $status; see its messages above and $log" >&2 ;;
esac
exit "$status"
