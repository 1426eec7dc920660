#!/usr/bin/env bash
# cmake --install to a temporary prefix, then, as an unprivileged user (nobody, when this runs as
# root), the installed angio-run runs the installed configs/small.yaml with the installed
# services (which log their start, session and exit), --version answers, and the installed
# Python package reads the run's trace.
#   install_test.sh BUILD_DIR
set -euo pipefail
build="$1"
work="$(mktemp -d /tmp/angio-install-XXXXXX)"
trap 'rm -rf "$work"' EXIT
prefix="$work/prefix"
cmake --install "$build" --prefix "$prefix" > "$work/install.log"
chmod -R a+rX "$work"
as_user=()
if [ "$(id -u)" = 0 ]; then
  chown nobody "$work"
  as_user=(runuser -u nobody --)
fi
run() { "${as_user[@]}" env TMPDIR="$work" HOME="$work" PYTHONPATH="$prefix/share/angiocosim/python" "$@"; }
run "$prefix/bin/angio-run" --version | grep -q '^angio-run [0-9]'
run "$prefix/bin/angio-run" "$prefix/share/angiocosim/configs/small.yaml" -q --set "run.output_dir=$work/run"
grep -q '"status": "completed"' "$work/run/summary.json"
# Each service logs where it listened, its session and its exit (the run directory's logs).
for s in growth mechanics; do
  for line in "angio-$s: listening on ipc://" "angio-$s: session [0-9a-f]* opened" "angio-$s: shut down (run completed)"; do
    grep -q "$line" "$work/run/$s.log" || { echo "$s.log lacks '$line':"; cat "$work/run/$s.log"; exit 1; }
  done
done
run /usr/bin/python3 -c "
from angiocosim import trace, run
with trace.open('$work/run/trace.pb') as t:
    n = sum(1 for _ in t.records())
    assert t.complete and n > 0, t.problem
assert run.load('$work/run').status == 'completed'
print('installed run read back:', n, 'records')"
[ -x "$prefix/share/angiocosim/tools/study.py" ]
echo "install test: angio-run, the services, configs, tools and the Python package work from $prefix as ${as_user[2]:-$(id -un)}"
