#!/usr/bin/env bash
# The ParaView test: builds (tools/setup.sh), installs Debian's paraview, python3-paraview and
# xvfb if missing, and runs the tests labelled `paraview` (pvbatch reads a run's series and draws
# the full gel with tools/full_gel_figure.py under a virtual X display). In Debian 12
# python3-paraview and python3-vtk9 conflict (installing one removes the other), so this swaps
# python3-vtk9 out for the run and puts it back at the end: the default suite's VtkReadsTheRun
# needs it, and tools/setup.sh would swap it back anyway.
#   tools/paraview_check.sh [extra ctest args]        as root on Debian 12
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="$here/build"
"$here/tools/setup.sh" "$build"
trap '"$here/tools/apt_ensure.sh" paraview_check python3-vtk9' EXIT
"$here/tools/apt_ensure.sh" paraview_check paraview python3-paraview xvfb xauth
ctest --test-dir "$build" --output-on-failure -L paraview "$@"
