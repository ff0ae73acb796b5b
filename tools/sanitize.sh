#!/usr/bin/env bash
# Builds the whole test suite with AddressSanitizer and UndefinedBehaviorSanitizer (gcc) in
# build-asan/ and runs it. Any sanitizer report fails the run.
#   tools/sanitize.sh
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${FOOTHOLDS_ASAN_BUILD_DIR:-$root/build-asan}"
# Eigen stops trusting malloc's alignment under ASan; Debian's PCL (not instrumented) does, and the
# two would free each other's Eigen-aligned blocks with different schemes.
# The cloud commands are linked into the binary (FOOTHOLDS_CLOUD_MODULE=OFF): LeakSanitizer
# crashes on the thread-local storage of libraries loaded with dlopen (its DTLS tracking).
flags="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -DEIGEN_MALLOC_ALREADY_ALIGNED=1"
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DFOOTHOLDS_BUILD_BENCHMARKS=OFF -DCMAKE_C_FLAGS="$flags" -DCMAKE_CXX_FLAGS="$flags" \
  -DFOOTHOLDS_CLOUD_MODULE=OFF \
  -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" \
  -DCMAKE_MODULE_LINKER_FLAGS="-fsanitize=address,undefined" >/dev/null
cmake --build "$build" -j "$(nproc)"
export ASAN_OPTIONS="detect_leaks=1:detect_odr_violation=0:abort_on_error=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
export LSAN_OPTIONS="suppressions=$root/tests/fuzz/lsan.supp:print_suppressions=0"
ctest --test-dir "$build" --output-on-failure -j "$(nproc)" --timeout 600
