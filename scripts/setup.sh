#!/usr/bin/env bash
# Installs the Debian/Ubuntu packages Sinew builds and runs with, and the
# report's browser libraries (npm ci in web/). Safe to run again: it only
# calls apt-get when a package is missing, and npm when web/package-lock.json
# changed. --with-browser adds Debian's chromium, for the report's browser test;
# --with-slurm adds slurm-wlm and munge, for the Slurm test (tests/slurm/).
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(
  build-essential cmake ninja-build pkg-config git
  libode-dev libeigen3-dev libzmq3-dev cppzmq-dev libsodium-dev
  libprotobuf-dev protobuf-compiler libspdlog-dev libfmt-dev libyaml-cpp-dev libcli11-dev
  libboost-dev
  libgtest-dev libgmock-dev libbenchmark-dev clang-format
  nlohmann-json3-dev libcpp-httplib-dev
  iproute2 nftables
  python3
  pybind11-dev python3-dev python3-pandas python3-yaml python3-pytest python3-matplotlib
  liburdfdom-dev
)
for option in "$@"; do
  case $option in
    --with-browser) packages+=(chromium) ;;
    --with-slurm) packages+=(slurm-wlm munge) ;;
    *) echo "setup: unknown option $option (--with-browser, --with-slurm)" >&2; exit 2 ;;
  esac
done

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

# Node and npm (any install of them will do, Debian's by default).
if ! command -v npm >/dev/null; then
  missing+=(nodejs npm)
fi

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#packages[@]} packages are installed"
else
  sudo=()
  if [ "$(id -u)" -ne 0 ]; then
    command -v sudo >/dev/null || { echo "setup: need root or sudo to install: ${missing[*]}" >&2; exit 1; }
    sudo=(sudo)
  fi
  echo "setup: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  "${sudo[@]}" apt-get update -qq
  "${sudo[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# The report's libraries, pinned by web/package-lock.json (docs/report.md).
lock_sum=$(sha256sum web/package-lock.json | cut -d' ' -f1)
if [ "$(cat web/node_modules/.sinew-lock 2>/dev/null)" = "$lock_sum" ]; then
  echo "setup: web/node_modules matches web/package-lock.json"
else
  echo "setup: npm ci in web/"
  (cd web && npm ci --no-audit --no-fund --loglevel=error)
  echo "$lock_sum" > web/node_modules/.sinew-lock
fi
