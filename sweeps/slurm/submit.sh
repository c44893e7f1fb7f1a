#!/bin/bash
# Submits a tiltsweep sweep as a Slurm job array of N shards plus a dependent merge job
# (docs/cluster.md):
#
#   sweeps/slurm/submit.sh SWEEP RESULTS N [SBATCH_OPTION...]
#
# Array task K (0 <= K < N) evaluates shard K/N of the grid into RESULTS/task-K; the merge job
# joins them into RESULTS/merged once every task succeeded (afterok) and is cancelled when one
# fails (--kill-on-invalid-dep=yes). Chunking: N is the number of array tasks, each a shard of
# about (grid points)/N points, and must not exceed the cluster's MaxArraySize (Slurm's default
# 1001 allows indices 0..1000); a 10^5-point study with N = 1000 gives 100 points per task.
# Extra arguments go to the array's sbatch (e.g. --partition=p --cpus-per-task=4 --time=1:00:00).
# Environment: TILTSWEEP (the binary; default `tiltsweep` on PATH), TILTSWEEP_THROTTLE (at most
# this many tasks at once, Slurm's --array=...%T). Prints the two job ids.
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
if [[ $# -lt 3 ]]; then
    echo "usage: $0 SWEEP RESULTS N [SBATCH_OPTION...]" >&2
    exit 2
fi
sweep=$(realpath "$1")
results=$(realpath -m "$2")
shards=$3
shift 3
if ! [[ $shards =~ ^[0-9]+$ ]] || [[ $shards -lt 1 ]]; then
    echo "$0: N = '$shards' must be a positive integer (the number of shards)" >&2
    exit 2
fi
max_array=$(scontrol show config 2>/dev/null | awk '$1 == "MaxArraySize" { print $3 }' || true)
max_array=${max_array:-1001}
if [[ $shards -gt $max_array ]]; then
    echo "$0: N = $shards array tasks exceed this cluster's MaxArraySize = $max_array;" \
        "use fewer, larger shards (N <= $max_array)" >&2
    exit 2
fi
tiltsweep=$(command -v "${TILTSWEEP:-tiltsweep}") || {
    echo "$0: no tiltsweep binary (set TILTSWEEP or put tiltsweep on PATH)" >&2
    exit 2
}
tiltsweep=$(realpath "$tiltsweep")
mkdir -p "$results/logs"

array_spec="0-$((shards - 1))${TILTSWEEP_THROTTLE:+%$TILTSWEEP_THROTTLE}"
array_job=$(TILTSWEEP=$tiltsweep sbatch --parsable --export=ALL --array="$array_spec" \
    --output="$results/logs/task-%a.out" "$@" "$here/array.sbatch" "$sweep" "$results")
array_job=${array_job%%;*}
merge_job=$(TILTSWEEP=$tiltsweep sbatch --parsable --export=ALL \
    --dependency="afterok:$array_job" --kill-on-invalid-dep=yes \
    --output="$results/logs/merge.out" "$here/merge.sbatch" "$results")
merge_job=${merge_job%%;*}
echo "array $array_job merge $merge_job"
