#!/usr/bin/env bash
# The keyframe SLAM core's defaults' validation suite (issue 14): stereo and monocular
# tracking on the 11 simulated EuRoC replays (configs/sim/euroc/: each sequence's REAL
# motion in the simulated vicon room / machine hall, stereo 752x480 at 20 Hz, 60 s), the
# real KITTI 07 slice (mono, seeds 0-3) and the real EuRoC V1_01 slice (stereo, still),
# each with every candidate setting in VARIANTS, so that a default is chosen on the
# whole suite and never on one run. Accuracy only (two runs at a time); the speed of the
# default is scripts/slam_bench.sh's, on one core.
#
#   scripts/slam_suite.sh OUT_DIR
#
# Environment: INSPECTMAP_BIN (default build/tools/inspectmap), INSPECTMAP_SHARED_DATA
# (default ../shared/data), SIM_DIR=DIR reuses the stereo renderings of an earlier
# `INSPECTMAP_BENCH_SIM_STEREO=1 scripts/vio_bench.sh DIR` (DIR/<name>/sim; otherwise
# they are rendered into OUT_DIR, ~20 min on 2 cores), VARIANTS (default "default:";
# entries "name:--set a=b,c=d" separated by spaces), JOBS (default 2). Heavy: not part
# of the test run. Writes OUT_DIR/suite.md and OUT_DIR/suite.csv (ATE: SE(3) for stereo,
# Sim(3) for mono, over every frame with a pose; frames tracked; scale of the Sim(3) fit).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bin="${INSPECTMAP_BIN:-$here/build/tools/inspectmap}"
data="${INSPECTMAP_SHARED_DATA:-$here/../shared/data}"
out="${1:?usage: scripts/slam_suite.sh OUT_DIR}"
mkdir -p "$out"
out="$(cd "$out" && pwd)"
sim_root="${SIM_DIR:-$out}"
jobs="${JOBS:-2}"
read -ra variants <<< "${VARIANTS:-default:}"

# name|system|dataset|extra track arguments|reference|align
cases=()
for f in "$here"/configs/sim/euroc/*.yaml; do
  name="$(basename "$f" .yaml)"
  case "$name" in *_real_imu) continue ;; esac  # the same images as their synthetic-IMU twin
  sim="$sim_root/$name/sim"
  if [ ! -f "$sim/.done" ]; then
    mkdir -p "$sim_root/$name"
    sed -e "s#world: ../worlds/#world: $here/configs/sim/worlds/#" -e "s#^  stereo: false#  stereo: true#" \
        -e "s#: ../../../../shared/data#: $data#" "$f" > "$sim_root/$name/scenario.yaml"
    "$bin" simulate --scenario "$sim_root/$name/scenario.yaml" --out "$sim" --force --quiet > /dev/null
    touch "$sim/.done"
  fi
  gt="$sim/mav0/state_groundtruth_estimate0/data.csv"
  cases+=("${name}_stereo|stereo|$sim||$gt|se3" "${name}_mono|mono|$sim||$gt|sim3")
done
kitti="$data/kitti/07_first160"
for seed in 0 1 2 3; do
  cases+=("kitti07_mono_seed$seed|mono|$kitti|--config $here/configs/slam/kitti_mono.yaml --set mono.init.seed=$seed|$kitti/poses_07_first160_from_egusa.txt|sim3")
done
cases+=("euroc_v101_static_stereo|stereo|$data/euroc/V1_01_easy_first95||$data/euroc/groundtruth/V1_01_easy.txt|se3")

# One line per (variant, case) for the runner: variant name, its --set list, the case.
list="$out/.jobs"
: > "$list"
for v in "${variants[@]}"; do
  for c in "${cases[@]}"; do printf '%s\t%s\n' "$v" "$c" >> "$list"; done
done

run_one() {  # "variant<TAB>case"
  local v="${1%%$'\t'*}" c="${1#*$'\t'}"
  local vname="${v%%:*}" vset="${v#*:}"
  IFS='|' read -r name system ds extra ref align <<< "$c"
  local run="$out/$vname/$name"
  local args=(--quiet --system "$system" --dataset "$ds" --out "$run" --force)
  # shellcheck disable=SC2206
  [ -n "$extra" ] && args+=($extra)
  local kv
  IFS=',' read -ra kv <<< "$vset"
  for k in "${kv[@]}"; do args+=(--set "$k"); done
  mkdir -p "$out/$vname"
  if ! "$bin" --prefetch 0 track "${args[@]}" > "$run.log" 2>&1; then
    echo "slam_suite: $vname/$name failed: $(tail -1 "$run.log")"; return 0
  fi
  local eval_args=(--no-plots --ref "$ref" --est "$run/trajectory.txt" --align "$align" --out "$run/eval")
  [ -f "$ds/times.txt" ] && eval_args+=(--ref-kitti-times "$ds/times.txt")
  [ "$align" = se3 ] && eval_args+=(--interpolate)
  "$bin" eval "${eval_args[@]}" > /dev/null
}
export -f run_one
export out bin
tr '\n' '\0' < "$list" | xargs -0 -P "$jobs" -I{} bash -c 'run_one "$1"' _ {}

/usr/bin/python3 - "$out" "$list" <<'PY'
import csv, json, os, sys
out, listing = sys.argv[1], sys.argv[2]
rows = []
for line in open(listing):
    v, c = line.rstrip("\n").split("\t")
    vname = v.split(":", 1)[0]
    name, system, ds, extra, ref, align = c.split("|")
    run = os.path.join(out, vname, name)
    row = {"variant": vname, "case": name, "system": system, "frames": "", "tracked": "", "ate_m": "",
           "scale": ""}
    try:
        s = json.load(open(os.path.join(run, "summary.json")))
    except OSError:
        rows.append(row)
        continue
    row["frames"] = s.get("frames_processed", "")
    row["tracked"] = s.get("tracked", "")
    try:
        m = json.load(open(os.path.join(run, "eval", "metrics.json")))
        row["ate_m"] = f'{m["ate"]["translation_m"]["rmse"]:.4f}'
        row["scale"] = f'{m["alignment"]["scale"]:.4f}'
    except OSError:
        pass
    rows.append(row)
keys = list(rows[0].keys()) if rows else []
with open(os.path.join(out, "suite.csv.tmp"), "w", newline="") as f:
    w = csv.DictWriter(f, fieldnames=keys)
    w.writeheader()
    w.writerows(rows)
os.replace(os.path.join(out, "suite.csv.tmp"), os.path.join(out, "suite.csv"))
variants = list(dict.fromkeys(r["variant"] for r in rows))
cases = list(dict.fromkeys(r["case"] for r in rows))
by = {(r["variant"], r["case"]): r for r in rows}
def cell(r):
    if not r or not r["ate_m"]:
        return "failed"
    t = f' ({r["tracked"]}/{r["frames"]})' if r["tracked"] != "" and r["tracked"] != r["frames"] else ""
    return r["ate_m"] + t
lines = ["| case | " + " | ".join(variants) + " |", "|---|" + "---|" * len(variants)]
for c in cases:
    lines.append(f"| {c} | " + " | ".join(cell(by.get((v, c))) for v in variants) + " |")
for system in ("stereo", "mono"):
    means = []
    for v in variants:
        a = [float(r["ate_m"]) for r in rows if r["variant"] == v and r["system"] == system and r["ate_m"]
             and not r["case"].startswith("kitti") and not r["case"].startswith("euroc_")]
        n = sum(1 for r in rows if r["variant"] == v and r["system"] == system
                and not r["case"].startswith("kitti") and not r["case"].startswith("euroc_"))
        means.append(f"{sum(a) / len(a):.4f} (max {max(a):.4f}, {len(a)}/{n} runs)" if a else "-")
    lines.append(f"| mean, simulated {system} | " + " | ".join(means) + " |")
kitti = []
for v in variants:
    a = [float(r["ate_m"]) for r in rows if r["variant"] == v and r["case"].startswith("kitti") and r["ate_m"]]
    kitti.append(f"{sum(a) / len(a):.4f} ({len(a)} seeds)" if a else "-")
lines.append("| mean, KITTI 07 mono | " + " | ".join(kitti) + " |")
open(os.path.join(out, "suite.md"), "w").write("\n".join(lines) + "\n")
print("\n".join(lines))
PY
