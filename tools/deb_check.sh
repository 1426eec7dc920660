#!/usr/bin/env bash
# Builds the Debian package of a configured and built tree (CPack, see CMakeLists.txt), installs it
# with apt (which pulls in its dependencies), runs configs/small.yaml from the installed tree as an
# unprivileged user, and removes the package again. Needs root; the clean-room check runs it.
#   tools/deb_check.sh [BUILD_DIR]
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$here/build}"
# CPack's DEB generator with SHLIBDEPS needs file(1) and dpkg-shlibdeps (dpkg-dev); a minimal
# Debian has neither.
"$here/tools/apt_ensure.sh" deb file dpkg-dev
(cd "$build" && cpack -G DEB >cpack.log 2>&1) || { cat "$build/cpack.log" >&2; echo "deb: cpack failed" >&2; exit 1; }
deb="$(ls -t "$build"/angiocosim_*.deb | head -n 1)"
echo "deb: built $(basename "$deb") ($(du -h "$deb" | cut -f1))" >&2
export DEBIAN_FRONTEND=noninteractive
apt-get install -y -qq "$deb" >"$build/deb-install.log" 2>&1 || { cat "$build/deb-install.log" >&2; exit 1; }
trap 'apt-get remove -y -qq angiocosim >/dev/null 2>&1 || true' EXIT
out="$(mktemp -d)"; chmod 777 "$out"
runuser -u nobody -- /usr/bin/angio-run /usr/share/angiocosim/configs/small.yaml -q \
  --set run.output_dir="$out/run" --set run.end_time=2
grep -q '"status": "completed"' "$out/run/summary.json" || { echo "deb: the installed angio-run did not complete" >&2; exit 1; }
/usr/bin/angio-run --version
echo "deb: installed, ran configs/small.yaml as nobody, removed" >&2
rm -rf "$out"
