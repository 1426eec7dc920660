#!/usr/bin/env bash
# The ParaView test: installs Debian's paraview, python3-paraview and xvfb if missing (they are not
# needed by the default build or test suite, whose VtkReadsTheRun uses python3-vtk9), builds, and
# runs the tests labelled `paraview` (pvbatch reads a run's series and draws the full gel with
# tools/full_gel_figure.py under a virtual X display).
#   tools/paraview_check.sh [extra ctest args]        as root on Debian 12
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
"$here/tools/apt_ensure.sh" paraview_check paraview python3-paraview xvfb xauth
exec "$here/tools/test.sh" -L paraview "$@"
