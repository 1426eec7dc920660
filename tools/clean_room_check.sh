#!/usr/bin/env bash
# Proves the README's commands on a clean Debian 12: makes a fresh minimal chroot with
# debootstrap, clones this repository into it (committed state only) and runs the README's test
# command (or the run command with --run) inside, with nothing else installed; after the tests
# it builds, installs, runs and removes the Debian package (tools/deb_check.sh).
#   tools/clean_room_check.sh [--run] [CHROOT_DIR]
# Needs root, debootstrap and access to the Debian package mirror configured for apt.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
what=test
if [ "${1:-}" = "--run" ]; then what=run; shift; fi
root="${1:-/var/tmp/angio-clean-room}"
mirror="$(awk '/^URIs:/ {print $2; exit}' /etc/apt/sources.list.d/debian.sources 2>/dev/null || true)"
mirror="${mirror:-$(awk '/^deb / {print $2; exit}' /etc/apt/sources.list 2>/dev/null)}"

command -v debootstrap >/dev/null || DEBIAN_FRONTEND=noninteractive apt-get install -y -qq debootstrap >/dev/null
if [ ! -x "$root/bin/bash" ]; then
  echo "clean-room: debootstrap bookworm into $root" >&2
  debootstrap --variant=minbase bookworm "$root" "$mirror" >"$root.debootstrap.log" 2>&1 \
    || { tail -20 "$root.debootstrap.log" >&2; exit 1; }
fi
cleanup() { for m in dev/pts dev proc sys tmp; do umount -l "$root/$m" 2>/dev/null || true; done; }
trap cleanup EXIT
mount -t proc proc "$root/proc"; mount --rbind /sys "$root/sys"; mount --rbind /dev "$root/dev"
mount -t tmpfs tmpfs "$root/tmp"
cp /etc/resolv.conf "$root/etc/resolv.conf"
rm -rf "$root/src"; mkdir -p "$root/src"
git clone -q "$here" "$root/src/angiocosim"
# git is what a user clones with; the chroot gets only what the project's own scripts install.
chroot "$root" /usr/bin/env -i PATH=/usr/sbin:/usr/bin:/sbin:/bin HOME=/root CI=true bash -c \
  "cd /src/angiocosim && tools/$what.sh && if [ $what = test ]; then tools/deb_check.sh; fi"
