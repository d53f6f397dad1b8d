#!/usr/bin/env bash
# Slurm job array: 10 shards of a 1000-run batch, one shard per array task, 2 cores each.
#   sbatch scripts/verify_slurm.sbatch
#   (when all tasks are done)  build/quadnav verify --merge results-*.jsonl --out results.jsonl
#SBATCH --job-name=quadnav-verify
#SBATCH --array=0-9
#SBATCH --cpus-per-task=2
#SBATCH --time=01:00:00
#SBATCH --output=verify-%a.log
set -euo pipefail
K=10
build/quadnav verify --runs 1000 --obstacles 1-10 --perturb 0.2 --seed 2026 \
  --jobs "${SLURM_CPUS_PER_TASK:-2}" --shard "${SLURM_ARRAY_TASK_ID}/${K}" \
  --out "results-${SLURM_ARRAY_TASK_ID}.jsonl"
