#!/usr/bin/env bash
# The merge after a heed shard array (deploy/slurm/submit.sh submits it with
# --dependency=afterok on the array): joins OUT_ROOT/shard-* into OUT_ROOT/merged,
# the report of the whole campaign, with a JUnit file of every run beside it.
#
#   sbatch --dependency=afterok:ARRAY_JOB heed-merge.sbatch OUT_ROOT
#SBATCH --job-name=heed-merge
#SBATCH --cpus-per-task=1
#SBATCH --output=heed-merge-%j.out
set -euo pipefail
out_root=${1:?usage: sbatch heed-merge.sbatch OUT_ROOT}
shopt -s nullglob
shards=("$out_root"/shard-*)
[ ${#shards[@]} -gt 0 ] || { echo "heed-merge: no $out_root/shard-* directories" >&2; exit 2; }
exec "${HEED_BIN:-heed}" eval merge "${shards[@]}" --out "$out_root/merged" --junit "$out_root/merged/junit.xml"
