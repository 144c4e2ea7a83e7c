#!/usr/bin/env bash
# riskstl on Slurm: one shard of a Monte Carlo experiment (or of a δ sweep) per array
# task, then one dependent job that merges the shards (docs/scale-out.md).
#
# Submit both (from a login node, OUT on a file system every node sees):
#   SCENARIO=paper RUNS=10000 SEED=1 SHARDS=100 OUT=/shared/paper-1 \
#     bash deploy/slurm/riskstl-array.sbatch submit
# or, for a δ sweep,
#   KIND=sweep DEFINITION=avoid DELTAS=0.01,0.05,0.1 SCENARIO=paper RUNS=10000 SEED=1 \
#     SHARDS=100 OUT=/shared/paper-sweep bash deploy/slurm/riskstl-array.sbatch submit
# which runs
#   jid=$(sbatch --parsable --array=0-$((SHARDS-1)) --export=ALL deploy/slurm/riskstl-array.sbatch)
#   sbatch --parsable --dependency=afterok:$jid --export=ALL deploy/slurm/riskstl-array.sbatch merge
# Results: $OUT/merged/results.json and figure.svg (a sweep: sweep.json and sweep.svg),
# the same as one process writes for SCENARIO, RUNS and SEED (solve times aside); shard
# files in $OUT/shards/, logs in $OUT/logs/.
#
# Environment (exported to the jobs):
#   KIND      experiment or sweep                                         [experiment]
#   DEFINITION, DELTAS  the sweep's definition and δ list (KIND=sweep)    [required]
#   SCENARIO  preset name or scenario file (a path every node can read)   [paper]
#   RUNS      runs per controller type (N)                                [scenario's]
#   SEED      seed                                                        [scenario's]
#   SHARDS    number of shards M = array tasks (default: the array's task count)
#   OUT       output directory on a shared file system                    [required]
#   RISKSTL   the riskstl binary                                          [riskstl on PATH]
#   THREADS   threads per task (RAYON_NUM_THREADS)                        [cpus of the task]
#
#SBATCH --job-name=riskstl
#SBATCH --ntasks=1
#SBATCH --cpus-per-task=1
#SBATCH --time=01:00:00
#SBATCH --output=riskstl-%A_%a.out
set -euo pipefail

RISKSTL="${RISKSTL:-riskstl}"
SCENARIO="${SCENARIO:-paper}"
: "${OUT:?set OUT to an output directory every node can write}"
run_args=()
[ -n "${RUNS:-}" ] && run_args+=(--runs "$RUNS")
[ -n "${SEED:-}" ] && run_args+=(--seed "$SEED")
# What a shard runs, how its files are named, what the merge adds.
case "${KIND:-experiment}" in
  experiment)
    command=(experiment "$SCENARIO")
    files=shard
    merge_args=(--table)
    ;;
  sweep)
    : "${DEFINITION:?set DEFINITION (the swept definition) for KIND=sweep}"
    : "${DELTAS:?set DELTAS (comma-separated risk bounds) for KIND=sweep}"
    command=(sweep "$SCENARIO" --definition "$DEFINITION" --deltas "$DELTAS")
    files=sweep-shard
    merge_args=()
    ;;
  *)
    echo "KIND=${KIND}: experiment or sweep" >&2
    exit 2
    ;;
esac

case "${1:-shard}" in
  submit)
    # Not inside a job: submit the array and the merge job that waits for all of it.
    : "${SHARDS:?set SHARDS (the number of array tasks) for submit}"
    mkdir -p "$OUT/logs"
    script="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)/$(basename "${BASH_SOURCE[0]}")"
    jid=$(sbatch --parsable --array="0-$((SHARDS - 1))" --export=ALL \
      --output="$OUT/logs/shard-%a.out" "$script")
    mid=$(sbatch --parsable --dependency="afterok:${jid%%;*}" --export=ALL \
      --output="$OUT/logs/merge.out" "$script" merge)
    echo "shards: job ${jid%%;*} (array 0-$((SHARDS - 1))), merge: job ${mid%%;*}"
    ;;
  shard)
    # One array task: shard K = SLURM_ARRAY_TASK_ID of M.
    : "${SLURM_ARRAY_TASK_ID:?not an array task (submit with --array=0-<M-1>)}"
    m="${SHARDS:-${SLURM_ARRAY_TASK_COUNT:?}}"
    export RAYON_NUM_THREADS="${THREADS:-${SLURM_CPUS_PER_TASK:-1}}"
    mkdir -p "$OUT/shards"
    "$RISKSTL" "${command[@]}" "${run_args[@]}" \
      --shard "$SLURM_ARRAY_TASK_ID/$m" --out "$OUT/shards" --quiet
    ;;
  merge)
    # After the array (--dependency=afterok): checks that every shard is there once.
    "$RISKSTL" merge "$OUT"/shards/"$files"-*.jsonl --out "$OUT/merged" "${merge_args[@]}" \
      >"$OUT/merged.json"
    echo "merged: $OUT/merged/"
    ;;
  *)
    echo "usage: sbatch [--array=0-<M-1>] riskstl-array.sbatch [shard|merge] | bash riskstl-array.sbatch submit" >&2
    exit 2
    ;;
esac
