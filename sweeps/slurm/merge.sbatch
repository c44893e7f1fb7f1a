#!/bin/bash
# Joins the shard directories RESULTS/task-* of a tiltsweep array into RESULTS/merged
# (docs/cluster.md). submit.sh queues it with --dependency=afterok:ARRAY_JOB
# --kill-on-invalid-dep=yes, so it runs only when every array task succeeded and is cancelled
# (not left pending) when one fails. Run by hand it reports missing points and the shards to
# rerun, and exits 1 when any are missing. Environment: TILTSWEEP (default `tiltsweep`).
#SBATCH --job-name=tiltsweep-merge
#SBATCH --cpus-per-task=1
set -euo pipefail
shopt -s nullglob

if [[ $# -ne 1 ]]; then
    echo "usage: sbatch $0 RESULTS" >&2
    exit 2
fi
results=$1
tiltsweep=${TILTSWEEP:-tiltsweep}
shards=("$results"/task-*)
if [[ ${#shards[@]} -eq 0 ]]; then
    echo "$0: no shard directories $results/task-*" >&2
    exit 1
fi
exec "$tiltsweep" merge "${shards[@]}" --out "$results/merged"
