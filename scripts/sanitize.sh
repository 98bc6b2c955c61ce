#!/usr/bin/env bash
# The test suite under AddressSanitizer + UndefinedBehaviorSanitizer (issue 22,
# docs/reliability.md): builds BUILD_DIR (default build-asan) with
# -DINSPECTMAP_SANITIZE=address,undefined (gcc, ccache) and runs ctest there.
#
#   scripts/sanitize.sh            # the whole suite (as scripts/setup.sh test: -LE heavy)
#   scripts/sanitize.sh reduced    # the parsers, geometry and fuzz replays only (CI)
#
# Any sanitizer report stops its test with a non-zero exit (halt_on_error), so a clean
# run is one where every test passes. Environment: BUILD_DIR, JOBS (default nproc).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"
mode="${1:-full}"
build_dir="${BUILD_DIR:-build-asan}"
jobs="${JOBS:-$(nproc)}"
export CCACHE_DIR="${CCACHE_DIR:-$HOME/.cache/ccache}" CCACHE_BASEDIR="$here" CCACHE_NOHASHDIR=1
cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER_LAUNCHER=ccache \
      -DINSPECTMAP_SANITIZE=address,undefined -DINSPECTMAP_BUILD_BENCHMARKS=OFF >/dev/null
# Leaks are checked (LeakSanitizer is part of ASan); suppressions for third-party
# libraries' one-time allocations are in scripts/lsan.supp.
export ASAN_OPTIONS="halt_on_error=1:detect_leaks=1:abort_on_error=0:detect_stack_use_after_return=0"
export LSAN_OPTIONS="suppressions=$here/scripts/lsan.supp:print_suppressions=0"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
case "$mode" in
  full)
    cmake --build "$build_dir" -j "$jobs"
    ctest --test-dir "$build_dir" --output-on-failure -j "$jobs" -LE heavy --timeout 1500
    ;;
  reduced)
    targets=(test_util_atomic_file test_util_options test_util_text_file test_util_time test_io_dataset
             test_io_trajectory test_sensors_calibration test_sensors_camera test_map_map test_geometry_se3
             test_place_vocabulary test_pipeline_pipeline test_sim_mesh test_sim_world test_util_run_summary
             test_io_reader_bad_input test_io_trajectory_bad_input test_sensors_sensor_yaml_bad_input
             test_sim_mesh_bad_input test_place_vocabulary_bad_input fuzz_trajectory fuzz_asl_csv fuzz_calibration
             fuzz_dataset fuzz_map fuzz_vocabulary fuzz_mesh fuzz_pipeline fuzz_scenario fuzz_bag test_bag_bag)
    cmake --build "$build_dir" -j "$jobs" --target "${targets[@]}"
    ctest --test-dir "$build_dir" --output-on-failure -j "$jobs" \
          -R '^(util/(atomic_file|options|text_file|time|run_summary)|io/(dataset|trajectory|reader_bad_input|trajectory_bad_input)|sensors/(calibration|camera|sensor_yaml_bad_input)|map/map|geometry/se3|place/(vocabulary|vocabulary_bad_input)|pipeline/pipeline|sim/(mesh|world|mesh_bad_input)|bag/bag|fuzz/.*)$'
    ;;
  *) echo "usage: scripts/sanitize.sh [full|reduced]" >&2; exit 2 ;;
esac
