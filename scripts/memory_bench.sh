#!/usr/bin/env bash
# Peak memory of long runs (issue 22): pipelines/memory.yaml (the 212 s, 3180-frame
# corridor inspection, tracked by every system, refined and exported), then one table
# of each stage's peak resident memory, seconds and frames from RUN/manifest.json and
# the stages' summaries, in reports/memory/results.md and .csv.
#   scripts/memory_bench.sh [RUN]       # default /tmp/inspectmap-memory
# Environment: BUILD_DIR (default build), LIMIT_MB (default 2048: a stage above fails).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"
run="${1:-/tmp/inspectmap-memory}"
bin="${INSPECTMAP_BIN:-$here/${BUILD_DIR:-build}/tools/inspectmap}"
limit="${LIMIT_MB:-2048}"
/usr/bin/time -v "$bin" run pipelines/memory.yaml --out "$run" --force 2> "$run.time" | tail -n 14
mkdir -p reports/memory
python3 - "$run" "$limit" <<'PY'
import json, os, sys
run, limit = sys.argv[1], float(sys.argv[2])
m = json.load(open(os.path.join(run, "manifest.json")))
rows, worst = [], 0.0
for s in m["stages"]:
    name, peak = s["name"], s.get("peak_rss_mb", 0.0)
    summ = os.path.join(run, name, "summary.json")
    frames = ""
    if os.path.exists(summ):
        j = json.load(open(summ))
        frames = j.get("frames_processed", j.get("images", ""))
    rows.append((name, s["command"], " ".join(a for a in s["argv"][1:] if not a.startswith("/"))[:60],
                 frames, round(s.get("seconds", 0.0), 1), round(peak)))
    worst = max(worst, peak)
with open("reports/memory/results.csv", "w") as f:
    f.write("stage,command,frames,seconds,peak_rss_mb\n")
    for r in rows: f.write(f"{r[0]},{r[1]},{r[3]},{r[4]},{r[5]}\n")
with open("reports/memory/results.md", "w") as f:
    f.write("# Peak memory of long runs (scripts/memory_bench.sh)\n\n")
    f.write("`inspectmap run pipelines/memory.yaml`: the corridor inspection (configs/sim/corridor_robot.yaml, "
            "212 s, 3180 frames at 15 Hz, stereo + depth + IMU + wheels), one stage per system; peak resident "
            f"memory per stage as the runner records it (VmHWM, reset before each stage), limit {limit:.0f} MiB.\n\n")
    f.write("| stage | command | frames | seconds | peak memory [MiB] |\n|---|---|---|---|---|\n")
    for r in rows: f.write(f"| {r[0]} | {r[1]} | {r[3]} | {r[4]} | {r[5]} |\n")
    f.write(f"\nWorst stage: {worst:.0f} MiB.\n")
print(open("reports/memory/results.md").read())
sys.exit(0 if worst <= limit else 1)
PY
