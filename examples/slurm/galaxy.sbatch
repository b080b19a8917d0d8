#!/bin/bash
# The disk galaxy on 4 nodes, 8 MPI ranks a node, 4 TBB threads a rank
# (32 cores a node). Build partix on the cluster first (bash cmake/setup.sh,
# or cmake with PARTIX_MPI=ON against the cluster's MPI), then:
#   sbatch examples/slurm/galaxy.sbatch
# Outputs: out/galaxy-mpi/diagnostics.csv (rank 0) and one file a rank of
# each snapshot, snapshot_NNNNNN.K.hdf5 (yt.load the .0 file).
#SBATCH --job-name=partix-galaxy
#SBATCH --nodes=4
#SBATCH --ntasks-per-node=8
#SBATCH --cpus-per-task=4
#SBATCH --time=01:00:00
#SBATCH --output=partix-galaxy-%j.log

set -euo pipefail
cd "${SLURM_SUBMIT_DIR:-.}"
# A million bodies: 600k disk, 100k bulge, 300k halo.
srun --mpi=pmix --cpu-bind=cores build/bin/partix run scenes/galaxy.toml \
  --threads "${SLURM_CPUS_PER_TASK}" --out out/galaxy-mpi --overwrite \
  --set generators.0.disk_count=600000 --set generators.0.bulge_count=100000 \
  --set generators.0.halo_count=300000
