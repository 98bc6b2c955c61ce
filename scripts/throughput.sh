#!/usr/bin/env bash
# Whole-run throughput (issue 23, docs/throughput.md): wall time, CPU time, peak memory
# and real-time factor (recording seconds / wall seconds) of every tracking system on
# the shared real slices and on long simulated runs, beside the simulator's own speed
# and the OpenCV RGB-D odometry baseline (`inspectmap baseline opencv-rgbd`). Each
# command runs as its own process under /usr/bin/time on an otherwise idle machine.
# Writes reports/benchmarks/throughput.md and .csv.
#
#   scripts/throughput.sh [WORK]       # default /tmp/inspectmap-throughput
#
# Environment: INSPECTMAP_BIN (default build/tools/inspectmap), DATA (default
# ../shared/data), REUSE=1 keeps simulated runs already in WORK, PREFETCH_ROWS=0 skips
# the rows repeated with --prefetch 0, SHORT=1 simulates 1/6 of each long run (a quick
# check of the script, not the reported figures), TABLE_ONLY=1 only re-makes the table
# from WORK/rows.tsv.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"
work="${1:-/tmp/inspectmap-throughput}"
bin="${INSPECTMAP_BIN:-$here/build/tools/inspectmap}"
data="${DATA:-$here/../shared/data}"
mkdir -p "$work"
rows="$work/rows.tsv"
scale=1
[ "${SHORT:-0}" = 1 ] && scale=6

# timed LABEL DATASET_FOR_DURATION OUT -- COMMAND...: runs COMMAND, appends one row.
timed() {
  local label="$1" dataset="$2" out="$3"
  shift 4
  rm -rf "$out"
  local t="$work/time.txt"
  if ! /usr/bin/time -f "%e %U %S %M" -o "$t" "$@" > "$work/last.log" 2>&1; then
    echo "throughput: $label failed:" >&2
    tail -n 5 "$work/last.log" >&2
    exit 1
  fi
  local info="$out.info.json"
  if [ -n "$dataset" ]; then "$bin" info "$dataset" --json "$info" > /dev/null 2>&1 || echo '{}' > "$info"
  else echo '{}' > "$info"; fi
  printf '%s\t%s\t%s\t%s\t%s\n' "$label" "$out" "$(cat "$t")" "$info" "$*" >> "$rows"
  echo "throughput: $label: $(cat "$t" | awk '{printf "%.1f s wall, %.1f s CPU, %.0f MiB", $1, $2+$3, $4/1024}')"
}

sim() {  # sim NAME SCENARIO DURATION [--set ...]
  local name="$1" scenario="$2" duration="$3"
  shift 3
  local d
  d=$(/usr/bin/python3 -c "print(round($duration / $scale, 3))")
  if [ "${REUSE:-0}" = 1 ] && [ -f "$work/$name.complete" ]; then return; fi
  timed "simulate $name" "$work/$name" "$work/$name" -- "$bin" simulate --scenario "$scenario" --out "$work/$name" \
        --duration "$d" "$@"
  touch "$work/$name.complete"
}

if [ "${TABLE_ONLY:-0}" != 1 ]; then
: > "$rows"
# Simulated runs: a TUM-layout hand-held RGB-D sweep over the desk (30 Hz, 640x480;
# its waypoints end after 14.7 s), the real V1_01 motion in the vicon room as EuRoC stereo
# (752x480, 20 Hz, no depth), and the whole 212 s corridor inspection (stereo, depth,
# IMU, wheels; 15 Hz).
sim desk configs/sim/office_desk_handheld.yaml 24
sim vicon60 configs/sim/vicon_room_replay.yaml 60
sim corridor configs/sim/corridor_robot.yaml 212 --set camera.stereo=true

tum="$data/tum/rgbd_dataset_freiburg1_xyz"
# A full-length real RGB-D run: the 37 real fr1/xyz frames played forwards and back
# (ping-pong) to 800 frames at 30 Hz, as long as the whole fr1/xyz recording (26.7 s).
# The images are the real PNGs (symbolic links); only the stamps are new.
pingpong="$work/rgbd_dataset_freiburg1_xyz_pingpong"  # (the name says fr1: inspectmap info)
rm -rf "$pingpong" && mkdir -p "$pingpong"
ln -s "$tum/rgb" "$pingpong/rgb" && ln -s "$tum/depth" "$pingpong/depth"
/usr/bin/python3 - "$tum" "$pingpong" <<'PY'
import sys
src, dst = sys.argv[1], sys.argv[2]
def rows(name):
    return [l.split() for l in open(f"{src}/{name}") if l.strip() and not l.startswith("#")]
rgb, depth = rows("rgb.txt"), rows("depth.txt")
order = []
while len(order) < 800:
    order += list(range(len(rgb))) + list(range(len(rgb) - 2, 0, -1))
t0 = float(rgb[0][0])
with open(f"{dst}/rgb.txt", "w") as fr, open(f"{dst}/depth.txt", "w") as fd:
    fr.write("# fr1/xyz slice played forwards and back\n")
    fd.write("# fr1/xyz slice played forwards and back\n")
    for k, i in enumerate(order[:800]):
        t = t0 + k / 30.0
        j = min(range(len(depth)), key=lambda j: abs(float(depth[j][0]) - float(rgb[i][0])))
        fr.write(f"{t:.6f} {rgb[i][1]}\n")
        fd.write(f"{t - 0.005:.6f} {depth[j][1]}\n")
PY
desk="$data/tum/rgbd_dataset_freiburg1_desk"
euroc="$data/euroc/V1_01_easy_first95"
kitti="$data/kitti/07_first160"
track() {  # track LABEL DATASET OUT [args...]
  local label="$1" dataset="$2" out="$3"
  shift 3
  timed "$label" "$dataset" "$out" -- "$bin" "$@" --out "$out" --quiet
}
track "track rgbd: TUM fr1/xyz (real)" "$tum" "$work/t_tum_xyz" track --dataset "$tum"
track "track rgbd: TUM fr1/desk (real)" "$desk" "$work/t_tum_desk" track --dataset "$desk"
track "track rgbd: TUM fr1/xyz real images, 800 frames ping-pong" "$pingpong" "$work/t_tum_pingpong" track \
      --dataset "$pingpong" --tum-preset fr1
track "track stereo: EuRoC V1_01 first 95 (real)" "$euroc" "$work/t_euroc_stereo" track --dataset "$euroc" --system stereo
track "track vio: EuRoC V1_01 first 95 (real)" "$euroc" "$work/t_euroc_vio" track --dataset "$euroc" --system vio
track "track mono: KITTI 07 first 160 (real)" "$kitti" "$work/t_kitti_mono" track --dataset "$kitti" --system mono
track "track rgbd: desk sweep (sim)" "$work/desk" "$work/t_desk" track --dataset "$work/desk" \
      --calibration "$work/desk/calibration.yaml"
track "track stereo: vicon V1_01 replay (sim)" "$work/vicon60" "$work/t_vicon_stereo" track --dataset "$work/vicon60" --system stereo
track "track mono: vicon V1_01 replay (sim)" "$work/vicon60" "$work/t_vicon_mono" track --dataset "$work/vicon60" --system mono
track "track vio: vicon V1_01 replay (sim)" "$work/vicon60" "$work/t_vicon_vio" track --dataset "$work/vicon60" --system vio
for s in rgbd stereo mono vio wheel-rgbd; do
  track "track $s: corridor 212 s (sim)" "$work/corridor" "$work/t_corridor_$s" track --dataset "$work/corridor" --system "$s"
done
if [ "${PREFETCH_ROWS:-1}" = 1 ]; then
  track "track rgbd: desk sweep (sim), --prefetch 0" "$work/desk" "$work/t_desk_p0" --prefetch 0 track \
        --dataset "$work/desk" --calibration "$work/desk/calibration.yaml"
  track "track stereo: vicon V1_01 replay (sim), --prefetch 0" "$work/vicon60" "$work/t_vicon_stereo_p0" --prefetch 0 \
        track --dataset "$work/vicon60" --system stereo
  track "track rgbd: corridor 212 s (sim), --prefetch 0" "$work/corridor" "$work/t_corridor_rgbd_p0" --prefetch 0 \
        track --dataset "$work/corridor" --system rgbd
fi
# After tracking: loop closure + global BA, and every export of the corridor map.
timed "refine: corridor rgbd" "$work/corridor" "$work/r_corridor" -- "$bin" refine --run "$work/t_corridor_rgbd" \
      --out "$work/r_corridor"
timed "export ply,pcd,colmap,octomap,grid: corridor rgbd" "" "$work/e_corridor" -- "$bin" export \
      --run "$work/t_corridor_rgbd" --to ply,pcd,colmap,octomap,grid --set up_axis=z --out "$work/e_corridor"
# The peer: OpenCV contrib's RGB-D odometry (frame to frame, no map) on the same frames.
for d in t_tum_xyz:"$tum" t_desk:"$work/desk" t_corridor:"$work/corridor"; do
  name="${d%%:*}" ds="${d#*:}"
  extra=()
  [ "$name" = t_desk ] && extra=(--calibration "$work/desk/calibration.yaml")
  timed "baseline opencv-rgbd: ${name#t_}" "$ds" "$work/b_${name#t_}" -- "$bin" baseline opencv-rgbd \
        --dataset "$ds" --out "$work/b_${name#t_}" "${extra[@]}"
done

fi

mkdir -p reports/benchmarks
/usr/bin/python3 - "$rows" "$scale" <<'PY'
import json, os, sys
rows_file, scale = sys.argv[1], int(sys.argv[2])
def load(p):
    try:
        return json.load(open(p))
    except Exception:
        return {}
out = []
for line in open(rows_file):
    label, folder, times, info, cmd = line.rstrip("\n").split("\t")
    wall, user, sys_s, rss_kb = (float(x) for x in times.split())
    inf = load(info)
    summ = load(os.path.join(folder, "summary.json"))
    timing = load(os.path.join(folder, "timing.json"))
    # The recording: the first camera stream, first to last frame plus one frame period.
    cam = next((s for s in inf.get("streams", []) if s.get("kind") == "camera"), None)
    duration = frames = None
    if cam and cam.get("rate_hz"):
        frames = cam["count"]
        duration = cam["last_s"] - cam["first_s"] + 1.0 / cam["rate_hz"]
    track = label.startswith("track")
    ms = timing.get("ms_per_frame", {}).get("total_mean") if track else None
    rt = duration / wall if duration and wall > 0 else None
    fps = frames / wall if frames and wall > 0 else None
    out.append(dict(label=label, frames=frames, duration=duration, wall=wall, cpu=user + sys_s,
                    rss=rss_kb / 1024.0, rt=rt, fps=fps, ms=ms, tracked=summ.get("tracked", "") if track else ""))
csv = ["label,frames,recording_s,wall_s,cpu_s,peak_rss_mib,real_time_factor,frames_per_s,tracker_ms_per_frame,tracked"]
md = ["# Whole-run throughput (scripts/throughput.sh)", "",
      f"{os.cpu_count()} cores, {open('/proc/cpuinfo').read().split('model name')[1].split(':')[1].splitlines()[0].strip()}. "
      "Each command is one process under `/usr/bin/time` on an idle machine: wall and CPU seconds (user + "
      "system), peak resident memory, and the real-time factor = the recording's duration (first to last "
      "frame of the first camera, `inspectmap info`) / wall time; frames/s counts that camera's frames. `ms/frame` is the tracker's own mean of its stages "
      "(timing.json). Goal (issue 23): every tracking system >= 3x real time.", ""]
if scale != 1:
    md.append(f"**SHORT run: the simulated runs are 1/{scale} of their length; not the reported figures.**\n")
md += ["| run | frames | recording [s] | wall [s] | CPU [s] | peak [MiB] | x real time | frames/s | ms/frame (stages) | tracked |",
       "|---|---|---|---|---|---|---|---|---|---|"]
def f(x, d=1):
    return "" if x is None or x == "" else (f"{x:.{d}f}" if isinstance(x, float) else str(x))
for r in out:
    csv.append(",".join(str(v) if v is not None else "" for v in
                        (r["label"].replace(",", ";"), r["frames"], r["duration"], r["wall"], round(r["cpu"], 2),
                         round(r["rss"]), r["rt"] and round(r["rt"], 2), r["fps"] and round(r["fps"], 1),
                         r["ms"] and round(r["ms"], 2), r["tracked"])))
    md.append(f"| {r['label']} | {f(r['frames'])} | {f(r['duration'])} | {f(r['wall'])} | {f(r['cpu'])} | "
              f"{f(r['rss'], 0)} | {f(r['rt'], 2)} | {f(r['fps'], 1)} | {f(r['ms'], 1)} | {r['tracked']} |")
open("reports/benchmarks/throughput.csv", "w").write("\n".join(csv) + "\n")
open("reports/benchmarks/throughput.md", "w").write("\n".join(md) + "\n")
print("\n".join(md))
PY
