#!/usr/bin/env bash
# Sourced by tools/sanitize.sh and tools/fuzz.sh: configures the one sanitizer build they share
# (clang, AddressSanitizer + UndefinedBehaviorSanitizer, libFuzzer coverage), in build-asan/:
# the test suite and the libFuzzer harnesses, so that CI compiles the libraries once for both.
#   asan_configure ROOT BUILD
# Eigen stops trusting malloc's alignment under ASan; Debian's PCL (not instrumented) does, and
# the two would free each other's Eigen-aligned blocks with different schemes.
# The cloud commands are linked into the binary (FOOTHOLDS_CLOUD_MODULE=OFF): LeakSanitizer
# crashes on the thread-local storage of libraries loaded with dlopen (its DTLS tracking).
# -O1 -g1: line tables are all a report needs, and full debug information of the PCL and CGAL
# templates would double the build.
asan_configure() {
  local root="$1" build="$2"
  # An older build-asan/ made with gcc: start its configuration afresh (CMake keeps the compiler).
  if [ -f "$build/CMakeCache.txt" ] && ! grep -q '^CMAKE_CXX_COMPILER:.*clang' "$build/CMakeCache.txt"; then
    rm -rf "$build/CMakeCache.txt" "$build/CMakeFiles"
  fi
  local flags="-fsanitize=address,undefined,fuzzer-no-link -fno-sanitize-recover=undefined"
  flags+=" -fno-omit-frame-pointer -DEIGEN_MALLOC_ALREADY_ALIGNED=1"
  CC=clang CXX=clang++ cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" \
    -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" \
    -DFOOTHOLDS_BUILD_BENCHMARKS=OFF -DFOOTHOLDS_BUILD_FUZZERS=ON -DFOOTHOLDS_CLOUD_MODULE=OFF \
    -DFOOTHOLDS_WITH_PYTHON=OFF \
    -DCMAKE_C_FLAGS="$flags" -DCMAKE_CXX_FLAGS="$flags" \
    -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" \
    -DCMAKE_MODULE_LINKER_FLAGS="-fsanitize=address,undefined" \
    -DCMAKE_SHARED_LINKER_FLAGS="-fsanitize=address,undefined" >/dev/null
}
export ASAN_OPTIONS="detect_leaks=1:detect_odr_violation=0:abort_on_error=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
