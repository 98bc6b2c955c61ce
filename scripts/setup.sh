#!/usr/bin/env bash
# inspectmap set-up on Debian 12: install the missing apt packages, configure a
# Release build with ccache, build, then either run the built-in demo or the tests.
#
#   scripts/setup.sh demo    # install + build + run the main job on the built-in default
#   scripts/setup.sh test    # install + build + ctest
#   scripts/setup.sh build   # install + build only
#
# Environment: BUILD_DIR (default: build), JOBS (default: nproc),
#              INSPECTMAP_SKIP_APT=1 to skip the package step.
set -euo pipefail

mode="${1:-demo}"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"
build_dir="${BUILD_DIR:-build}"
jobs="${JOBS:-$(nproc)}"

packages=(
  cmake ninja-build g++ pkg-config ccache
  libeigen3-dev libopencv-dev libopencv-contrib-dev libceres-dev libpcl-dev
  liboctomap-dev libgeographiclib-dev libyaml-cpp-dev libgtest-dev libgmock-dev
  libbenchmark-dev libcli11-dev libspdlog-dev libfmt-dev nlohmann-json3-dev libtbb-dev
  colmap python3-numpy python3-matplotlib
)

install_packages() {
  [ "${INSPECTMAP_SKIP_APT:-0}" = 1 ] && return 0
  local missing=()
  for p in "${packages[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  [ ${#missing[@]} -eq 0 ] && { echo "setup: all ${#packages[@]} Debian packages present"; return 0; }
  echo "setup: installing ${missing[*]}"
  local sudo=""
  [ "$(id -u)" -ne 0 ] && sudo="sudo"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
}

build() {
  export CCACHE_DIR="${CCACHE_DIR:-$HOME/.cache/ccache}"
  # Relative paths in the cache key, so a fresh clone elsewhere reuses the cache.
  export CCACHE_BASEDIR="$here" CCACHE_NOHASHDIR=1
  ccache --max-size=5G >/dev/null 2>&1 || true
  local tests=ON
  cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=Release \
        -DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DINSPECTMAP_BUILD_TESTS=$tests
  cmake --build "$build_dir" -j "$jobs"
}

install_packages
build
case "$mode" in
  build) ;;
  demo)
    # The built-in default: simulate 8 s of a ground robot inspecting the corridor
    # (camera, depth, IMU, wheels, ground truth in the inspection-run layout), then
    # summarise it. INSPECTMAP_DEMO_DATA=PATH summarises a recorded data set instead.
    if [ -n "${INSPECTMAP_DEMO_DATA:-}" ]; then
      data="$INSPECTMAP_DEMO_DATA"
    else
      data="$here/runs/demo"
      echo
      echo "setup: running  inspectmap simulate --scenario configs/sim/corridor_robot.yaml --duration 8 --out $data --force"
      "$build_dir/tools/inspectmap" simulate --scenario configs/sim/corridor_robot.yaml \
          --duration 8 --out "$data" --force
    fi
    echo
    echo "setup: running  inspectmap info $data"
    "$build_dir/tools/inspectmap" info "$data"
    ;;
  test)
    ctest --test-dir "$build_dir" --output-on-failure -j "$jobs" -LE heavy
    ;;
  *) echo "usage: scripts/setup.sh demo|test|build" >&2; exit 2 ;;
esac
