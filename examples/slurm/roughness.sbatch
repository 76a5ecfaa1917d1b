#!/usr/bin/env bash
# railcurve roughness (Monte Carlo curve entry over random FRA alignment and friction) as a
# Slurm job array: array task I of N computes shard I/N of the realisations and writes
# $OUT/shard-IIIII-of-NNNNN.json; merge.sbatch (`railcurve sweep-merge $OUT`) then writes the
# report of the unsharded run (percentiles.csv, realisations.csv, convergence.csv, ...).
#
#   export OUT=/shared/rough
#   jid=$(sbatch --parsable --array=0-7 --chdir="$OUT" --output="$OUT/rough-%A_%a.out" \
#         examples/slurm/roughness.sbatch)
#   sbatch --dependency=afterok:"$jid" --chdir="$OUT" --output="$OUT/merge-%j.out" \
#         examples/slurm/merge.sbatch
#
# N is $SLURM_ARRAY_TASK_COUNT for an array 0..N-1; set N to re-run only some shards.
# Parameters (environment variables):
#   RAILCURVE     the binary                          (default: `railcurve` on PATH)
#   MODEL         built-in model                       (default: conventional)
#   REALISATIONS  number of realisations               (default: 64)
#   FRA_CLASS     FRA track class 1-6                  (default: 4)
#   MU_RANGE      friction range MIN:MAX               (default: 0.3:0.5)
#   SEED          seed of the study                    (default: 1)
#   OUT           output folder, shared by all shards  (default: railcurve-roughness)
#   N             number of shards                     (default: $SLURM_ARRAY_TASK_COUNT)
# Arguments after the script name go to `railcurve roughness` (e.g. --curve-deg 5
# --spiral-ft 30); they must be the same for every shard.
#
#SBATCH --job-name=railcurve-roughness
#SBATCH --array=0-3
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
#SBATCH --time=02:00:00
set -euo pipefail

RAILCURVE=${RAILCURVE:-railcurve}
MODEL=${MODEL:-conventional}
REALISATIONS=${REALISATIONS:-64}
FRA_CLASS=${FRA_CLASS:-4}
MU_RANGE=${MU_RANGE:-0.3:0.5}
SEED=${SEED:-1}
OUT=${OUT:-railcurve-roughness}

if [[ -z ${SLURM_ARRAY_TASK_ID:-} ]]; then
    echo "roughness.sbatch: SLURM_ARRAY_TASK_ID is not set: submit with sbatch --array=0-(N-1)" >&2
    exit 2
fi
shard=$SLURM_ARRAY_TASK_ID
if [[ -n ${N:-} ]]; then
    count=$N
elif [[ -n ${SLURM_ARRAY_TASK_COUNT:-} ]]; then
    count=$SLURM_ARRAY_TASK_COUNT
    if [[ ${SLURM_ARRAY_TASK_MIN:-0} != 0 || ${SLURM_ARRAY_TASK_MAX:-$((count - 1))} != $((count - 1)) ]]; then
        echo "roughness.sbatch: the array is not 0-$((count - 1)) (min ${SLURM_ARRAY_TASK_MIN:-?}," \
            "max ${SLURM_ARRAY_TASK_MAX:-?}, $count tasks): set N to the number of shards" >&2
        exit 2
    fi
else
    echo "roughness.sbatch: SLURM_ARRAY_TASK_COUNT is not set (Slurm < 18?): set N to the number of shards" >&2
    exit 2
fi
# rayon (railcurve's thread pool) uses the CPUs the job was given, not all of the node's.
export RAYON_NUM_THREADS=${RAYON_NUM_THREADS:-${SLURM_CPUS_PER_TASK:-1}}
if ! command -v "$RAILCURVE" > /dev/null; then
    echo "roughness.sbatch: the railcurve binary '$RAILCURVE' was not found on $(hostname): set RAILCURVE" >&2
    exit 2
fi

args=(roughness "$MODEL" --realisations "$REALISATIONS" --fra-class "$FRA_CLASS"
    --mu-range "$MU_RANGE" --seed "$SEED" "$@" --shard "$shard/$count" --out "$OUT")

echo "roughness.sbatch: job ${SLURM_ARRAY_JOB_ID:-?}_$shard on $(hostname): $RAILCURVE ${args[*]}"
exec "$RAILCURVE" "${args[@]}"
