#!/usr/bin/env bash
# Runs every Google Benchmark program of a Release build and writes the results to
# reports/benchmarks/<name>.json and a Markdown summary reports/benchmarks/README.md.
# Heavy: not part of the test run.
#   scripts/bench.sh [BUILD_DIR]
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${1:-$here/build}"
out="$here/reports/benchmarks"
mkdir -p "$out"
mapfile -t benches < <(find "$build" -type f -executable -name 'bench_*' | sort)
[ ${#benches[@]} -gt 0 ] || { echo "bench: no bench_* programs under $build" >&2; exit 1; }
summary="$out/README.md.tmp"
{
  echo "# Benchmarks"
  echo
  echo "Written by \`scripts/bench.sh\` on $(date -u +%Y-%m-%d), $(nproc) cores,"
  echo "$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'). Each benchmark runs on one thread;"
  echo "times are the median of 3 repetitions."
  echo
  echo "| program | benchmark | time | CPU |"
  echo "|---|---|---|---|"
} > "$summary"
for b in "${benches[@]}"; do
  name="$(basename "$b")"
  echo "bench: $name"
  "$b" --benchmark_repetitions=3 --benchmark_report_aggregates_only=true \
       --benchmark_out="$out/$name.json.tmp" --benchmark_out_format=json >/dev/null
  mv "$out/$name.json.tmp" "$out/$name.json"
  /usr/bin/python3 - "$out/$name.json" "$name" >> "$summary" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
for r in d["benchmarks"]:
    if r.get("aggregate_name") != "median":
        continue
    print(f"| {sys.argv[2]} | {r['run_name']} | {r['real_time']:.3g} {r['time_unit']} | {r['cpu_time']:.3g} {r['time_unit']} |")
PY
done
mv "$summary" "$out/README.md"
echo "bench: wrote $out/README.md"
