#!/bin/bash
# One shard of a tiltsweep sweep per Slurm array task (docs/cluster.md). Normally submitted by
# submit.sh, which also queues the merge job:
#
#   sbatch --array=0-$((N - 1)) array.sbatch SWEEP RESULTS
#
# Task K of an N-task array runs `tiltsweep run SWEEP --shard slurm`, i.e. shard K/N (tiltsweep
# reads SLURM_ARRAY_TASK_ID/MIN/STEP/COUNT), into RESULTS/task-K. To rerun single shards of a
# 0-based N-task array, give N explicitly (the array's own task count is then not N):
#
#   sbatch --array=2,5 --export=ALL,TILTSWEEP_SHARDS=N array.sbatch SWEEP RESULTS
#
# Every task resumes what its directory already holds, so a requeued or rerun task does not
# redo finished points. Environment: TILTSWEEP (the binary, default `tiltsweep` on PATH).
#SBATCH --job-name=tiltsweep
#SBATCH --cpus-per-task=1
set -euo pipefail

if [[ $# -ne 2 ]]; then
    echo "usage: sbatch --array=0-<N-1> $0 SWEEP RESULTS" >&2
    exit 2
fi
sweep=$1
results=$2
tiltsweep=${TILTSWEEP:-tiltsweep}
if [[ -z ${SLURM_ARRAY_TASK_ID:-} ]]; then
    echo "$0: not a Slurm array task (SLURM_ARRAY_TASK_ID is not set); submit with --array" >&2
    exit 2
fi
if [[ -n ${TILTSWEEP_SHARDS:-} ]]; then
    shard="$SLURM_ARRAY_TASK_ID/$TILTSWEEP_SHARDS"
else
    shard=slurm
fi
out="$results/task-$SLURM_ARRAY_TASK_ID"
echo "tiltsweep array task $SLURM_ARRAY_TASK_ID (shard $shard) of job ${SLURM_ARRAY_JOB_ID:-?} on $(hostname) into $out"
exec "$tiltsweep" run "$sweep" --shard "$shard" --out "$out" --jobs "${SLURM_CPUS_PER_TASK:-1}" --resume
