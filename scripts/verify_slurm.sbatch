#!/usr/bin/env bash
# Slurm job array: one shard of a verify batch per array task, 2 cores each.
#   sbatch scripts/verify_slurm.sbatch                      (10 shards of a 1000-run batch)
#   sbatch --array=0-3 --export=ALL,SHARDS=4,RUNS=40 scripts/verify_slurm.sbatch
#   (when all tasks are done)  build/quadnav verify --merge results-*.jsonl --out results.jsonl
# Environment: SHARDS (must match --array), RUNS, SEED, OBSTACLES, PERTURB, QUADNAV (the
# program), OUT_DIR (where results-I.jsonl go); the defaults are the comments' batch.
#SBATCH --job-name=quadnav-verify
#SBATCH --array=0-9
#SBATCH --cpus-per-task=2
#SBATCH --time=01:00:00
#SBATCH --output=verify-%a.log
set -euo pipefail
K=${SHARDS:-10}
"${QUADNAV:-build/quadnav}" verify --runs "${RUNS:-1000}" --obstacles "${OBSTACLES:-1-10}" \
  --perturb "${PERTURB:-0.2}" --seed "${SEED:-2026}" \
  --jobs "${SLURM_CPUS_PER_TASK:-2}" --shard "${SLURM_ARRAY_TASK_ID}/${K}" \
  --out "${OUT_DIR:-.}/results-${SLURM_ARRAY_TASK_ID}.jsonl"
