#!/usr/bin/env bash
# The visual-wheel system (issue 17, seed 3 W-VSLAM) on simulated inspection runs, in the
# seed's table layout: wheel odometry alone (dead reckoning, nominal calibration), the
# camera alone (rgbd; mono with Sim(3) alignment) and fused (wheel-rgbd, wheel-mono), and
# ORB-SLAM3's outputs where they exist (../shared/data/baselines/orbslam3). Max / min /
# RMSE of the translational [m] and rotational [deg] error after a position+yaw (4-DoF)
# alignment, the SE(3) RMSE (as the baselines' README), frames with a pose, ms per frame,
# peak memory, the wheel calibration estimate. One core per run (taskset).
# Heavy (renders 3158 frames for the 212 s corridor, ~4 min, then ~3 min per system):
# not part of the tests.
#   scripts/wvslam_bench.sh OUT_DIR [SCENARIO ...]
#   (default: corridor_robot corridor_robot_calib3 office_loop hall_pioneer_360 hall_pioneer_slam)
# SCENARIO names a configs/sim/SCENARIO.yaml. Writes OUT_DIR/results.md and results.csv.
# INSPECTMAP_BENCH_SET="key=value ..." passes --set options to the wheel-* runs;
# INSPECTMAP_BENCH_SYSTEMS overrides the systems ("wheel-odometry rgbd wheel-rgbd mono wheel-mono").
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bin="${INSPECTMAP_BIN:-$here/build/tools/inspectmap}"
data="${INSPECTMAP_SHARED_DATA:-$here/../shared/data}"
cores="${INSPECTMAP_BENCH_CORES:-1}"
out="${1:?usage: scripts/wvslam_bench.sh OUT_DIR [SCENARIO ...]}"
shift
mkdir -p "$out"
out="$(cd "$out" && pwd)"
names=("$@")
[ ${#names[@]} -gt 0 ] || names=(corridor_robot corridor_robot_calib3 office_loop hall_pioneer_360 hall_pioneer_slam)
systems=(${INSPECTMAP_BENCH_SYSTEMS:-wheel-odometry rgbd wheel-rgbd mono wheel-mono})
wheel_set=()
for kv in ${INSPECTMAP_BENCH_SET:-}; do wheel_set+=(--set "$kv"); done

evaluate() {  # est_trajectory reference dir
  for align in posyaw se3 sim3; do
    "$bin" eval --no-plots --ref "$2" --est "$1" --align "$align" --out "$3/eval_$align" > /dev/null 2>&1 || true
  done
}

for name in "${names[@]}"; do
  sim="$out/$name/sim"
  mkdir -p "$out/$name"
  if [ ! -f "$sim/.done" ]; then
    "$bin" simulate --scenario "$here/configs/sim/$name.yaml" --out "$sim" --force > "$out/$name/sim.log"
    touch "$sim/.done"
  fi
  ref="$sim/mav0/state_groundtruth_estimate0/data.csv"
  for system in "${systems[@]}"; do
    dir="$out/$name/$system"
    mkdir -p "$dir"
    if [ "$system" = wheel-odometry ]; then
      taskset -c "$cores" /usr/bin/time -f "%M" -o "$dir/rss" \
        "$bin" baseline wheel-odometry --dataset "$sim" --out "$dir/run" --force > "$dir/track.log" 2>&1
    else
      extra=()
      case "$system" in wheel-*) extra=("${wheel_set[@]}") ;; esac
      taskset -c "$cores" /usr/bin/time -f "%M" -o "$dir/rss" \
        "$bin" track --quiet --system "$system" --dataset "$sim" --out "$dir/run" --force "${extra[@]}" \
        > "$dir/track.log" 2>&1 || { echo "wvslam_bench: $name $system failed"; tail -3 "$dir/track.log"; continue; }
    fi
    evaluate "$dir/run/trajectory.txt" "$ref" "$dir"
  done
  # ORB-SLAM3 on the same run, where its outputs exist.
  for mode in rgbd mono; do
    base="$data/baselines/orbslam3/sim_${name}_$mode"
    [ -d "$base" ] || continue
    est="$base/CameraTrajectory.txt"
    [ -f "$est" ] || est="$(ls "$base"/f_*.txt | head -1)"
    dir="$out/$name/orbslam3-$mode"
    mkdir -p "$dir"
    evaluate "$est" "$ref" "$dir"
  done
done

/usr/bin/python3 - "$out" "${names[@]}" <<'PY'
import json, os, sys
out, names = sys.argv[1], sys.argv[2:]
rows = []
for name in names:
    d = os.path.join(out, name)
    frames = None
    for system in sorted(os.listdir(d)):
        s = os.path.join(d, system)
        if not os.path.isdir(os.path.join(s, "eval_posyaw")):
            continue
        m = json.load(open(os.path.join(s, "eval_posyaw", "metrics.json")))
        se3 = sim3 = None
        if os.path.exists(os.path.join(s, "eval_se3", "metrics.json")):
            se3 = json.load(open(os.path.join(s, "eval_se3", "metrics.json")))["ate"]["translation_m"]["rmse"]
        if os.path.exists(os.path.join(s, "eval_sim3", "metrics.json")):
            j = json.load(open(os.path.join(s, "eval_sim3", "metrics.json")))
            sim3 = (j["ate"]["translation_m"]["rmse"], j.get("scale", 1.0))
        t, r = m["ate"]["translation_m"], m["ate"]["rotation_deg"]
        row = dict(scenario=name, system=system, t_max=t["max"], t_min=t["min"], t_rmse=t["rmse"],
                   r_max=r["max"], r_min=r["min"], r_rmse=r["rmse"], se3=se3,
                   sim3=sim3[0] if sim3 else None, scale=sim3[1] if sim3 else None,
                   poses=m["estimate"]["poses"], ms=None, rss=None, calib="", loops="")
        summ = os.path.join(s, "run", "summary.json")
        if os.path.exists(summ):
            j = json.load(open(summ))
            tj = json.load(open(os.path.join(s, "run", "timing.json")))
            if "ms_per_frame" in tj:
                row["ms"] = tj["ms_per_frame"]["total_mean"]
                row["frames"] = j["frames_processed"]
                row["loops"] = j.get("loops", "")
            w = j.get("wheel", {})
            if w.get("used"):
                row["calib"] = "r_l %.5f r_r %.5f b %.4f" % (w["radius_left_m"]["estimate"],
                                                             w["radius_right_m"]["estimate"], w["baseline_m"]["estimate"])
        if os.path.exists(os.path.join(s, "rss")):
            row["rss"] = int(open(os.path.join(s, "rss")).read().split()[-1]) / 1024.0
        rows.append(row)
f = lambda x, p=3: "" if x is None else ("%." + str(p) + "f") % x
with open(os.path.join(out, "results.csv"), "w") as c:
    keys = ["scenario", "system", "poses", "t_max", "t_min", "t_rmse", "r_max", "r_min", "r_rmse", "se3", "sim3",
            "scale", "ms", "rss", "loops", "calib"]
    c.write(",".join(keys) + "\n")
    for r in rows:
        c.write(",".join(str(r.get(k, "")) for k in keys) + "\n")
with open(os.path.join(out, "results.md"), "w") as md:
    md.write("| run | system | poses | trans max / min / RMSE [m] (posyaw) | rot max / min / RMSE [deg] | ATE se3 [m] | sim3 [m] (scale) | ms/frame | peak MB | loops | wheel calibration |\n")
    md.write("|---|---|---|---|---|---|---|---|---|---|---|\n")
    for r in rows:
        md.write("| %s | %s | %s | %s / %s / **%s** | %s / %s / %s | %s | %s | %s | %s | %s | %s |\n" % (
            r["scenario"], r["system"], r["poses"], f(r["t_max"]), f(r["t_min"]), f(r["t_rmse"]), f(r["r_max"], 2),
            f(r["r_min"], 2), f(r["r_rmse"], 2), f(r["se3"], 4),
            (f(r["sim3"], 4) + " (%.3f)" % r["scale"]) if r["sim3"] is not None else "", f(r["ms"], 1),
            f(r["rss"], 0), r["loops"], r["calib"]))
print(open(os.path.join(out, "results.md")).read())
PY
