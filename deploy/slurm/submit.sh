#!/usr/bin/env bash
# Submits a sharded heed sweep to Slurm: an array of N shard tasks
# (heed-shard.sbatch) and a merge job that starts when all of them succeeded
# (--dependency=afterok). Prints the two job ids ("ARRAY_ID MERGE_ID").
#
#   deploy/slurm/submit.sh N OUT_ROOT [heed eval options...]
#   e.g. deploy/slurm/submit.sh 100 /scratch/sweep --seeds 100000 --seed 1
#
# Environment: HEED_BIN, HEED_CAMPAIGN (safety | paper), HEED_ROOT (passed to the
# jobs); SBATCH_* options (e.g. SBATCH_PARTITION) as sbatch reads them.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
n=${1:?usage: submit.sh N OUT_ROOT [heed eval options...]}
out_root=${2:?usage: submit.sh N OUT_ROOT [heed eval options...]}
shift 2
[[ "$n" =~ ^[1-9][0-9]*$ ]] || { echo "submit.sh: N = '$n': expected a positive integer" >&2; exit 2; }
mkdir -p "$out_root"
out_root=$(cd "$out_root" && pwd)
array=$(sbatch --parsable --array="1-$n" --chdir="$out_root" "$here/heed-shard.sbatch" "$out_root" "$@")
array=${array%%;*}
merge=$(sbatch --parsable --dependency="afterok:$array" --chdir="$out_root" "$here/heed-merge.sbatch" "$out_root")
merge=${merge%%;*}
echo "$array $merge"
