#!/usr/bin/env bash
# The Slurm study test: installs Debian's slurm-wlm and munge if missing (they are not needed by
# the default build or test suite), builds, and runs the tests labelled `slurm` (a single-node
# cluster started on loopback from a slurm.conf in a temporary folder; see docs/studies.md).
#   tools/slurm_test.sh [extra ctest args]        as root on Debian 12
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$here/tools/apt_ensure.sh" slurm_test slurm-wlm munge
exec "$here/tools/test.sh" -L slurm "$@"
