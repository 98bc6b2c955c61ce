#!/usr/bin/env bash
# Every command twice (issue 22, docs/reliability.md): each inspectmap command runs on a
# short simulated input first with --threads 2, then again with --threads 1 in the same
# place; their outputs are compared byte for byte, apart from the files that hold
# timings and dates by design (timing.json, timing.csv, and a pipeline run's records).
# Writes reports/reliability/determinism.md; exits 1 when any output differs.
#   scripts/determinism.sh [WORK]        # default /tmp/inspectmap-determinism
# Environment: INSPECTMAP_BIN (default build/tools/inspectmap).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"
work="${1:-/tmp/inspectmap-determinism}"
bin="${INSPECTMAP_BIN:-$here/build/tools/inspectmap}"
rm -rf "$work"
mkdir -p "$work/out" "$work/first"
rows=()
failed=0

record_file() {  # timings and dates by design (a pipeline run's manifest.json: its records)
  case "$(basename "$1")" in timing.json|timing.csv) return 0 ;; esac
  [ -f "$(dirname "$1")/.pipeline/state.json" ] && [ "$(basename "$1")" = manifest.json ] && return 0
  case "$1" in */.pipeline/state.json|*/pipeline.log|*/report/index.html|*/report/report.md) return 0 ;; esac
  return 1
}

# twice NAME ARGS... : ARGS with @OUT@ for the output path ($work/out/NAME).
twice() {
  local name="$1"
  shift
  local out="$work/out/$name" args=() a
  for a in "$@"; do args+=("${a//@OUT@/$out}"); done
  local t0=$SECONDS
  if ! "$bin" --threads 2 "${args[@]}" > "$work/$name.log.1" 2>&1; then
    echo "determinism: $name failed (see $work/$name.log.1)"
    rows+=("| $name | \`${args[0]} ${args[1]:-}\` | failed | - |")
    failed=1
    return
  fi
  mv "$out" "$work/first/$name"
  "$bin" --threads 1 "${args[@]}" > "$work/$name.log.2" 2>&1
  local files=0 differ=() f rel
  if [ -d "$out" ]; then
    while IFS= read -r f; do
      rel="${f#$out/}"
      record_file "$f" && continue
      files=$((files + 1))
      cmp -s "$f" "$work/first/$name/$rel" || differ+=("$rel")
    done < <(find "$out" -type f | sort)
    while IFS= read -r f; do
      rel="${f#$work/first/$name/}"
      [ -e "$out/$rel" ] || record_file "$f" || differ+=("$rel (first run only)")
    done < <(find "$work/first/$name" -type f | sort)
  else
    files=1
    cmp -s "$out" "$work/first/$name" || differ+=("$(basename "$out")")
  fi
  local verdict="identical"
  if [ ${#differ[@]} -gt 0 ]; then verdict="DIFFER: ${differ[*]}"; failed=1; fi
  echo "determinism: $name: $files files, $verdict ($((SECONDS - t0)) s)"
  local shown="${args[*]}"
  shown="${shown//$work\/out\//}"
  shown="${shown//$here\//}"
  rows+=("| $name | \`$shown\` | $files | $verdict |")
}

twice sim_desk simulate --scenario configs/sim/office_desk_handheld.yaml --duration 4 --out @OUT@
twice sim_desk2 simulate --scenario configs/sim/office_desk_handheld.yaml --duration 4 --seed 2 --out @OUT@
twice sim_vicon simulate --scenario configs/sim/vicon_room_stereo.yaml --duration 6 --out @OUT@
twice sim_corridor simulate --scenario configs/sim/corridor_robot.yaml --duration 6 --out @OUT@
twice rgbd track --dataset "$work/out/sim_desk" --system rgbd --out @OUT@ --quiet
twice rgbd2 track --dataset "$work/out/sim_desk2" --system rgbd --out @OUT@ --quiet
twice mono track --dataset "$work/out/sim_desk" --system mono --out @OUT@ --quiet
twice stereo track --dataset "$work/out/sim_vicon" --system stereo --out @OUT@ --quiet
twice vio track --dataset "$work/out/sim_vicon" --system vio --out @OUT@ --quiet
twice wheel track --dataset "$work/out/sim_corridor" --system wheel-rgbd --out @OUT@ --quiet
twice refine refine --run "$work/out/rgbd" --out @OUT@
twice export export --run "$work/out/rgbd" --to all --out @OUT@
twice eval eval --ref "$work/out/sim_desk/groundtruth.txt" --est "$work/out/rgbd/trajectory.txt" --out @OUT@
twice localise localise --map "$work/out/rgbd" --dataset "$work/out/sim_desk2" --out @OUT@ --quiet
twice merge merge "$work/out/rgbd" "$work/out/rgbd2" --out @OUT@
twice opencv_rgbd baseline opencv-rgbd --dataset "$work/out/sim_desk" --out @OUT@
twice wheel_odometry baseline wheel-odometry --dataset "$work/out/sim_corridor" --out @OUT@
imgs=("$work/out/sim_desk/rgb/"*.png)
twice features_detect features detect "${imgs[0]}" --out @OUT@
twice features_match features match "${imgs[0]}" "${imgs[1]}" --out @OUT@
twice vocab vocab train --images "$work/out/sim_desk/rgb" --branching 4 --depth 2 --out @OUT@
twice pipeline run pipelines/demo.yaml --set duration=3 --out @OUT@

mkdir -p reports/reliability
{
  echo "# Every command twice (scripts/determinism.sh)"
  echo
  echo "Each command on a short simulated input, first with \`--threads 2\`, then with \`--threads 1\` in the"
  echo "same place; files compared byte for byte (timing.json, timing.csv and a pipeline's records apart)."
  echo
  echo "| step | command | files compared | result |"
  echo "|---|---|---|---|"
  printf '%s\n' "${rows[@]}"
} > reports/reliability/determinism.md
cat reports/reliability/determinism.md
exit $failed
