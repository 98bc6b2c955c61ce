#!/usr/bin/env bash
# Fuzz every parser with libFuzzer (issue 22, docs/reliability.md).
#
#   scripts/fuzz.sh [SECONDS_PER_TARGET] [TARGET...]     # default 300 s, every target
#
# Builds build-fuzz with clang-14 (-DINSPECTMAP_FUZZ=ON: ASan + UBSan + libFuzzer), seeds
# each target's corpus with the real files of ../shared/data and the configs of this
# tree (plus test/fuzz/corpus/<target>/), runs the targets one after another for the
# given time each, and writes reports/fuzz/results.md/.csv. Every crash, hang, leak or
# out-of-memory input found is copied into test/fuzz/corpus/<target>/ as a regression
# input, which the ordinary test run (ctest fuzz/<target>) replays.
# Environment: BUILD_DIR (default build-fuzz), FUZZ_WORK (default /tmp/inspectmap-fuzz),
# INSPECTMAP_SHARED_DATA (default ../shared/data), FUZZ_JOBS (parallel targets, default 1),
# FUZZ_CORPUS_FROM (an earlier run's corpus folder to start from), FUZZ_REPORT (default
# reports/fuzz/results: where the .md and .csv go).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"
seconds="${1:-300}"
shift || true
targets=("$@")
[ ${#targets[@]} -eq 0 ] && targets=(trajectory asl_csv calibration dataset map vocabulary mesh pipeline scenario bag)
build_dir="${BUILD_DIR:-build-fuzz}"
work="${FUZZ_WORK:-/tmp/inspectmap-fuzz}"
data="${INSPECTMAP_SHARED_DATA:-$here/../shared/data}"
jobs="${FUZZ_JOBS:-1}"

if ! command -v clang++-14 >/dev/null || ! ls /usr/lib/llvm-14/lib/clang/*/lib/linux/libclang_rt.fuzzer-x86_64.a >/dev/null 2>&1; then
  echo "fuzz: installing clang-14 and libfuzzer-14-dev"
  sudo=""; [ "$(id -u)" -ne 0 ] && sudo="sudo"
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends clang-14 libfuzzer-14-dev
fi
export CCACHE_DIR="${CCACHE_DIR:-$HOME/.cache/ccache}" CCACHE_BASEDIR="$here" CCACHE_NOHASHDIR=1
CC=clang-14 CXX=clang++-14 cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DINSPECTMAP_FUZZ=ON -DINSPECTMAP_BUILD_BENCHMARKS=OFF >/dev/null
cmake --build "$build_dir" -j "$(nproc)" --target fuzz_targets
fuzz_bin="$(cd "$build_dir" && pwd)/test/fuzz"

# Seeds: the committed corpus, then the real files (each prefixed with the selector
# byte the target reads first, where it has one).
rm -rf "$work"
mkdir -p "$work"
seed() {  # seed TARGET SELECTOR_BYTE(-1: none) FILE...
  local t="$1" sel="$2"
  shift 2
  mkdir -p "$work/corpus/$t"
  for f in "$@"; do
    [ -f "$f" ] || continue
    local out="$work/corpus/$t/seed-$(printf '%s' "$f" | sha1sum | cut -c1-12)-$sel"
    # At most 64 KiB of each file: the fuzzer mutates the beginning of large files.
    if [ "$sel" -ge 0 ]; then
      { printf "\\x$(printf '%02x' "$sel")"; head -c 65536 "$f"; } > "$out"
    else
      head -c 65536 "$f" > "$out"
    fi
  done
}
for t in "${targets[@]}"; do
  mkdir -p "$work/corpus/$t"
  [ -d "test/fuzz/corpus/$t" ] && cp test/fuzz/corpus/$t/* "$work/corpus/$t/" 2>/dev/null || true
  # A corpus grown by an earlier run (its FUZZ_WORK/corpus), to go on from there.
  [ -n "${FUZZ_CORPUS_FROM:-}" ] && [ -d "$FUZZ_CORPUS_FROM/$t" ] && cp "$FUZZ_CORPUS_FROM/$t"/* "$work/corpus/$t/" 2>/dev/null || true
done
tum="$data/tum/rgbd_dataset_freiburg1_xyz"
euroc="$data/euroc/V1_01_easy_first95/mav0"
kitti="$data/kitti/07_first160"
seed trajectory 0 "$tum/groundtruth.txt" "$data"/baselines/orbslam3/*/*.txt
seed trajectory 1 "$euroc/state_groundtruth_estimate0/data.csv"
seed trajectory 2 "$tum/groundtruth.txt"
seed trajectory 3 "$euroc/state_groundtruth_estimate0/data.csv"
seed trajectory 4 "$kitti"/poses_*.txt
seed bag -1 "$data/rosbag/tf_example.bag"
seed asl_csv 0 "$euroc/imu0/data.csv"
seed asl_csv 2 "$euroc/cam0/data.csv"
seed calibration 0 "$euroc/cam0/sensor.yaml" "$euroc/cam1/sensor.yaml"
seed calibration 1 "$euroc/imu0/sensor.yaml"
seed calibration 4 configs/tum/*.yaml configs/rigs/*.yaml
seed calibration 5 "$kitti/calib.txt"
seed dataset 0 "$tum/rgb.txt"
seed dataset 1 "$tum/depth.txt"
seed dataset 2 "$tum/groundtruth.txt"
seed dataset 3 "$euroc/cam0/data.csv"
seed dataset 4 "$euroc/cam0/sensor.yaml"
seed dataset 5 "$euroc/imu0/data.csv"
seed dataset 6 "$euroc/imu0/sensor.yaml"
seed dataset 7 "$euroc/state_groundtruth_estimate0/data.csv"
seed dataset 8 "$kitti/times.txt"
seed dataset 9 "$kitti/calib.txt"
# A unit cube as OBJ, ASCII PLY and binary PLY.
mkdir -p "$work/mesh"
printf 'v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\nvt 0 0\nvn 0 0 1\nf 1 2 3 4\nf 5/1 6/1 7/1\nf 1//1 5//1 8//1\n' > "$work/mesh/cube.obj"
printf 'ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\nelement face 2\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2\n3 0 2 3\n' > "$work/mesh/square.ply"
{ printf 'ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n'
  printf '\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x80\x3f\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x80\x3f\x00\x00\x00\x00'
  printf '\x03\x00\x00\x00\x00\x01\x00\x00\x00\x02\x00\x00\x00'; } > "$work/mesh/triangle_binary.ply"
seed mesh 0 "$work/mesh/cube.obj"
seed mesh 1 "$work/mesh/square.ply" "$work/mesh/triangle_binary.ply"
seed pipeline -1 pipelines/*.yaml
seed scenario 0 configs/sim/*.yaml
seed scenario 1 configs/sim/worlds/*.yaml
# map.bin and vocabulary seeds: written by inspectmap itself on a short simulated run.
bin="$here/build/tools/inspectmap"
if [ -x "$bin" ] && [[ " ${targets[*]} " == *" map "* || " ${targets[*]} " == *" vocabulary "* ]]; then
  "$bin" simulate --scenario configs/sim/office_desk_handheld.yaml --duration 2 --out "$work/sim" >/dev/null 2>&1 || true
  "$bin" track --dataset "$work/sim" --out "$work/track" --quiet >/dev/null 2>&1 || true
  "$bin" vocab train --images "$euroc/cam0/data" --step 10 --branching 4 --depth 2 --out "$work/vocabulary.bin" >/dev/null 2>&1 || true
  seed map -1 "$work/track/map.bin"
  seed vocabulary -1 "$work/vocabulary.bin"
fi

report="${FUZZ_REPORT:-reports/fuzz/results}"
mkdir -p "$(dirname "$report")"
csv="$report.csv"
echo "target,seconds,runs,corpus_inputs,coverage_edges,findings" > "$csv"
run_target() {
  local t="$1" log="$work/$1.log"
  mkdir -p "$work/findings/$t"
  # -timeout: an input taking over 10 s is a hang; -rss_limit_mb: over 2 GB is a finding.
  (cd "$work" && TMPDIR="$work" INSPECTMAP_CONFIG_DIR="$here/configs" \
     "$fuzz_bin/fuzz_$t" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
     -max_len=65536 -print_final_stats=1 -artifact_prefix="$work/findings/$t/" "$work/corpus/$t" \
     > "$log" 2>&1) || true
}
export -f run_target
pids=()
for t in "${targets[@]}"; do
  echo "fuzz: $t for $seconds s"
  run_target "$t" &
  pids+=($!)
  if [ ${#pids[@]} -ge "$jobs" ]; then wait "${pids[0]}"; pids=("${pids[@]:1}"); fi
done
wait
total_findings=0
for t in "${targets[@]}"; do
  log="$work/$t.log"
  runs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' || echo 0)
  edges=$(grep -o 'cov: [0-9]*' "$log" | tail -1 | grep -o '[0-9]*' || echo 0)
  inputs=$(ls "$work/corpus/$t" | wc -l)
  findings=0
  for f in "$work/findings/$t"/*; do
    [ -f "$f" ] || continue
    findings=$((findings + 1))
    mkdir -p "test/fuzz/corpus/$t"
    cp "$f" "test/fuzz/corpus/$t/finding-$(sha1sum "$f" | cut -c1-16)"
    echo "fuzz: $t: FINDING $(basename "$f") (kept in test/fuzz/corpus/$t/; log $log)"
  done
  total_findings=$((total_findings + findings))
  if [ "${runs:-0}" -eq 0 ]; then
    echo "fuzz: $t did not run (see $log)"
    total_findings=$((total_findings + 1))
  fi
  echo "$t,$seconds,${runs:-0},$inputs,${edges:-0},$findings" >> "$csv"
done
{
  echo "# Fuzzing (scripts/fuzz.sh $seconds)"
  echo
  echo "libFuzzer (clang 14) with ASan + UBSan, ${seconds} s per target, $jobs at a time, on $(nproc) cores;"
  echo "a finding is a crash, a sanitizer report, an exception other than InputError, a hang (> 10 s) or > 2 GB."
  echo
  echo "| target | seconds | runs | corpus inputs | coverage edges | findings |"
  echo "|---|---|---|---|---|---|"
  tail -n +2 "$csv" | awk -F, '{printf "| %s | %s | %s | %s | %s | %s |\n", $1, $2, $3, $4, $5, $6}'
} > "$report.md"
cat "$report.md"
echo "fuzz: $total_findings findings; logs in $work"
[ "$total_findings" -eq 0 ]
