#!/usr/bin/env bash
# The keyframe SLAM core's stereo and monocular systems (issue 14) on the real slices and
# on simulated runs that replay REAL motion, in one table: frames tracked, ATE (SE(3)
# for stereo, Sim(3) for mono, with the recovered scale), ms per frame per stage, peak
# memory. One core (taskset -c 1) unless INSPECTMAP_BENCH_CORES says otherwise, and
# without reading ahead (--prefetch 0): a prefetch thread sharing the one core would
# inflate every stage's wall time (the total is the same either way). The KITTI slice
# is chaotic, so it runs with KITTI_SEEDS (default 0 1 2 3) as the initialisation's
# RANSAC seed; kf_ate_m is the ATE over the keyframes alone (ORB-SLAM3's protocol).
# Heavy (simulates 2 x 30 s of EuRoC-layout stereo): not part of the test run.
#   scripts/slam_bench.sh OUT_DIR
# Writes OUT_DIR/results.md and OUT_DIR/results.csv; the runs stay in OUT_DIR/<case>/.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bin="${INSPECTMAP_BIN:-$here/build/tools/inspectmap}"
data="${INSPECTMAP_SHARED_DATA:-$here/../shared/data}"
cores="${INSPECTMAP_BENCH_CORES:-1}"
out="${1:?usage: scripts/slam_bench.sh OUT_DIR}"
mkdir -p "$out"
duration="${INSPECTMAP_BENCH_DURATION:-30}"

# Simulated runs: the real V1_01_easy motion in the vicon room (stereo, and cam0 alone).
sim="$out/sim_vicon_v101"
if [ ! -f "$sim/.done" ]; then
  # The scenario's paths are relative to configs/sim; run it from a copy with absolute ones.
  sed -e "s#world: worlds/#world: $here/configs/sim/worlds/#" \
      -e "s#replay_file: ../../../shared/data#replay_file: $data#" \
      "$here/configs/sim/vicon_room_stereo.yaml" > "$out/vicon_room_stereo.yaml"
  "$bin" simulate --scenario "$out/vicon_room_stereo.yaml" --duration "$duration" --out "$sim" --force > /dev/null
  touch "$sim/.done"
fi

csv="$out/results.csv.tmp"
echo "case,system,frames,tracked,keyframes,ate_rmse_m,kf_ate_m,align,scale,ms_features,ms_tracking,ms_mapping,ms_total,ms_p95,peak_rss_mb" > "$csv"
run_case() {  # name system dataset ref align [extra track args...]
  local name="$1" system="$2" ds="$3" ref="$4" align="$5"; shift 5
  local run="$out/$name"
  if ! taskset -c "$cores" /usr/bin/time -f "%M" -o "$out/.rss" \
       "$bin" --prefetch 0 track --quiet --system "$system" --dataset "$ds" --out "$run" --force "$@" > "$out/.log" 2>&1; then
    echo "slam_bench: $name failed:"; tail -3 "$out/.log"; return 0
  fi
  local eval_args=(--no-plots --ref "$ref" --est "$run/trajectory.txt" --align "$align" --out "$run/eval")
  case "$ref" in *.txt) [ -f "$ds/times.txt" ] && eval_args+=(--ref-kitti-times "$ds/times.txt") ;; esac
  [ "$align" = se3 ] && eval_args+=(--interpolate)
  "$bin" eval "${eval_args[@]}" > /dev/null
  local kf_args=("${eval_args[@]}")
  kf_args[4]="$run/keyframes.txt"
  kf_args[8]="$run/eval_keyframes"
  "$bin" eval "${kf_args[@]}" > /dev/null
  /usr/bin/python3 - "$run" "$name" "$system" "$align" "$(cat "$out/.rss")" >> "$csv" <<'PY'
import csv, json, os, sys
run, name, system, align, rss_kb = sys.argv[1], sys.argv[2], sys.argv[3], sys.argv[4], int(sys.argv[5])
m = json.load(open(os.path.join(run, "eval", "metrics.json")))
kf = json.load(open(os.path.join(run, "eval_keyframes", "metrics.json")))["ate"]["translation_m"]["rmse"]
s = json.load(open(os.path.join(run, "summary.json")))
rows = list(csv.DictReader(open(os.path.join(run, "timing.csv"))))
mean = lambda k: sum(float(r[k]) for r in rows) / len(rows)
tot = sorted(float(r["ms_total"]) for r in rows)
p95 = tot[min(len(tot) - 1, int(0.95 * (len(tot) - 1) + 0.5))]
ate = m["ate"]["translation_m"]["rmse"]
print(f"{name},{system},{len(rows)},{s['tracked']},{s['keyframes']},{ate:.4f},{kf:.4f},{align},{m['alignment']['scale']:.4f},"
      f"{mean('ms_features'):.1f},{mean('ms_tracking'):.1f},{mean('ms_mapping'):.1f},{mean('ms_total'):.1f},"
      f"{p95:.1f},{rss_kb / 1024:.0f}")
PY
}
gt_sim="$sim/mav0/state_groundtruth_estimate0/data.csv"
run_case sim_stereo stereo "$sim" "$gt_sim" se3
run_case sim_mono mono "$sim" "$gt_sim" sim3
run_case euroc_v101_static_stereo stereo "$data/euroc/V1_01_easy_first95" \
    "$data/euroc/groundtruth/V1_01_easy.txt" se3
for seed in ${KITTI_SEEDS:-0 1 2 3}; do
  run_case "kitti07_mono_seed$seed" mono "$data/kitti/07_first160" \
      "$data/kitti/07_first160/poses_07_first160_from_egusa.txt" sim3 --config "$here/configs/slam/kitti_mono.yaml" \
      --set "mono.init.seed=$seed"
done
mv "$csv" "$out/results.csv"
/usr/bin/python3 - "$out/results.csv" > "$out/results.md" <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
cols = ["case", "system", "frames", "tracked", "keyframes", "ate_rmse_m", "kf_ate_m", "align", "scale", "ms_features",
        "ms_tracking", "ms_mapping", "ms_total", "ms_p95", "peak_rss_mb"]
print("| " + " | ".join(cols) + " |")
print("|" + "---|" * len(cols))
for r in rows: print("| " + " | ".join(r[c] for c in cols) + " |")
PY
cat "$out/results.md"
