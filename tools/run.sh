#!/usr/bin/env bash
# Sets up (packages + build) and runs the main job: the default LAC simulation of the paper,
# spawning both services locally. Extra arguments go to angio-run (e.g. --set run.seed=2).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$here/tools/setup.sh" "$here/build"
exec "$here/build/bin/angio-run" "$here/configs/lac.yaml" "$@"
