#!/usr/bin/env bash
# Builds the libFuzzer harnesses (clang, ASan + UBSan, in build-asan/, the build of
# tools/sanitize.sh: tools/asan_build.sh) and runs each for SECONDS (default 60)
# on a copy of its seed corpus (tests/fuzz/corpus/<harness>), two at a time. Any crash, hang
# (over 10 s for one input), leak or sanitizer report fails; the input is kept in
# build-asan/artifacts/ and should be added to the corpus once fixed.
#   tools/fuzz.sh [SECONDS]
set -euo pipefail
secs="${1:-60}"
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${FOOTHOLDS_FUZZ_BUILD_DIR:-${FOOTHOLDS_ASAN_BUILD_DIR:-$root/build-asan}}"
source "$root/tools/asan_build.sh"
asan_configure "$root" "$build"
harnesses=(${FOOTHOLDS_FUZZ_HARNESSES:-capture_problem config pcd ply solver edges mcap cdr octomap ros1_cloud manifest rosbag2})
cmake --build "$build" -j "$(nproc)" --target "${harnesses[@]/#/fuzz_}"

export LSAN_OPTIONS="suppressions=$root/tests/fuzz/lsan.supp:print_suppressions=0"
mkdir -p "$build/artifacts" "$build/logs"
fuzz_one() {
  local h="$1" work="$build/corpus/$1"
  rm -rf "$work" && mkdir -p "$work" && cp "$root/tests/fuzz/corpus/$h/"* "$work/"
  # A fixed seed makes a run reproducible: CI explores the inputs a developer ran, not new ones.
  if "$build/tests/fuzz/fuzz_$h" "$work" -seed="${FOOTHOLDS_FUZZ_SEED:-1}" -max_total_time="$secs" \
      -timeout=10 -rss_limit_mb=2048 \
      -artifact_prefix="$build/artifacts/$h-" -print_final_stats=1 >"$build/logs/$h.log" 2>&1; then
    echo "fuzz: $h: $(grep -m1 -o 'stat::number_of_executed_units: *[0-9]*' "$build/logs/$h.log" \
      | grep -o '[0-9]*$') inputs in ${secs} s, no failure"
  else
    echo "fuzz: $h: FAILED (log: $build/logs/$h.log)"
    tail -n 30 "$build/logs/$h.log"
    return 1
  fi
}
status=0
for ((i = 0; i < ${#harnesses[@]}; i += 2)); do
  pids=()
  for h in "${harnesses[@]:i:2}"; do fuzz_one "$h" & pids+=($!); done
  for p in "${pids[@]}"; do wait "$p" || status=1; done
done
exit $status
