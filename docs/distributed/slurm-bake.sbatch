#!/usr/bin/env bash
# fiberlut bake as a Slurm job array: task I bakes shard I of N (0-based, like --shard).
#
#   jid=$(sbatch --parsable docs/distributed/slurm-bake.sbatch)
#   sbatch --dependency=afterok:"$jid" docs/distributed/slurm-merge.sbatch
#
# Rerun one failed shard alone (here shard 5): sbatch --array=5 docs/distributed/slurm-bake.sbatch
# N is fixed below rather than read from SLURM_ARRAY_TASK_COUNT, which is 1 in such a rerun.
#SBATCH --job-name=fiberlut-bake
#SBATCH --array=0-15
#SBATCH --cpus-per-task=8
#SBATCH --time=12:00:00
#SBATCH --output=fiberlut-bake-%A_%a.log
set -euo pipefail
N=16                                        # must match --array=0-(N-1)
FIBERLUT=${FIBERLUT:-fiberlut}              # the binary (a path on the shared filesystem)
MANIFEST=${MANIFEST:-luts/default.toml}     # the scene manifest
SHARDS=${SHARDS:-shards}                    # a folder every task can write (shared filesystem)
# One rayon thread per allocated CPU.
export RAYON_NUM_THREADS=${SLURM_CPUS_PER_TASK:-1}
"$FIBERLUT" bake "$MANIFEST" --shard "${SLURM_ARRAY_TASK_ID:?run me with sbatch}/$N" --out "$SHARDS"
