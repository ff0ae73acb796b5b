#!/usr/bin/env bash
# Builds the whole test suite with AddressSanitizer and UndefinedBehaviorSanitizer (clang) in
# build-asan/ (the build tools/fuzz.sh uses too: tools/asan_build.sh) and runs it. Any
# sanitizer report fails the run (the packaging tests run in the plain suite only).
#   tools/sanitize.sh
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${FOOTHOLDS_ASAN_BUILD_DIR:-$root/build-asan}"
source "$root/tools/asan_build.sh"
asan_configure "$root" "$build"
cmake --build "$build" -j "$(nproc)"
export LSAN_OPTIONS="suppressions=$root/tests/fuzz/lsan.supp:print_suppressions=0"
# The packaging tests (install.*, repo.*) build and configure other projects: they check no
# code of ours under the sanitizers, and the plain suite runs them.
ctest --test-dir "$build" --output-on-failure -j "$(nproc)" --timeout 600 -E '^(install|repo)\.'

