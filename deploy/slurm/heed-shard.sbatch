#!/usr/bin/env bash
# One shard of a heed evaluation campaign, as a task of a Slurm job array:
#
#   sbatch --array=1-N deploy/slurm/heed-shard.sbatch OUT_ROOT [heed eval options...]
#
# Task K of N runs `heed eval CAMPAIGN --shard K/N` (CAMPAIGN: $HEED_CAMPAIGN, default
# safety) into OUT_ROOT/shard-K with as many runs at once as the task has CPUs; every
# task gets the same options (--seeds, --seed, ...), so the shards are disjoint parts of
# one job list. deploy/slurm/submit.sh submits the array and the merge after it.
# $HEED_BIN names the heed executable (default: heed on PATH).
#SBATCH --job-name=heed-shard
#SBATCH --cpus-per-task=2
#SBATCH --output=heed-shard-%A_%a.out
set -uo pipefail
out_root=${1:?usage: sbatch --array=1-N heed-shard.sbatch OUT_ROOT [heed eval options...]}
shift
k=${SLURM_ARRAY_TASK_ID:?not an array task: submit with sbatch --array=1-N}
n=${SLURM_ARRAY_TASK_COUNT:?not an array task: submit with sbatch --array=1-N}
campaign=${HEED_CAMPAIGN:-safety}
dir="$out_root/shard-$k"
"${HEED_BIN:-heed}" eval "$campaign" --shard "$k/$n" --out "$dir" --jobs "${SLURM_CPUS_PER_TASK:-1}" --quiet "$@"
rc=$?
# Exit code 1 with a complete report is the campaign's verdict (a contact found), not a
# failed task: the shard's runs are there to be merged, and merge gives the verdict.
if [ "$rc" = 1 ] && [ -f "$dir/shard.json" ] && [ -f "$dir/summary.json" ]; then rc=0; fi
exit "$rc"
