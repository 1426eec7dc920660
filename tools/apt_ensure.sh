#!/usr/bin/env bash
# Installs the Debian packages given that are not installed yet, quietly; on failure prints
# apt-get's log and exits 1. Shared by setup.sh and the optional checks (Slurm, ParaView).
#   tools/apt_ensure.sh WHO PACKAGE...        (WHO prefixes the messages: "setup", ...)
set -euo pipefail
who="$1"; shift
missing=()
for p in "$@"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ "${#missing[@]}" -eq 0 ] && exit 0
echo "$who: installing ${missing[*]}" >&2
export DEBIAN_FRONTEND=noninteractive
log="$(mktemp)"
if ! { apt-get update -qq && apt-get install -y -qq --no-install-recommends "${missing[@]}"; } >"$log" 2>&1; then
  cat "$log" >&2; echo "$who: apt-get failed (log above)" >&2; rm -f "$log"; exit 1
fi
rm -f "$log"
