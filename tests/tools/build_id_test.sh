#!/bin/sh
# cmake/BuildId.cmake on a scratch git repository: a clean commit gives VERSION+REV-TYPE, an edit
# adds -dirty.<hash>, a different edit of the same commit a different hash, an untracked file
# counts, committing makes it clean again, and an unchanged tree leaves the header untouched
# (no rebuild). Usage: build_id_test.sh SOURCE_DIR
set -eu
script="$1/cmake/BuildId.cmake"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
repo="$work/repo"
mkdir "$repo"
git -C "$repo" init -q
git -C "$repo" config user.email t@example.invalid
git -C "$repo" config user.name test
echo one > "$repo/a.txt"
git -C "$repo" add a.txt
git -C "$repo" commit -qm first
id() {
  cmake -DSOURCE_DIR="$repo" -DOUTPUT="$work/id.hpp" -DVERSION=9.9 -DBUILD_TYPE=T -P "$script"
  sed -n 's/^#define ANGIO_BUILD_ID "\(.*\)"$/\1/p' "$work/id.hpp"
}
fail() { echo "build_id_test: $*" >&2; exit 1; }
rev=$(git -C "$repo" rev-parse --short HEAD)
clean=$(id)
[ "$clean" = "9.9+$rev-T" ] || fail "clean tree gave '$clean', want 9.9+$rev-T"
stamp=$(stat -c %Y.%N "$work/id.hpp" 2>/dev/null || stat -c %Y "$work/id.hpp")
sleep 1
[ "$(id)" = "$clean" ] || fail "unchanged tree changed the id"
[ "$(stat -c %Y.%N "$work/id.hpp" 2>/dev/null || stat -c %Y "$work/id.hpp")" = "$stamp" ] || fail "unchanged id rewrote the header"
echo two > "$repo/a.txt"
edit1=$(id)
case "$edit1" in "9.9+$rev-dirty."????????"-T") ;; *) fail "edited tree gave '$edit1'";; esac
echo three > "$repo/a.txt"
edit2=$(id)
[ "$edit2" != "$edit1" ] || fail "two different edits gave one id: $edit1"
echo one > "$repo/a.txt"
[ "$(id)" = "$clean" ] || fail "reverting the edit did not give the clean id back"
echo new > "$repo/b.txt"
untracked=$(id)
[ "$untracked" != "$clean" ] || fail "an untracked file did not change the id"
git -C "$repo" add b.txt
git -C "$repo" commit -qm second
rev2=$(git -C "$repo" rev-parse --short HEAD)
[ "$(id)" = "9.9+$rev2-T" ] || fail "after the commit: '$(id)'"
rm -rf "$repo/.git"
[ "$(id)" = "9.9+unknown-T" ] || fail "without git: '$(id)'"
echo "build_id_test: ok ($clean, $edit1, $edit2)"
