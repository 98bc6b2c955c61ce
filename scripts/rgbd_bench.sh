#!/usr/bin/env bash
# The RGB-D system beside OpenCV's RGB-D odometry (contrib rgbd: RgbdOdometry,
# ICPOdometry, RgbdICPOdometry) on the same frames, in one run: ATE / RPE against
# the ground truth, ms per frame (per stage for inspectmap), peak memory.
# Heavy: not part of the test run.
#   scripts/rgbd_bench.sh OUT_DIR DATASET...     (TUM folders or simulated TUM runs)
# Writes OUT_DIR/results.md and OUT_DIR/results.csv.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bin="${INSPECTMAP_BIN:-$here/build/tools/inspectmap}"
out="$1"; shift
[ $# -gt 0 ] || { echo "usage: scripts/rgbd_bench.sh OUT_DIR DATASET..." >&2; exit 2; }
mkdir -p "$out"
csv="$out/results.csv.tmp"
echo "sequence,system,frames,tracked,ate_rmse_m,rpe_trans_rmse_m,rpe_rot_rmse_deg,ms_per_frame,peak_rss_mb" > "$csv"
for ds in "$@"; do
  seq="$(basename "$ds")"
  gt="$ds/groundtruth.txt"
  for sys in inspectmap opencv-rgbd opencv-icp opencv-rgbdicp; do
    run="$out/$seq/$sys"
    case "$sys" in
      inspectmap) cmd=("$bin" track --quiet --dataset "$ds" --out "$run" --force) ;;
      opencv-*) cmd=("$bin" baseline opencv-rgbd --dataset "$ds" --method "${sys#opencv-}" --out "$run" --force) ;;
    esac
    /usr/bin/time -f "%M" -o "$out/.rss" "${cmd[@]}" > "$out/.log" 2>&1 || { echo "rgbd_bench: $sys on $seq failed:"; tail -3 "$out/.log"; continue; }
    "$bin" eval --no-plots --interpolate --ref "$gt" --est "$run/trajectory.txt" --out "$run/eval" > /dev/null
    /usr/bin/python3 - "$run" "$seq" "$sys" "$(cat "$out/.rss")" >> "$csv" <<'PY'
import json, sys, csv, os
run, seq, system, rss_kb = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4])
m = json.load(open(os.path.join(run, "eval", "metrics.json")))
ate = [v for k, v in m["ate"].items() if k != "rotation_deg"][0]["rmse"]
rpe = m["rpe"][0]
rt, rr = rpe["translation_m"], rpe["rotation_deg"]
rows = list(csv.DictReader(open(os.path.join(run, "timing.csv"))))
# Per-frame compute without image loading: inspectmap ms_total (features + tracking +
# mapping), OpenCV odometry_ms (frame preparation + compute).
tcol = "ms_total" if "ms_total" in rows[0] else "odometry_ms"
ms = sum(float(r[tcol]) for r in rows) / max(1, len(rows))
if "tracked" in rows[0]:
    tracked = sum(1 for r in rows if r["tracked"] == "1")
else:
    tracked = sum(1 for r in rows if r["status"] in ("first", "tracked"))
print(f"{seq},{system},{len(rows)},{tracked},{ate:.5f},{rt['rmse']:.5f},{rr['rmse']:.3f},{ms:.1f},{rss_kb/1024:.0f}")
PY
  done
done
mv "$csv" "$out/results.csv"
/usr/bin/python3 - "$out/results.csv" > "$out/results.md" <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
print("| sequence | system | frames | tracked | ATE rmse [m] | RPE trans [m] | RPE rot [deg] | ms/frame | peak RSS [MB] |")
print("|---|---|---|---|---|---|---|---|---|")
for r in rows:
    print(f"| {r['sequence']} | {r['system']} | {r['frames']} | {r['tracked']} | {r['ate_rmse_m']} | {r['rpe_trans_rmse_m']} | {r['rpe_rot_rmse_deg']} | {r['ms_per_frame']} | {r['peak_rss_mb']} |")
PY
cat "$out/results.md"
