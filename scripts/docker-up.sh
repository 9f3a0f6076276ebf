#!/usr/bin/env bash
# One command from a bare Debian machine to a finished run in containers:
# installs docker and docker-compose when missing, starts dockerd when it is
# not running, builds the base image and the sinew image, then runs
# docker/compose.yaml: a master on configs/quickstart.yaml and N workers.
#
#   scripts/docker-up.sh [N] [-- SINEW_RUN_ARGS...]
#   scripts/docker-up.sh 2 -- --generations 3 --set ga.population=20
#
# N (default 2) is the number of worker containers. Arguments after `--` go to
# `sinew run` (SINEW_ARGS in the compose file). The run directory lands in the
# repository's runs/ (or SINEW_RUNS_DIR). Other settings: see docker/compose.yaml.
# Environment: SINEW_IMAGE (sinew:latest), SINEW_NO_BUILD=1 (use the image as
# it is), SINEW_COMPOSE_PROJECT (sinew), DOCKERD_ARGS (--iptables=false; used
# only when this script starts dockerd itself).
set -euo pipefail

repo="$(cd "$(dirname "$0")/.." && pwd)"
cd "$repo"

workers=2
if [ $# -gt 0 ] && [ "$1" != "--" ]; then
  case "$1" in
    -h|--help) sed -n '2,15p' "$0"; exit 0 ;;
    *[!0-9]*|'') echo "docker-up: N must be a number of workers, got '$1'" >&2; exit 2 ;;
  esac
  workers="$1"
  shift
fi
if [ $# -gt 0 ]; then
  [ "$1" = "--" ] || { echo "docker-up: unexpected '$1' (sinew run arguments go after --)" >&2; exit 2; }
  shift
  # Quoted so that compose's shell-like split gives back the same words.
  SINEW_ARGS="$(printf '%q ' "$@")"
  export SINEW_ARGS
fi
export SINEW_IMAGE="${SINEW_IMAGE:-sinew:latest}"

say() { echo "docker-up: $*"; }
die() { echo "docker-up: $*" >&2; exit 1; }
elapsed() { echo "$(($(date +%s) - $1))s"; }

# --- docker and docker-compose -----------------------------------------------
missing=()
command -v dockerd >/dev/null || missing+=(docker.io)
command -v docker-compose >/dev/null || missing+=(docker-compose)
if [ ${#missing[@]} -gt 0 ]; then
  [ "$(id -u)" -eq 0 ] || die "needs ${missing[*]}: run as root or: sudo apt-get install -y ${missing[*]}"
  say "installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq "${missing[@]}" >/dev/null
fi

if ! docker info >/dev/null 2>&1; then
  [ "$(id -u)" -eq 0 ] || die "the docker daemon is not running (or you may not use it): sudo systemctl start docker"
  if [ -d /run/systemd/system ] && command -v systemctl >/dev/null; then
    say "starting docker with systemctl"
    systemctl start docker
  else
    log="${DOCKERD_LOG:-/tmp/dockerd.log}"
    say "starting dockerd ${DOCKERD_ARGS:---iptables=false} (log: $log)"
    # shellcheck disable=SC2086
    setsid dockerd ${DOCKERD_ARGS:---iptables=false} >"$log" 2>&1 </dev/null &
  fi
  for _ in $(seq 60); do
    docker info >/dev/null 2>&1 && break
    sleep 0.5
  done
  docker info >/dev/null 2>&1 || die "dockerd did not come up; see ${log:-journalctl -u docker}"
fi

# --- images ---------------------------------------------------------------------
t=$(date +%s)
scripts/docker-base-image.sh
say "base image ready ($(elapsed "$t"))"

if [ "${SINEW_NO_BUILD:-0}" != 1 ]; then
  t=$(date +%s)
  say "building $SINEW_IMAGE"
  docker build --network host -f docker/Dockerfile -t "$SINEW_IMAGE" . >/tmp/sinew-docker-build.log 2>&1 || {
    tail -n 40 /tmp/sinew-docker-build.log >&2
    die "image build failed; full log: /tmp/sinew-docker-build.log"
  }
  say "built $SINEW_IMAGE ($(elapsed "$t"); log: /tmp/sinew-docker-build.log)"
fi

# --- the run ---------------------------------------------------------------------
runs="${SINEW_RUNS_DIR:-$repo/runs}"
mkdir -p "$runs"
export SINEW_RUNS_DIR="$(cd "$runs" && pwd)"
# The master writes as you (also when this script runs under sudo).
export SINEW_UID="${SINEW_UID:-${SUDO_UID:-$(id -u)}}"
export SINEW_GID="${SINEW_GID:-${SUDO_GID:-$(id -g)}}"
if [ -n "${SUDO_UID:-}" ]; then chown "$SINEW_UID:$SINEW_GID" "$runs"; fi

compose=(docker-compose -f docker/compose.yaml -p "${SINEW_COMPOSE_PROJECT:-sinew}")
t=$(date +%s)
say "compose up: master + $workers worker(s)${SINEW_ARGS:+, sinew run $SINEW_ARGS}"
rc=0
"${compose[@]}" up --no-build --scale "worker=$workers" --exit-code-from master || rc=$?
"${compose[@]}" down --remove-orphans >/dev/null 2>&1 || true
say "compose run finished with exit code $rc ($(elapsed "$t")); results in $SINEW_RUNS_DIR"
exit "$rc"
