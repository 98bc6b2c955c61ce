#!/usr/bin/env bash
# Peak memory of long runs (issue 22): pipelines/memory.yaml (the 212 s, 3180-frame
# corridor inspection, tracked by every system, refined and exported), then one table
# of each stage's peak resident memory, seconds and frames from RUN/manifest.json and
# the stages' summaries, in reports/memory/results.md and .csv.
#   scripts/memory_bench.sh [RUN]       # default /tmp/inspectmap-memory
# Environment: BUILD_DIR (default build), INSPECTMAP_BIN, LIMIT_MB (default 2048: a stage
# above fails), TABLE_ONLY=1 (only re-make the table from an existing RUN).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"
run="${1:-/tmp/inspectmap-memory}"
bin="${INSPECTMAP_BIN:-$here/${BUILD_DIR:-build}/tools/inspectmap}"
limit="${LIMIT_MB:-2048}"
if [ "${TABLE_ONLY:-0}" != 1 ]; then
  "$bin" run pipelines/memory.yaml --out "$run" --force | tail -n 12
fi
mkdir -p reports/memory
python3 - "$run" "$limit" <<'PY'
import json, os, sys
run, limit = sys.argv[1], float(sys.argv[2])
m = json.load(open(os.path.join(run, "manifest.json")))
rows, worst = [], 0.0
for s in m["stages"]:
    name, peak = s["name"], s.get("peak_rss_mb", 0.0)
    summ = os.path.join(run, name, "summary.json")
    frames = tracked = keyframes = points = ""
    if os.path.exists(summ) and s["command"] == "track":
        j = json.load(open(summ))
        frames = j.get("frames_processed", j.get("images", ""))
        tracked, keyframes, points = j.get("tracked", ""), j.get("keyframes", ""), j.get("map_points", "")
    system = next((s["argv"][i + 1] for i, a in enumerate(s["argv"][:-1]) if a == "--system"), "")
    rows.append((name, (s["command"] + " " + system).strip(), frames, tracked, keyframes, points,
                 round(s.get("seconds", 0.0), 1), round(peak)))
    worst = max(worst, peak)
with open("reports/memory/results.csv", "w") as f:
    f.write("stage,command,frames,tracked,keyframes,map_points,seconds,peak_rss_mb\n")
    for r in rows: f.write(",".join(str(x) for x in r) + "\n")
with open("reports/memory/results.md", "w") as f:
    f.write("# Peak memory of long runs (scripts/memory_bench.sh)\n\n")
    f.write("`inspectmap run pipelines/memory.yaml`: the corridor inspection (configs/sim/corridor_robot.yaml, "
            "212 s, 3180 frames at 15 Hz, stereo + depth + IMU + wheels), one stage per system; peak resident "
            f"memory per stage as the runner records it (VmHWM, reset before each stage), limit {limit:.0f} MiB.\n\n")
    f.write("| stage | command | frames | tracked | keyframes | map points | seconds | peak memory [MiB] |\n"
            "|---|---|---|---|---|---|---|---|\n")
    for r in rows: f.write("| " + " | ".join(str(x) for x in r) + " |\n")
    f.write(f"\nWorst stage: {worst:.0f} MiB. A stage's peak includes what the process still holds from the "
            "stages before it (freed memory the allocator keeps), so it is an upper bound of the stage alone.\n")
print(open("reports/memory/results.md").read())
sys.exit(0 if worst <= limit else 1)
PY
