#!/usr/bin/env bash
# railcurve sweep as a Slurm job array: array task I of N computes shard I/N of the sweep's
# tasks and writes $OUT/shard-IIIII-of-NNNNN.json; `railcurve sweep-merge $OUT` (merge.sbatch)
# then writes $OUT/sweep.csv, byte-identical to the unsharded run's, and its plots.
#
# Submit N shards (here 4) and the merge as a job that starts only when all of them succeeded:
#
#   export OUT=/shared/kpx                  # on a filesystem that every node and the merge see
#   jid=$(sbatch --parsable --array=0-3 --chdir="$OUT" --output="$OUT/sweep-%A_%a.out" \
#         examples/slurm/sweep.sbatch)
#   sbatch --dependency=afterok:"$jid" --chdir="$OUT" --output="$OUT/merge-%j.out" \
#         examples/slurm/merge.sbatch
#   # or, without merge.sbatch:
#   sbatch --dependency=afterok:"$jid" --wrap "railcurve sweep-merge $OUT"
#
# `--array` on the command line overrides the default below; N is the array's task count
# ($SLURM_ARRAY_TASK_COUNT, Slurm >= 18). To re-run only some shards of an N-shard run
# (`--array=1,3`) set N explicitly, e.g. `N=4 sbatch --array=1,3 ...`: the task count of such an
# array is not N, and the script refuses to guess.
#
# Parameters (environment variables; sbatch passes the submitting shell's environment):
#   RAILCURVE  the binary                          (default: `railcurve` on PATH)
#   MODEL      built-in model                       (default: conventional)
#   VARY       parameter and grid KEY=START:STOP:N  (default: 'k_px=1e4 lbf/ft:1e7 lbf/ft:50')
#   LOG        1: logarithmic grid (--log), 0: linear (default: 1)
#   CURVES     curves, degrees, comma-separated      (default: 2.5,5,10,20)
#   OUT        output folder, shared by all shards   (default: railcurve-sweep, under --chdir)
#   N          number of shards                     (default: $SLURM_ARRAY_TASK_COUNT)
# Arguments after the script name are passed on to `railcurve sweep`, e.g.
#   sbatch --array=0-3 sweep.sbatch --deck transit-self-steered --set 'k_py=1e5 lbf/ft'
# Every shard and the merge must see the same model, grid, curves and arguments: sweep-merge
# refuses shards of different runs.
#
#SBATCH --job-name=railcurve-sweep
#SBATCH --array=0-3
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
#SBATCH --time=01:00:00
set -euo pipefail

RAILCURVE=${RAILCURVE:-railcurve}
MODEL=${MODEL:-conventional}
VARY=${VARY:-k_px=1e4 lbf/ft:1e7 lbf/ft:50}
LOG=${LOG:-1}
CURVES=${CURVES:-2.5,5,10,20}
OUT=${OUT:-railcurve-sweep}

if [[ -z ${SLURM_ARRAY_TASK_ID:-} ]]; then
    echo "sweep.sbatch: SLURM_ARRAY_TASK_ID is not set: submit with sbatch --array=0-(N-1)" >&2
    exit 2
fi
shard=$SLURM_ARRAY_TASK_ID
if [[ -n ${N:-} ]]; then
    count=$N
elif [[ -n ${SLURM_ARRAY_TASK_COUNT:-} ]]; then
    count=$SLURM_ARRAY_TASK_COUNT
    # A task count is the shard count only for an array 0..N-1 (no gaps, no step).
    if [[ ${SLURM_ARRAY_TASK_MIN:-0} != 0 || ${SLURM_ARRAY_TASK_MAX:-$((count - 1))} != $((count - 1)) ]]; then
        echo "sweep.sbatch: the array is not 0-$((count - 1)) (min ${SLURM_ARRAY_TASK_MIN:-?}," \
            "max ${SLURM_ARRAY_TASK_MAX:-?}, $count tasks): set N to the number of shards" >&2
        exit 2
    fi
else
    echo "sweep.sbatch: SLURM_ARRAY_TASK_COUNT is not set (Slurm < 18?): set N to the number of shards" >&2
    exit 2
fi
# rayon (railcurve's thread pool) uses the CPUs the job was given, not all of the node's.
export RAYON_NUM_THREADS=${RAYON_NUM_THREADS:-${SLURM_CPUS_PER_TASK:-1}}
if ! command -v "$RAILCURVE" > /dev/null; then
    echo "sweep.sbatch: the railcurve binary '$RAILCURVE' was not found on $(hostname): set RAILCURVE" >&2
    exit 2
fi

args=(sweep "$MODEL" --vary "$VARY" --curve-deg "$CURVES")
if [[ $LOG == 1 ]]; then
    args+=(--log)
fi
args+=("$@" --shard "$shard/$count" --out "$OUT")

echo "sweep.sbatch: job ${SLURM_ARRAY_JOB_ID:-?}_$shard on $(hostname): $RAILCURVE ${args[*]}"
exec "$RAILCURVE" "${args[@]}"
