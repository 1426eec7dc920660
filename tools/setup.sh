#!/usr/bin/env bash
# Installs every Debian 12 package angiocosim needs and configures + builds it.
# Idempotent: re-running only rebuilds what changed. Quiet on success, loud on failure.
#   tools/setup.sh [BUILD_DIR] [extra cmake args...]
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$here/build}"; shift || true

packages=(
  build-essential cmake pkg-config git
  libeigen3-dev libzmq3-dev cppzmq-dev libprotobuf-dev protobuf-compiler
  libsuitesparse-dev libyaml-cpp-dev libgtest-dev libgmock-dev libbenchmark-dev
  libcli11-dev nlohmann-json3-dev zlib1g-dev libtinyxml2-dev
  libopenblas0-serial  # CHOLMOD's dense kernels: becomes the libblas.so.3 / liblapack.so.3 alternative
  python3 python3-matplotlib python3-numpy python3-yaml python3-scipy python3-protobuf python3-vtk9 ccache
  snakemake  # runs studies (tools/study.py); the default test suite runs studies
)

"$here/tools/apt_ensure.sh" setup "${packages[@]}"

jobs="$(nproc 2>/dev/null || echo 2)"
mkdir -p "$build"
echo "setup: building in $build (log: $build/setup.log)" >&2
cmake -S "$here" -B "$build" -DCMAKE_BUILD_TYPE="${ANGIO_BUILD_TYPE:-Release}" "$@" >"$build/setup.log" 2>&1 \
  || { cat "$build/setup.log" >&2; echo "setup: cmake configure failed" >&2; exit 1; }
cmake --build "$build" -j "$jobs" >>"$build/setup.log" 2>&1 \
  || { grep -E "error|Error" -A3 "$build/setup.log" | head -n 60 >&2; echo "setup: build failed (full log: $build/setup.log)" >&2; exit 1; }
echo "setup: built in $build" >&2
