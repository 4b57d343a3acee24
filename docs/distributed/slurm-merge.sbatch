#!/usr/bin/env bash
# Merge the N shards of slurm-bake.sbatch into the tables a whole bake writes.
# Submit with --dependency=afterok:<array job id> (see slurm-bake.sbatch).
#SBATCH --job-name=fiberlut-merge
#SBATCH --cpus-per-task=2
#SBATCH --time=01:00:00
#SBATCH --output=fiberlut-merge-%j.log
set -euo pipefail
N=16
FIBERLUT=${FIBERLUT:-fiberlut}
SHARDS=${SHARDS:-shards}
OUT=${OUT:-luts/out}
files=()
for ((i = 0; i < N; i++)); do files+=("$SHARDS/shard-$i-of-$N.fls"); done
# merge names any missing, duplicate, corrupt or foreign shard and writes nothing then.
"$FIBERLUT" merge "${files[@]}" --out "$OUT"
