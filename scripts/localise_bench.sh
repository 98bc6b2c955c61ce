#!/usr/bin/env bash
# Localisation in saved maps (issue 19, docs/localise.md) on simulated revisits whose
# ground truths share the mapping run's world frame, plus the real TUM fr1/xyz slice:
#   desk      office desk mapped by RGB-D (configs/sim/office_desk_handheld.yaml), the
#             revisit (office_desk_revisit.yaml: another path, darker, objects moved)
#   corridor  the 212 s corridor mapped by RGB-D and by wheel-RGB-D, the revisit
#             (corridor_robot_revisit.yaml: starts 4 m in, 0.35 m left, dimmer)
#   vicon     the real EuRoC V1_01 motion replayed, 0-30 s mapped by stereo, 30-60 s
#             (another part of the real flight, darker, seed 2) localised with stereo,
#             mono, VIO odometry and without odometry
#   tum       fr1/xyz: frames 1-16 mapped, all 32 RGB-D pairs localised (real images)
# Then each mapping run merged with its revisit (inspectmap merge; merge.csv), and the
# vicon map grown by its revisit's extension/ for a third flight (grow.csv).
# Each localised run is evaluated with the ONE alignment fitted to its mapping run
# (eval --alignment-from): se3, posyaw for the ground robot (its straight path leaves
# the roll of an se3 fit free). "Frames the map covers": those posed within 0.75 m and
# 30 deg of a mapping-run keyframe, and the share of them localised. Heavy (~10 min: the corridor renders 3158 + 1298 frames);
# not part of the tests.
#   scripts/localise_bench.sh OUT_DIR      -> OUT_DIR/results.md, results.csv
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bin="${INSPECTMAP_BIN:-$here/build/tools/inspectmap}"
data="${INSPECTMAP_SHARED_DATA:-$here/../shared/data}"
out="${1:?usage: scripts/localise_bench.sh OUT_DIR}"
mkdir -p "$out"
out="$(cd "$out" && pwd)"
sim="$here/configs/sim"

simulate() {  # name scenario [args]
  local name=$1 scenario=$2
  shift 2
  [ -f "$out/$name/.done" ] && return 0
  "$bin" simulate --scenario "$scenario" --out "$out/$name" --force "$@" > "$out/$name.sim.log"
  touch "$out/$name/.done"
}
gt_of() {  # simulated run -> its ground truth file
  if [ -f "$1/groundtruth.txt" ]; then echo "$1/groundtruth.txt"; else echo "$1/mav0/state_groundtruth_estimate0/data.csv"; fi
}
echo "scenario,map,odometry,frames,localised,odometry_frames,lost,localised_pct,first_s,ate_m,map_ate_m,odometry_ate_m,ms_read,ms_orb,ms_localise,ms_tracker,covered,covered_localised_pct" \
  > "$out/results.csv"
row() {  # scenario map_run odometry_system dataset gt alignment
  local scenario=$1 map_run=$2 system=$3 ds=$4 gt=$5 align=$6
  local name="loc_${scenario}_${system}"
  "$bin" localise --map "$out/$map_run" --dataset "$ds" --out "$out/$name" --system "$system" --quiet --force \
    > "$out/$name.log" 2>&1 || true
  "$bin" eval --no-plots --ref "$gt" --est "$out/$name/trajectory.txt" --alignment-from "$out/$map_run/eval/metrics.json" \
    --out "$out/$name/eval" > /dev/null 2>&1 || true
  local odo_ate=""
  if [ -f "$out/$name/odometry/trajectory.txt" ]; then
    local oa=se3
    [ "$system" = mono ] && oa=sim3
    [ "$align" = posyaw ] && [ "$system" != mono ] && oa=posyaw
    "$bin" eval --no-plots --ref "$gt" --est "$out/$name/odometry/trajectory.txt" --align "$oa" --out "$out/$name/eval_odometry" \
      > /dev/null 2>&1 || true
  fi
  /usr/bin/python3 - "$out" "$scenario" "$map_run" "$system" "$name" >> "$out/results.csv" <<'PY'
import json, os, sys
out, scenario, map_run, system, name = sys.argv[1:]
def load(p):
    try:
        return json.load(open(p))
    except Exception:
        return {}
s = load(f"{out}/{name}/summary.json").get("localise", {})
ate = load(f"{out}/{name}/eval/metrics.json").get("ate", {}).get("translation_m", {}).get("rmse", "")
mate = load(f"{out}/{map_run}/eval/metrics.json").get("ate", {}).get("translation_m", {}).get("rmse", "")
oate = load(f"{out}/{name}/eval_odometry/metrics.json").get("ate", {}).get("translation_m", {}).get("rmse", "")
ms = load(f"{out}/{name}/timing.json").get("localise", {}).get("ms_per_frame", {})
tr = load(f"{out}/{map_run}/timing.json").get("ms_per_frame", {}).get("total_mean", "")
# Coverage: frames whose pose (map frame) is within 0.75 m and 30 deg of a mapping-run
# keyframe (its keyframes.txt, the same frame and rig), and how many of those localised.
import math
def tum(path):
    out = []
    try:
        for l in open(path):
            if l.startswith("#") or not l.strip():
                continue
            v = [float(x) for x in l.split()]
            out.append(v)
    except OSError:
        pass
    return out
def angle(q1, q2):
    d = abs(sum(a * b for a, b in zip(q1, q2)))
    return math.degrees(2 * math.acos(min(1.0, d)))
kfs = tum(f"{out}/{map_run}/keyframes.txt")
poses = {round(v[0], 6): v for v in tum(f"{out}/{name}/trajectory.txt")}
covered = covered_loc = 0
try:
    import csv as _csv
    for fr in _csv.DictReader(open(f"{out}/{name}/frames.csv")):
        v = poses.get(round(float(fr["t_s"]), 6))
        if v is None:
            continue
        near = any(math.dist(v[1:4], k[1:4]) < 0.75 and angle(v[4:8], k[4:8]) < 30 for k in kfs)
        covered += near
        covered_loc += near and fr["status"] == "localised"
except OSError:
    pass
f = lambda x, d=4: f"{x:.{d}f}" if isinstance(x, float) else str(x)
print(",".join([scenario, map_run, system, f(s.get("frames", "")), f(s.get("localised", "")), f(s.get("odometry", "")),
                f(s.get("lost", "")), f(100 * s.get("localised_ratio", 0), 1), f(s.get("first_localised_s", ""), 2),
                f(ate), f(mate), f(oate), f(ms.get("read_mean", ""), 1), f(ms.get("features_mean", ""), 1),
                f(ms.get("localise_mean", ""), 1), f(tr, 1), str(covered),
                f(100.0 * covered_loc / covered, 1) if covered else ""]))
PY
}

# Desk.
simulate desk_map "$sim/office_desk_handheld.yaml"
simulate desk_revisit "$sim/office_desk_revisit.yaml"
"$bin" track --dataset "$out/desk_map" --out "$out/desk_rgbd" --system rgbd --quiet --force > "$out/desk_rgbd.log" 2>&1
"$bin" eval --no-plots --ref "$(gt_of "$out/desk_map")" --est "$out/desk_rgbd/trajectory.txt" --align se3 --out "$out/desk_rgbd/eval" > /dev/null
for s in rgbd none; do row desk desk_rgbd $s "$out/desk_revisit" "$(gt_of "$out/desk_revisit")" se3; done
# Corridor.
simulate corridor_map "$sim/corridor_robot.yaml"
simulate corridor_revisit "$sim/corridor_robot_revisit.yaml"
for m in rgbd wheel-rgbd; do
  "$bin" track --dataset "$out/corridor_map" --out "$out/corridor_$m" --system $m --quiet --force > "$out/corridor_$m.log" 2>&1
  "$bin" eval --no-plots --ref "$(gt_of "$out/corridor_map")" --est "$out/corridor_$m/trajectory.txt" --align posyaw \
    --out "$out/corridor_$m/eval" > /dev/null
  row corridor corridor_$m $m "$out/corridor_revisit" "$(gt_of "$out/corridor_revisit")" posyaw
done
# Vicon room, real V1_01 motion.
simulate vicon_map "$sim/vicon_room_replay.yaml"
simulate vicon_revisit "$sim/vicon_room_replay.yaml" --seed 2 --set trajectory.replay_start_s=30 \
  --set render.brightness=0.85 --set render.exposure_amplitude=0.3
"$bin" track --dataset "$out/vicon_map" --out "$out/vicon_stereo" --system stereo --quiet --force > "$out/vicon_stereo.log" 2>&1
"$bin" eval --no-plots --ref "$(gt_of "$out/vicon_map")" --est "$out/vicon_stereo/trajectory.txt" --align se3 --out "$out/vicon_stereo/eval" > /dev/null
for s in stereo mono vio none; do row vicon vicon_stereo $s "$out/vicon_revisit" "$(gt_of "$out/vicon_revisit")" se3; done
# Real: TUM fr1/xyz, the first 16 frames mapped.
tum="$data/tum/rgbd_dataset_freiburg1_xyz"
if [ -d "$tum" ]; then
  "$bin" track --dataset "$tum" --out "$out/tum_xyz16" --system rgbd --max-frames 16 --quiet --force > "$out/tum_xyz16.log" 2>&1
  "$bin" eval --no-plots --ref "$tum/groundtruth.txt" --est "$out/tum_xyz16/trajectory.txt" --align se3 --out "$out/tum_xyz16/eval" > /dev/null
  row tum tum_xyz16 rgbd "$tum" "$tum/groundtruth.txt" se3
fi

# Merging (docs/localise.md): each mapping run with its revisit's odometry run, the global
# BA off and on (default, the mapping run held); both routes in the merged frame evaluated
# with the mapping run's alignment, and the revisit's route against its localisation in
# the map (--align none): how well the two runs are registered to each other.
echo "scenario,map,odometry,ba_iterations,keyframes,localised,agreeing,fused,route0_ate_m,route1_ate_m,route1_vs_localised_m,error_before_px,error_after_px,wall_s,peak_mb" \
  > "$out/merge.csv"
merge_row() {  # scenario map_run localised_run map_gt revisit_gt ba_iterations
  local scenario=$1 map_run=$2 loc=$3 gt0=$4 gt1=$5 ba=$6
  local name="merge_${scenario}_${loc#loc_${scenario}_}_ba$ba"
  /usr/bin/time -f "%e %M" -o "$out/$name.time" "$bin" merge "$out/$map_run" "$out/$loc/odometry" --out "$out/$name" \
    --set ba_iterations="$ba" --quiet --force > "$out/$name.log" 2>&1 || true
  for i in 0 1; do
    local gt=$gt0
    [ $i = 1 ] && gt=$gt1
    "$bin" eval --no-plots --ref "$gt" --est "$out/$name/routes/$i.txt" --alignment-from "$out/$map_run/eval/metrics.json" \
      --out "$out/$name/eval$i" > /dev/null 2>&1 || true
  done
  # The revisit's merged route against its localisation in the map: are the runs registered?
  "$bin" eval --no-plots --ref "$out/$loc/trajectory.txt" --est "$out/$name/routes/1.txt" --align none \
    --out "$out/$name/eval_vs_localised" > /dev/null 2>&1 || true
  /usr/bin/python3 - "$out" "$scenario" "$map_run" "$loc" "$name" "$ba" >> "$out/merge.csv" <<'PY'
import json, sys
out, scenario, map_run, loc, name, ba = sys.argv[1:]
def load(p):
    try:
        return json.load(open(p))
    except Exception:
        return {}
m = load(f"{out}/{name}/summary.json").get("merge", {})
runs = m.get("runs", [{}, {}])
r1 = runs[1] if len(runs) > 1 else {}
ate = lambda i: load(f"{out}/{name}/eval{i}/metrics.json").get("ate", {}).get("translation_m", {}).get("rmse", "")
vs = load(f"{out}/{name}/eval_vs_localised/metrics.json").get("ate", {}).get("translation_m", {}).get("rmse", "")
bam = m.get("ba", {})
try:
    wall, kb = open(f"{out}/{name}.time").read().split()[-2:]
except Exception:
    wall, kb = "", "0"
f = lambda x: f"{x:.4f}" if isinstance(x, float) else str(x)
print(",".join([scenario, map_run, loc.split("_")[-1], ba, f"{runs[0].get('keyframes', '')}+{r1.get('keyframes', '')}",
                str(r1.get("localised", "")), str(r1.get("agreeing", "")), str(r1.get("fused_points", "")),
                f(ate(0)), f(ate(1)), f(vs), f(bam.get("mean_error_before_px", "")), f(bam.get("mean_error_after_px", "")),
                wall, f"{int(kb) / 1024:.0f}"]))
PY
}
for ba in 0 20; do
  merge_row desk desk_rgbd loc_desk_rgbd "$(gt_of "$out/desk_map")" "$(gt_of "$out/desk_revisit")" $ba
  merge_row corridor corridor_wheel-rgbd loc_corridor_wheel-rgbd "$(gt_of "$out/corridor_map")" "$(gt_of "$out/corridor_revisit")" $ba
  merge_row vicon vicon_stereo loc_vicon_stereo "$(gt_of "$out/vicon_map")" "$(gt_of "$out/vicon_revisit")" $ba
done

# Growing the map (docs/localise.md): the vicon map merged with the areas the stereo
# revisit added (its extension/, already in the map's frame: alignment none), then a third
# flight (40-70 s of the real motion, seed 3) localised in the map and in the grown map.
simulate vicon_third "$sim/vicon_room_replay.yaml" --seed 3 --set trajectory.replay_start_s=40 --set render.brightness=0.9
"$bin" merge "$out/vicon_stereo" "$out/loc_vicon_stereo/extension" --out "$out/vicon_grown" --set alignment=none \
  --quiet --force > "$out/vicon_grown.log" 2>&1
echo "map,keyframes,points,localised,frames,localised_pct,ate_m" > "$out/grow.csv"
for m in vicon_stereo vicon_grown; do
  "$bin" localise --map "$out/$m" --dataset "$out/vicon_third" --out "$out/third_in_$m" --system stereo --quiet --force \
    > "$out/third_in_$m.log" 2>&1 || true
  "$bin" eval --no-plots --ref "$(gt_of "$out/vicon_third")" --est "$out/third_in_$m/trajectory.txt" \
    --alignment-from "$out/vicon_stereo/eval/metrics.json" --out "$out/third_in_$m/eval" > /dev/null 2>&1 || true
  /usr/bin/python3 - "$out" "$m" >> "$out/grow.csv" <<'PY'
import json, sys
out, m = sys.argv[1:]
def load(p):
    try:
        return json.load(open(p))
    except Exception:
        return {}
s = load(f"{out}/third_in_{m}/summary.json")
l, mp = s.get("localise", {}), s.get("map", {})
ate = load(f"{out}/third_in_{m}/eval/metrics.json").get("ate", {}).get("translation_m", {}).get("rmse", "")
print(",".join(str(x) for x in [m, mp.get("keyframes", ""), mp.get("points", ""), l.get("localised", ""), l.get("frames", ""),
                                f"{100 * l.get('localised_ratio', 0):.1f}", f"{ate:.4f}" if ate != "" else ""]))
PY
done

/usr/bin/python3 - "$out" > "$out/results.md" <<'PY'
import csv, sys
def table(csv_name, header, cells):
    rows = list(csv.DictReader(open(sys.argv[1] + "/" + csv_name)))
    print("| " + " | ".join(header) + " |")
    print("|" + "---|" * len(header))
    for r in rows:
        print("| " + " | ".join(cells(r)) + " |")
    print()
table("results.csv", ["scenario", "map", "odometry", "frames", "localised", "by odometry", "lost", "localised %",
                      "frames the map covers (of those localised)", "first [s]", "ATE [m]", "map's ATE [m]",
                      "odometry alone [m]", "ms read / ORB / localise", "tracker ms"],
      lambda r: [r["scenario"], r["map"], r["odometry"], r["frames"], r["localised"], r["odometry_frames"], r["lost"],
                 r["localised_pct"], f"{r['covered']} ({r['covered_localised_pct']} %)", r["first_s"], r["ate_m"],
                 r["map_ate_m"], r["odometry_ate_m"], f"{r['ms_read']} / {r['ms_orb']} / {r['ms_localise']}",
                 r["ms_tracker"]])
table("merge.csv", ["runs merged", "odometry", "BA iterations", "keyframes", "localised", "agreeing", "fused points",
                    "mapping run's route [m]", "revisit's route [m]", "revisit vs its localisation [m]",
                    "reprojection before / after [px]", "wall [s]", "peak [MB]"],
      lambda r: [r["map"] + " + revisit", r["odometry"], r["ba_iterations"], r["keyframes"], r["localised"],
                 r["agreeing"], r["fused"], r["route0_ate_m"], r["route1_ate_m"], r["route1_vs_localised_m"],
                 f"{r['error_before_px'][:5]} / {r['error_after_px'][:5]}", r["wall_s"], r["peak_mb"]])
table("grow.csv", ["third flight localised in", "map keyframes", "map points", "localised", "localised %", "ATE [m]"],
      lambda r: [r["map"], r["keyframes"], r["points"], f"{r['localised']} of {r['frames']}", r["localised_pct"],
                 r["ate_m"]])
PY
cat "$out/results.md"
