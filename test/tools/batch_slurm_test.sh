#!/usr/bin/env bash
# The small batch through a real Slurm scheduler (ctest tools/batch_slurm, label heavy:
# not in the default run). Starts a single-node cluster on this machine
# (scripts/slurm_local.sh: slurm-wlm + munge, as root), runs
# `inspectmap batch pipelines/batch/small.yaml --slurm`, checks that every run went
# through sbatch and that the table is the local one, stops the cluster.
#   test/tools/batch_slurm_test.sh INSPECTMAP_BINARY SOURCE_DIR
set -euo pipefail
bin="$1"; src="$2"
work="$(mktemp -d)"
cluster="$work/slurm"
trap '"$src/scripts/slurm_local.sh" stop "$cluster" >/dev/null 2>&1 || true; rm -rf "$work"' EXIT
"$src/scripts/slurm_local.sh" start "$cluster"
export SLURM_CONF="$cluster/slurm.conf"
export INSPECTMAP_SHARED_DATA="${INSPECTMAP_SHARED_DATA:?set by ctest}"
"$bin" batch "$src/pipelines/batch/small.yaml" --out "$work/b" --slurm | tee "$work/out.txt"
grep -q "8 runs (0 failed)" "$work/out.txt"
# One sbatch job per run and per simulated data set.
jobs=$(ls "$work/b/logs/slurm" | wc -l)
[ "$jobs" -eq 9 ] || { echo "expected 9 Slurm jobs, found $jobs"; exit 1; }
grep -q "| tum_fr1_xyz_first37_rgbd | 0.0052 (Δ 0.0000) | \*\*0.0050 (Δ 0.0000)\*\* | 0.0054 |" "$work/b/compare/table.md"
grep -q "| office_6s |" "$work/b/compare/table.md"
echo "batch_slurm: ok ($jobs Slurm jobs)"
