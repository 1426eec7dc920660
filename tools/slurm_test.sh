#!/usr/bin/env bash
# The Slurm study test: installs Debian's slurm-wlm and munge if missing (they are not needed by
# the default build or test suite), builds, and runs the tests labelled `slurm` (a single-node
# cluster started on loopback from a slurm.conf in a temporary folder; see docs/studies.md).
#   tools/slurm_test.sh [extra ctest args]        as root on Debian 12
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
missing=()
for p in slurm-wlm munge; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ "${#missing[@]}" -gt 0 ]; then
  echo "slurm_test: installing ${missing[*]}" >&2
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq && apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi
exec "$here/tools/test.sh" -L slurm "$@"
