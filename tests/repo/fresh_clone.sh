#!/usr/bin/env bash
# A fresh clone configures on its own: the repository is cloned into an empty temporary
# folder and configured there (with tests), which fails if anything the build or the tests'
# configuration needs is not in the repository (the datasets are checked at configure time).
#   tests/repo/fresh_clone.sh SOURCE_DIR
set -euo pipefail
src="$1"
if ! git -C "$src" rev-parse --is-inside-work-tree >/dev/null 2>&1; then
  echo "not a git checkout: nothing to check"; exit 0
fi
tmp="$(mktemp -d /tmp/footholds_clone_XXXXXX)"
trap 'rm -rf "$tmp"' EXIT
git clone --quiet --local "$src" "$tmp/repo"
# Nothing beside the clone: it sits alone in its folder.
[ "$(ls -A "$tmp")" = "repo" ]
if ! cmake -S "$tmp/repo" -B "$tmp/build" -G Ninja -DFOOTHOLDS_BUILD_BENCHMARKS=OFF \
     >"$tmp/configure.log" 2>&1; then
  cat "$tmp/configure.log" >&2
  echo "FAIL: a fresh clone of the repository does not configure" >&2
  exit 1
fi
echo "ok: a fresh clone configures in an empty folder"
