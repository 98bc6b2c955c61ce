#!/usr/bin/env bash
# The sliding-window VIO (issue 15) on the simulated EuRoC replays (configs/sim/euroc/:
# the real motion of each of the 11 sequences in the simulated vicon room / machine hall,
# EuRoC's cam0 calibration; synthetic ADIS16448 IMU, and for the 7 sequences whose real
# IMU stream is shared, the REAL IMU over the same rendered images) and on the real V1_01
# slice. One table: frames with a pose, resets, ATE (SE(3) and position+yaw), RPE over
# 1 s, the scale error (Sim(3) fit), the init method/time and gravity error, ms per frame
# per stage, peak memory. One core (taskset) unless INSPECTMAP_BENCH_CORES says otherwise.
# Heavy (renders up to 18 x 60 s of 752x480 images, ~1 h on 2 cores): not part of the tests.
#   scripts/vio_bench.sh OUT_DIR [SCENARIO_NAME ...]   (default: all of configs/sim/euroc)
# Writes OUT_DIR/results.md and OUT_DIR/results.csv; the runs stay in OUT_DIR/<name>/.
# INSPECTMAP_BENCH_SET="key=value ..." passes --set options to the tracker (defaults
# sweeps); INSPECTMAP_BENCH_SIM_DIR=DIR reuses the simulated runs of an earlier OUT_DIR;
# INSPECTMAP_BENCH_SIM_STEREO=1 renders cam1 too (EuRoC's 0.11 m baseline), for the
# stereo + IMU rows (INSPECTMAP_BENCH_SET=stereo=true; without it the same images run mono).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bin="${INSPECTMAP_BIN:-$here/build/tools/inspectmap}"
data="${INSPECTMAP_SHARED_DATA:-$here/../shared/data}"
cores="${INSPECTMAP_BENCH_CORES:-1}"
out="${1:?usage: scripts/vio_bench.sh OUT_DIR [SCENARIO_NAME ...]}"
shift
mkdir -p "$out"
out="$(cd "$out" && pwd)"
names=("$@")
sim_root="${INSPECTMAP_BENCH_SIM_DIR:-$out}"
track_set=()
for kv in ${INSPECTMAP_BENCH_SET:-}; do track_set+=(--set "$kv"); done
if [ ${#names[@]} -eq 0 ]; then
  for f in "$here"/configs/sim/euroc/*.yaml; do names+=("$(basename "$f" .yaml)"); done
fi

run_case() {  # name dataset reference
  local name="$1" ds="$2" ref="$3" run="$out/$1/run"
  if ! taskset -c "$cores" /usr/bin/time -f "%M" -o "$out/$name/rss" \
       "$bin" track --quiet --system vio --dataset "$ds" --out "$run" --force "${track_set[@]}" \
       > "$out/$name/track.log" 2>&1; then
    echo "vio_bench: $name failed:"; tail -3 "$out/$name/track.log"; return 0
  fi
  [ -n "$ref" ] || return 0
  for align in se3 posyaw sim3; do
    "$bin" eval --no-plots --interpolate --ref "$ref" --est "$run/trajectory.txt" --align "$align" \
      --rpe-delta 1 --rpe-unit seconds --out "$out/$name/eval_$align" > /dev/null
  done
}

for name in "${names[@]}"; do
  mkdir -p "$out/$name" "$sim_root/$name"
  sim="$sim_root/$name/sim"
  if [ ! -f "$sim/.done" ]; then
    # The scenario's paths are relative to configs/sim/euroc; run a copy with absolute ones.
    stereo_sed="s#^  stereo: false#  stereo: false#"
    [ "${INSPECTMAP_BENCH_SIM_STEREO:-0}" = 1 ] && stereo_sed="s#^  stereo: false#  stereo: true#"
    sed -e "s#world: ../worlds/#world: $here/configs/sim/worlds/#" -e "$stereo_sed" \
        -e "s#: ../../../../shared/data#: $data#" \
        "$here/configs/sim/euroc/$name.yaml" > "$sim_root/$name/scenario.yaml"
    "$bin" simulate --scenario "$sim_root/$name/scenario.yaml" --out "$sim" --force > "$sim_root/$name/sim.log"
    touch "$sim/.done"
  fi
  run_case "$name" "$sim" "$sim/mav0/state_groundtruth_estimate0/data.csv"
done
# The real V1_01 slice (still): drift, no ground truth needed.
mkdir -p "$out/real_V1_01_first95"
run_case real_V1_01_first95 "$data/euroc/V1_01_easy_first95" ""

/usr/bin/python3 - "$out" "$sim_root" "${names[@]}" <<'PY'
import json, math, os, sys
out, sim_root, names = sys.argv[1], sys.argv[2], sys.argv[3:]
def load(p):
    try:
        return json.load(open(p))
    except OSError:
        return None
rows = []
hdr = ("case,images,with_pose_pct,resets,init,init_s,gravity_err_deg,ate_se3_m,ate_posyaw_m,rpe1s_m,"
       "scale_err_pct,ms_frontend,ms_solve,ms_marg,ms_total,ms_p95,ms_marg_per_kf,peak_rss_mb,nees_pose,nees_position,"
       "nees_rotation,within95_pose")
for name in names + ["real_V1_01_first95"]:
    run = os.path.join(out, name, "run")
    s = load(os.path.join(run, "summary.json"))
    if s is None:
        rows.append([name] + ["failed"] * (hdr.count(",")))
        continue
    e = {a: load(os.path.join(out, name, "eval_" + a, "metrics.json")) for a in ("se3", "posyaw", "sim3")}
    with_pose = (s["tracked"] + s["imu_only"]) / max(s["images"], 1) * 100
    g_err = ""
    init = s["init"]
    gt = os.path.join(sim_root, name, "sim", "mav0", "state_groundtruth_estimate0", "data.csv")
    if init["done"] and os.path.exists(gt):
        best = None
        for line in open(gt):
            if line.startswith("#"):
                continue
            v = [float(x) for x in line.split(",")[:8]]
            if best is None or abs(v[0] - init["t_s"] * 1e9) < abs(best[0] - init["t_s"] * 1e9):
                best = v
            if v[0] > init["t_s"] * 1e9 + 1e8:
                break
        qw, qx, qy, qz = best[4:8]
        # R^T (0, 0, -g): the third row of R, negated, times g.
        R2 = [2 * (qx * qz - qw * qy), 2 * (qy * qz + qw * qx), 1 - 2 * (qx * qx + qy * qy)]
        gt_dir = [-c for c in R2]
        est = init["gravity_in_imu"]
        n = math.sqrt(sum(c * c for c in est)) or 1.0
        dot = sum(a * b / n for a, b in zip(gt_dir, est))
        g_err = "%.2f" % math.degrees(math.acos(max(-1.0, min(1.0, dot))))
    rss = open(os.path.join(out, name, "rss")).read().strip()
    ms = load(os.path.join(run, "timing.json"))["ms_per_frame"]
    first_image = None
    t0 = ""
    if init["done"]:
        csv = os.path.join(run, "timing.csv")
        first_image = float(open(csv).readlines()[1].split(",")[1])
        t0 = "%.2f" % (init["t_s"] - first_image)
    f = lambda d, k: "%.4f" % d[k] if d else ""
    rows.append([name, str(s["images"]), "%.1f" % with_pose, str(s["resets"]), init["method"] or "none", t0, g_err,
                 "%.4f" % e["se3"]["ate"]["translation_m"]["rmse"] if e["se3"] else "",
                 "%.4f" % e["posyaw"]["ate"]["translation_m"]["rmse"] if e["posyaw"] else "",
                 "%.4f" % e["se3"]["rpe"][0]["translation_m"]["rmse"] if e["se3"] else "",
                 "%.2f" % (abs(e["sim3"]["alignment"]["scale"] - 1) * 100) if e["sim3"] else "",
                 "%.2f" % ms["frontend_mean"], "%.2f" % ms["solve_mean"], "%.2f" % ms["marginalization_mean"],
                 "%.2f" % ms["total_mean"], "%.2f" % ms["total_p95"], "%.2f" % ms["marginalization_per_keyframe_mean"],
                 "%.0f" % (int(rss) / 1024)] +
                # vio.covariance=true (INSPECTMAP_BENCH_SET): the keyframes' NEES against the truth.
                (["%.2f" % c["nees_pose_mean"], "%.2f" % c["nees_position_mean"], "%.2f" % c["nees_rotation_mean"],
                  "%.2f" % c["within95_pose"]] if (c := s.get("consistency")) else ["", "", "", ""]))
with open(os.path.join(out, "results.csv"), "w") as fh:
    fh.write(hdr + "\n" + "\n".join(",".join(r) for r in rows) + "\n")
cols = hdr.split(",")
with open(os.path.join(out, "results.md"), "w") as fh:
    fh.write("| " + " | ".join(cols) + " |\n|" + "---|" * len(cols) + "\n")
    for r in rows:
        fh.write("| " + " | ".join(r) + " |\n")
print(open(os.path.join(out, "results.md")).read())
PY
