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
  libdeflate-dev
  librosbag-storage-dev libstd-msgs-dev libgeometry-msgs-dev libsensor-msgs-dev
  libnav-msgs-dev libtf2-msgs-dev libsqlite3-dev libzstd-dev liblz4-dev libbz2-dev
  libroslz4-dev snakemake slurm-wlm munge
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
    # The built-in demo (pipelines/demo.yaml): simulate a ground robot inspecting the
    # corridor with an RGB-D camera, track it, export the map in every format, evaluate
    # it against the exact ground truth and write one HTML report, in runs/demo/.
    # INSPECTMAP_DEMO_DATA=PATH summarises a recorded data set instead.
    if [ -n "${INSPECTMAP_DEMO_DATA:-}" ]; then
      echo
      echo "setup: running  inspectmap info $INSPECTMAP_DEMO_DATA"
      "$build_dir/tools/inspectmap" info "$INSPECTMAP_DEMO_DATA"
    else
      echo
      echo "setup: running  inspectmap run pipelines/demo.yaml --out runs/demo --force"
      "$build_dir/tools/inspectmap" run pipelines/demo.yaml --out runs/demo --force
      echo
      echo "setup: the report is $here/runs/demo/report/index.html (open it in a browser)"
    fi
    ;;
  test)
    ctest --test-dir "$build_dir" --output-on-failure -j "$jobs" -LE heavy
    ;;
  *) echo "usage: scripts/setup.sh demo|test|build" >&2; exit 2 ;;
esac
