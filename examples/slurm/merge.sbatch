#!/usr/bin/env bash
# Merge step of a sharded railcurve run (sweep.sbatch or roughness.sbatch): checks that all N
# shards in $OUT are present and of one run, then writes the report of the unsharded run
# (sweep: $OUT/sweep.csv and plots; roughness: percentiles.csv, realisations.csv, ...).
# Exit 2 with a message naming the missing shards if some are absent.
#
# Submit it as a job that starts once every task of the array job $jid has succeeded:
#
#   sbatch --dependency=afterok:"$jid" --chdir="$OUT" --output="$OUT/merge-%j.out" \
#         examples/slurm/merge.sbatch
#
# If a shard failed, afterok is never satisfied and the merge stays pending (reason
# DependencyNeverSatisfied) unless the cluster sets DependencyParameters=kill_invalid_depend:
# re-run the failed shards (`N=4 sbatch --array=2 sweep.sbatch`, same parameters) and merge
# again, e.g. `sbatch merge.sbatch` or simply `railcurve sweep-merge $OUT`.
#
# Environment: RAILCURVE (default `railcurve` on PATH), OUT (default railcurve-sweep).
#
#SBATCH --job-name=railcurve-merge
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
#SBATCH --time=00:30:00
set -euo pipefail

RAILCURVE=${RAILCURVE:-railcurve}
OUT=${OUT:-railcurve-sweep}

if ! command -v "$RAILCURVE" > /dev/null; then
    echo "merge.sbatch: the railcurve binary '$RAILCURVE' was not found on $(hostname): set RAILCURVE" >&2
    exit 2
fi
echo "merge.sbatch: job ${SLURM_JOB_ID:-?} on $(hostname): $RAILCURVE sweep-merge $OUT"
exec "$RAILCURVE" sweep-merge "$OUT"
