#!/usr/bin/env bash
# The RGB-D defaults' validation suite (issue 20): every real TUM slice plus simulated
# hand-held runs that replay REAL TUM camera motions (configs/sim/tum_replay/*.yaml: the
# first 25 s of fr1/desk, fr1/desk2, fr1/room, fr2/desk and fr3/structure_texture_near
# in the office, with motion blur, auto-exposure, depth noise and a depth camera 15 ms
# ahead of the colour one), each tracked with every candidate setting of the defaults
# in question, so that a default is chosen on the whole suite and never on one slice.
#
#   scripts/rgbd_suite.sh OUT_DIR
#
# Environment: INSPECTMAP_BIN (default build/tools/inspectmap), DATA (default
# ../shared/data), REUSE=1 keeps simulated runs already in OUT_DIR, VARIANTS (default
# below: "name:--set a=b,..." entries separated by spaces). Heavy (simulates 5 x 25 s at
# 30 Hz with 4-sample motion blur, about 6 minutes, then 7 x 4 tracking runs): not part
# of the test run. Writes OUT_DIR/suite.md and OUT_DIR/suite.csv (ATE se3 with the
# reference interpolated at the estimate's stamps, RPE over one frame, ms per frame).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bin="${INSPECTMAP_BIN:-$here/build/tools/inspectmap}"
data="${DATA:-$here/../shared/data}"
out="${1:?usage: scripts/rgbd_suite.sh OUT_DIR}"
mkdir -p "$out"
read -ra variants <<< "${VARIANTS:-default: time_offset:depth.compensate_time_offset=true dense_on:dense.enabled=true dense_on+time_offset:dense.enabled=true,depth.compensate_time_offset=true}"

# name|dataset|extra track arguments|ground truth
cases=()
for slice in rgbd_dataset_freiburg1_xyz rgbd_dataset_freiburg1_desk; do
  cases+=("real_fr${slice#rgbd_dataset_freiburg}|$data/tum/$slice||$data/tum/$slice/groundtruth.txt")
done
for scenario in "$here"/configs/sim/tum_replay/*.yaml; do
  name="$(basename "$scenario" .yaml)"
  sim="$out/sim_$name"
  if [ "${REUSE:-0}" != 1 ] || [ ! -f "$sim/.done" ]; then
    "$bin" simulate --scenario "$scenario" --out "$sim" --force --quiet > /dev/null
    touch "$sim/.done"
  fi
  cases+=("sim_$name|$sim|--calibration $sim/calibration.yaml|$sim/groundtruth.txt")
done

csv="$out/suite.csv.tmp"
echo "case,variant,frames,tracked,ate_m,rpe_trans_m,rpe_rot_deg,ms_per_frame" > "$csv"
for c in "${cases[@]}"; do
  IFS='|' read -r name ds extra gt <<< "$c"
  for v in "${variants[@]}"; do
    vname="${v%%:*}" sets="${v#*:}"
    args=()
    if [ -n "$sets" ]; then
      IFS=',' read -ra kv <<< "$sets"
      for s in "${kv[@]}"; do args+=(--set "$s"); done
    fi
    run="$out/$name/$vname"
    # shellcheck disable=SC2086
    if ! "$bin" track --quiet --system rgbd --dataset "$ds" $extra "${args[@]}" --out "$run" --force \
         > "$out/.log" 2>&1; then
      echo "rgbd_suite: $name $vname failed:" >&2; tail -3 "$out/.log" >&2
      echo "$name,$vname,,,,,," >> "$csv"
      continue
    fi
    "$bin" eval --ref "$gt" --est "$run/trajectory.txt" --interpolate --out "$run/eval" > /dev/null 2>&1 || true
    /usr/bin/python3 - "$run" "$name" "$vname" >> "$csv" <<'PY'
import json, sys
run, name, variant = sys.argv[1:4]
def load(p):
    try:
        return json.load(open(p))
    except Exception:
        return {}
s, t, m = load(f"{run}/summary.json"), load(f"{run}/timing.json"), load(f"{run}/eval/metrics.json")
ate = m.get("ate", {}).get("translation_m", {}).get("rmse", "")
rpe = (m.get("rpe") or [{}])[0]
rpe_t = rpe.get("translation_m", {}).get("rmse", "")
rpe_r = rpe.get("rotation_deg", {}).get("rmse", "")
ms = t.get("ms_per_frame", {}).get("total_mean", "")
fmt = lambda x, d: f"{x:.{d}f}" if isinstance(x, (int, float)) else ""
print(f"{name},{variant},{s.get('frames_processed', '')},{s.get('tracked', '')},{fmt(ate, 5)},"
      f"{fmt(rpe_t, 5)},{fmt(rpe_r, 3)},{fmt(ms, 1)}")
PY
    echo "rgbd_suite: $name $vname: $(tail -1 "$csv")" >&2
  done
done
mv "$csv" "$out/suite.csv"

# The table: one row per case, one ATE column per variant, and the suite's mean ratio of
# each variant's ATE to the default's (a geometric mean: every case counts the same).
/usr/bin/python3 - "$out/suite.csv" > "$out/suite.md.tmp" <<'PY'
import csv, math, sys
rows = list(csv.DictReader(open(sys.argv[1])))
variants = list(dict.fromkeys(r["variant"] for r in rows))
cases = list(dict.fromkeys(r["case"] for r in rows))
ate = {(r["case"], r["variant"]): r["ate_m"] for r in rows}
tracked = {(r["case"], r["variant"]): (r["tracked"], r["frames"]) for r in rows}
print("| case | " + " | ".join(f"ATE {v} [m]" for v in variants) + " |")
print("|---|" + "---|" * len(variants))
for c in cases:
    vals = [ate.get((c, v), "") for v in variants]
    nums = [float(x) for x in vals if x]
    best = min(nums) if nums else None
    cells = []
    for v, x in zip(variants, vals):
        cell = f"**{x}**" if x and best is not None and float(x) == best else (x or "failed")
        t, n = tracked.get((c, v), ("", ""))
        if x and t != n:
            cell += f" ({t}/{n} tracked)"
        cells.append(cell)
    print(f"| {c} | " + " | ".join(cells) + " |")
base = variants[0]
cells = []
for v in variants:
    logs = [math.log(float(ate[(c, v)]) / float(ate[(c, base)])) for c in cases
            if ate.get((c, v)) and ate.get((c, base)) and float(ate[(c, base)]) > 0]
    cells.append(f"{math.exp(sum(logs) / len(logs)):.3f}" if logs else "")
print("| geometric mean of ATE / the first column's | " + " | ".join(cells) + " |")
PY
mv "$out/suite.md.tmp" "$out/suite.md"
cat "$out/suite.md"
