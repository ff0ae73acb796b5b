#!/usr/bin/env bash
# Sets up footholds on a Debian (12+) machine and optionally runs something.
#   tools/setup.sh            install the Debian packages (if missing), configure, build
#   tools/setup.sh demo       ... then run the main job on a bundled sample
#   tools/setup.sh unit       ... then run the test suite (ctest) only
#   tools/setup.sh test       ... then the whole check: the test suite, the same suite built
#                             with ASan + UBSan, and each fuzzer for FOOTHOLDS_FUZZ_SECONDS
#                             (default 35) -- what CI runs
# Idempotent: packages already installed are not reinstalled; the build is incremental
# (and cached by ccache). Needs root (or sudo) only when packages are missing.
set -euo pipefail

action="${1:-build}"
case "$action" in build | demo | unit | test) ;; *)
  echo "usage: tools/setup.sh [build|demo|unit|test]" >&2
  exit 2
  ;;
esac

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${FOOTHOLDS_BUILD_DIR:-$root/build}"

packages=(
  build-essential cmake ninja-build ccache pkg-config
  libeigen3-dev libpcl-dev libopenmpi-dev liboctomap-dev libopencv-dev libcgal-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  nlohmann-json3-dev libyaml-cpp-dev libcli11-dev libfmt-dev libspdlog-dev libtbb-dev
  libpng-dev libdeflate-dev libfastcdr-dev liblzf-dev python3 libsqlite3-dev libzstd-dev liblz4-dev zlib1g-dev
  librosbag-storage-dev libsensor-msgs-dev libpcl-conversions-dev libtf2-dev libtf2-msgs-dev
  libnav-msgs-dev pybind11-dev python3-dev python3-numpy python3-pil python3-pytest
  libdart-dev  # footholds verify: the physics engine (DART 6)
  clang libclang-rt-14-dev
  slurm-wlm munge  # the tests' single-node Slurm cluster (tests/slurm)
)

# The tests read footholds' MCAP and pages with independent implementations run by Node
# (tests/mcap, tests/browser; Debian's nodejs and npm unless a Node is already installed) and
# load the atlas page in Debian's chromium.
if [ "$action" = unit ] || [ "$action" = test ]; then
  packages+=(chromium)  # the atlas page in a real browser (tests/browser, headless)
  command -v node >/dev/null || packages+=(nodejs)
  command -v npm >/dev/null || packages+=(npm)
fi

start=$SECONDS
# How long each stage took (CI budgets its time): "setup: <stage> took N s".
stage_done() { echo "setup: $1 took $((SECONDS - start)) s"; start=$SECONDS; }

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "setup: installing ${#missing[@]} Debian package(s): ${missing[*]}"
  sudo=""
  if [ "$(id -u)" -ne 0 ]; then
    command -v sudo >/dev/null || { echo "setup: run as root to install packages" >&2; exit 1; }
    sudo="sudo"
  fi
  export DEBIAN_FRONTEND=noninteractive
  $sudo apt-get update -q
  $sudo apt-get install -y -q --no-install-recommends "${missing[@]}"
  stage_done "installing packages"
fi

# The tests' Node packages, exactly as their package-lock.json pins them (from the npm
# registry; again only when a lock file changed).
if [ "$action" = unit ] || [ "$action" = test ]; then
  for d in "$root"/tests/mcap "$root"/tests/browser; do
    [ -f "$d/package-lock.json" ] || continue
    if ! cmp -s "$d/package-lock.json" "$d/node_modules/.footholds-installed" 2>/dev/null; then
      (cd "$d" && npm ci --no-audit --no-fund --loglevel=error)
      cp "$d/package-lock.json" "$d/node_modules/.footholds-installed"
    fi
  done
  stage_done "the tests' Node packages"
fi

jobs="$(nproc)"
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build "$build" -j "$jobs"
stage_done "the build"

case "$action" in
  demo)
    # The main job on a bundled real cloud: stairs recorded by a quadruped, a push along +x.
    out="$build/demo"
    "$build/tools/footholds" run "$root/datasets/real/ori_entrance_stairs_06.pcd" \
      --com 1.6,0.85,1.5 --vel 1.2,0,0 --sensor-origin -0.029,-0.006,0.988 --out "$out"
    echo "demo: the foothold map is $out/footholds.json; the reports are $out/report.png" \
      "(side view) and $out/topdown.png (top view)"
    ;;
  unit)
    ctest --test-dir "$build" --output-on-failure -j "$jobs"
    ;;
  test)
    ctest --test-dir "$build" --output-on-failure -j "$jobs"
    stage_done "the test suite"
    echo "setup: the test suite with AddressSanitizer + UndefinedBehaviorSanitizer"
    bash "$root/tools/sanitize.sh"
    stage_done "the sanitizer build and suite"
    echo "setup: fuzzing each harness for ${FOOTHOLDS_FUZZ_SECONDS:-35} s"
    bash "$root/tools/fuzz.sh" "${FOOTHOLDS_FUZZ_SECONDS:-35}"
    stage_done "the fuzzers"
    ;;
esac
