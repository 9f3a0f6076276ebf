#!/usr/bin/env bash
# Builds the Debian bookworm base image that docker/Dockerfile starts FROM,
# without any image registry: debootstrap a minimal root file system from the
# Debian mirror this machine already uses, then `docker import` it.
#
#   scripts/docker-base-image.sh            # builds sinew-base:bookworm unless it exists
#   scripts/docker-base-image.sh --force    # rebuilds it
#
# Environment: SINEW_BASE_IMAGE (default sinew-base:bookworm), DEBIAN_MIRROR
# (default: the first Debian mirror in /etc/apt/sources.list{,.d/*}, else
# http://deb.debian.org/debian). Needs root, docker and debootstrap (installs
# debootstrap with apt-get when it is missing).
set -euo pipefail

image="${SINEW_BASE_IMAGE:-sinew-base:bookworm}"
suite=bookworm
force=0
for arg in "$@"; do
  case "$arg" in
    --force) force=1 ;;
    -h|--help) sed -n '2,13p' "$0"; exit 0 ;;
    *) echo "docker-base-image: unknown argument: $arg" >&2; exit 2 ;;
  esac
done

if [ "$(id -u)" -ne 0 ]; then
  echo "docker-base-image: debootstrap needs root" >&2
  exit 1
fi
command -v docker >/dev/null || { echo "docker-base-image: docker is not installed" >&2; exit 1; }

if [ "$force" -eq 0 ] && docker image inspect "$image" >/dev/null 2>&1; then
  echo "docker-base-image: $image exists (use --force to rebuild)"
  exit 0
fi

# The mirror: the first Debian archive URI this machine's apt uses, in either
# the one-line format (deb URI suite ...) or deb822 (.sources: URIs: URI).
find_mirror() {
  local f
  for f in /etc/apt/sources.list /etc/apt/sources.list.d/*.list /etc/apt/sources.list.d/*.sources; do
    [ -r "$f" ] || continue
    awk '
      /^[[:space:]]*#/ { next }
      $1 == "deb" { for (i = 2; i <= NF; i++) if ($i ~ /^https?:\/\//) { print $i; exit } }
      $1 == "URIs:" { print $2; exit }
    ' "$f"
  done | grep -E '/debian/?$' | grep -v -- '-security' | head -n 1
}
mirror="${DEBIAN_MIRROR:-$(find_mirror || true)}"
mirror="${mirror:-http://deb.debian.org/debian}"
mirror="${mirror%/}"
security="${mirror%/debian}/debian-security"

if ! command -v debootstrap >/dev/null; then
  echo "docker-base-image: installing debootstrap"
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq debootstrap >/dev/null
fi

root="$(mktemp -d /tmp/sinew-base.XXXXXX)"
cleanup() { rm -rf "$root" "$root.log"; }
trap cleanup EXIT

echo "docker-base-image: debootstrap --variant=minbase $suite from $mirror"
debootstrap --variant=minbase "$suite" "$root" "$mirror" >"$root.log" 2>&1 || {
  echo "docker-base-image: debootstrap failed; its log:" >&2
  tail -n 30 "$root.log" >&2
  exit 1
}
rm -f "$root.log"

# Updates and security fixes come from the same host, as on this machine.
cat >"$root/etc/apt/sources.list" <<EOF
deb $mirror $suite main
deb $mirror $suite-updates main
deb $security $suite-security main
EOF
# Container hygiene: no recommends, no documentation, no package caches.
cat >"$root/etc/apt/apt.conf.d/90sinew" <<'EOF'
APT::Install-Recommends "false";
APT::Install-Suggests "false";
EOF
cat >"$root/etc/dpkg/dpkg.cfg.d/90sinew-nodoc" <<'EOF'
path-exclude /usr/share/doc/*
path-include /usr/share/doc/*/copyright
path-exclude /usr/share/man/*
path-exclude /usr/share/info/*
path-exclude /usr/share/locale/*
EOF
rm -rf "$root"/var/cache/apt/archives/*.deb "$root"/var/lib/apt/lists/* "$root"/usr/share/doc/*/changelog* \
  "$root"/usr/share/man/* "$root"/usr/share/info/*
: >"$root/etc/hostname"
# The host's resolver config would be baked in; docker supplies its own.
rm -f "$root/etc/resolv.conf"

echo "docker-base-image: importing as $image"
tar --numeric-owner -C "$root" -c . | docker import \
  --change 'ENV PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin' \
  --change 'ENV LANG=C.UTF-8' \
  --change 'CMD ["/bin/bash"]' \
  - "$image" >/dev/null
docker image ls "$image"
