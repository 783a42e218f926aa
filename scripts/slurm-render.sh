#!/usr/bin/env bash
# slurm-render.sh — one sgrt render across the tasks of a Slurm job (sgrt
# built with MPI: README "MPI", docs/mpi.md). Every task loads the scene,
# builds the structure and opens its device; rank 0 writes the images.
#
#   sbatch scripts/slurm-render.sh SCENE.json --mode pathtrace --spp 4096 --pass-spp 16 -o out/frame.exr
#
# Shapes (sbatch options on the command line override the #SBATCH lines):
#   one node, one task per core group:
#       sbatch --nodes=1 --ntasks=4 --cpus-per-task=4 scripts/slurm-render.sh ...
#       (each task's PoCL runs POCL_MAX_PTHREAD_COUNT = cpus-per-task threads, set below)
#   several nodes, one task per node using all its cores:
#       sbatch --nodes=8 --ntasks-per-node=1 --cpus-per-task=32 scripts/slurm-render.sh ...
#   one GPU per rank:
#       sbatch --nodes=2 --ntasks-per-node=4 --gpus-per-task=1 scripts/slurm-render.sh ...
#       (Slurm sets each task's CUDA_VISIBLE_DEVICES / ROCR_VISIBLE_DEVICES to its GPU, so the
#       default device, the first GPU, is the task's own; with every GPU visible to every task,
#       sgrt picks the GPU of the task's node-local rank itself; --device D overrides both)
#
# Environment: SGRT (the sgrt command; default: build/sgrt beside this script),
# SGRT_LAUNCH ("srun" by default; "mpirun" for an Open MPI without Slurm's PMIx),
# SGRT_CACHE_DIR (the kernel binary cache: on a shared file system every task of
# a node type reuses the first one's compile; entries are renamed into place).
# Stopping: `scancel --signal=USR1 JOBID` makes every rank stop after its
# current round and rank 0 write what has accumulated (exit 130); plain
# `scancel JOBID` (SIGTERM, then SIGKILL) writes nothing.
#SBATCH --job-name=sgrt-render
#SBATCH --nodes=1
#SBATCH --ntasks-per-node=2
#SBATCH --cpus-per-task=1
#SBATCH --time=01:00:00
#SBATCH --output=sgrt-render-%j.log
set -euo pipefail
if [ $# -eq 0 ]; then
    echo "usage: sbatch scripts/slurm-render.sh SCENE [sgrt render options]" >&2
    exit 2
fi
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
# Under sbatch the script runs from a spool copy: SLURM_SUBMIT_DIR is where it was submitted.
root="${SLURM_SUBMIT_DIR:-$here/..}"
SGRT="${SGRT:-$root/build/sgrt}"
[ -x "$SGRT" ] || { echo "slurm-render.sh: no sgrt command at $SGRT (set SGRT=...)" >&2; exit 2; }
# PoCL's worker threads: the cores Slurm gave the task, not every core of the node.
export POCL_MAX_PTHREAD_COUNT="${POCL_MAX_PTHREAD_COUNT:-${SLURM_CPUS_PER_TASK:-1}}"
export SGRT_CACHE_DIR="${SGRT_CACHE_DIR:-$root/build/kernel-cache}"
echo "slurm-render.sh: job ${SLURM_JOB_ID:-?}: ${SLURM_NTASKS:-?} tasks on ${SLURM_JOB_NUM_NODES:-?} node(s)" \
     "(${SLURM_JOB_NODELIST:-?}), $POCL_MAX_PTHREAD_COUNT PoCL threads per task" >&2
case "${SGRT_LAUNCH:-srun}" in
srun) exec srun --mpi="${SGRT_SRUN_MPI:-pmix}" --kill-on-bad-exit=1 "$SGRT" render "$@" ;;
mpirun) exec mpirun -x POCL_MAX_PTHREAD_COUNT -x SGRT_CACHE_DIR "$SGRT" render "$@" ;;
*) echo "slurm-render.sh: SGRT_LAUNCH must be srun or mpirun" >&2; exit 2 ;;
esac
