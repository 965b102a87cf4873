#!/bin/bash
# One shard of an `oprc batch` per task of a Slurm job array. On a cluster:
#
#     OPRC_MAPS=environments/oprc_env/nominal OPRC_POLICY=online OPRC_DRONES=3 \
#         sbatch --array=1-8 examples/slurm/batch-array.sbatch
#     # when every task has finished:
#     cat part-*.jsonl > results.jsonl && oprc summarize results.jsonl
#
# The array must be 1-N: task I runs shard I/N (`--shard I/N`), so the N tasks together run
# every scenario exactly once. sbatch passes the submitting shell's environment on, which is
# where the settings come from:
#   OPRC         the oprc binary (default: oprc on PATH)
#   OPRC_MAPS    .env file or folder (default: environments/oprc_env/nominal)
#   OPRC_POLICY  policy (default: online)
#   OPRC_DRONES  drones (default: 3)
#   OPRC_SEEDS   seeds A..B, B excluded (default: 0..1)
#   OPRC_OUT     folder for part-I.jsonl (default: the folder sbatch was run in)
#SBATCH --job-name=oprc-batch
#SBATCH --cpus-per-task=1
#SBATCH --output=oprc-batch-%A_%a.log
set -euo pipefail
shards=${SLURM_ARRAY_TASK_COUNT:?submit as a job array: sbatch --array=1-N}
task=${SLURM_ARRAY_TASK_ID:?submit as a job array: sbatch --array=1-N}
out=${OPRC_OUT:-.}
exec "${OPRC:-oprc}" batch "${OPRC_MAPS:-environments/oprc_env/nominal}" \
    --policy "${OPRC_POLICY:-online}" --drones "${OPRC_DRONES:-3}" --seeds "${OPRC_SEEDS:-0..1}" \
    --jobs "${SLURM_CPUS_PER_TASK:-1}" --shard "$task/$shards" --out "$out/part-$task.jsonl"
