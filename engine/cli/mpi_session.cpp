// MPI for the program: initialised when a launcher (mpirun, srun) started
// it, so that a plain `partix run` needs no MPI runtime at all.
#include <cstdlib>

#include "commands.hpp"

#ifdef PARTIX_HAVE_MPI
#include <mpi.h>
#endif

namespace partix::cli {
namespace {

int g_ranks = 0;

#ifdef PARTIX_HAVE_MPI
// The launchers' own variables: Open MPI's mpirun, PMI (MPICH, Slurm's
// srun --mpi=pmi2) and PMIx (srun --mpi=pmix, Open MPI 5).
bool launched_by_mpi() {
  return std::getenv("OMPI_COMM_WORLD_SIZE") || std::getenv("PMI_SIZE") || std::getenv("PMIX_RANK");
}
#endif

}  // namespace

int mpi_ranks() { return g_ranks; }

MpiSession::MpiSession(int* argc, char*** argv) {
#ifdef PARTIX_HAVE_MPI
  if (!launched_by_mpi()) return;
  int provided = 0;
  // Only the main thread calls MPI; TBB's workers never do.
  MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided);
  MPI_Comm_size(MPI_COMM_WORLD, &g_ranks);
#else
  (void)argc, (void)argv;
#endif
}

MpiSession::~MpiSession() {
#ifdef PARTIX_HAVE_MPI
  if (g_ranks > 0) MPI_Finalize();
#endif
}

}  // namespace partix::cli
