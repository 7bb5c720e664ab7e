#!/bin/bash
# Screen a layout as a Slurm job array: each task screens its share of the
# index range (`--shard auto` reads SLURM_ARRAY_TASK_ID, _MIN, _MAX and
# _COUNT) and writes JSON lines; a last step merges them.
#
#   sbatch examples/slurm/screen.sbatch
#   # when every task has finished:
#   mrr screen merge shards/thesis-wrist-*.jsonl --format json > thesis-wrist.json
#
# The array must be contiguous (no :step); --array=1-16 gives 16 shards.
#SBATCH --job-name=mrr-screen
#SBATCH --array=1-16
#SBATCH --cpus-per-task=2
#SBATCH --time=00:30:00
#SBATCH --output=shards/%x-%A_%a.log

set -euo pipefail
mkdir -p shards
mrr screen --layout thesis-wrist --samples 512 --shard auto \
  > "shards/thesis-wrist-${SLURM_ARRAY_TASK_ID}.jsonl"
