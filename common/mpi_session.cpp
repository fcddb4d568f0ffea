#include "common/mpi_session.h"

#include <mpi.h>

#include <cstdlib>
#include <initializer_list>

namespace shellsound {
namespace {
bool g_started_here = false;

bool mpi_running() {
  int initialized = 0, finalized = 0;
  MPI_Initialized(&initialized);
  MPI_Finalized(&finalized);
  return initialized && !finalized;
}

bool launched_by_mpirun() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_RANK"})
    if (std::getenv(v)) return true;
  return false;
}

void start_mpi(int* argc, char*** argv) {
  int initialized = 0;
  MPI_Initialized(&initialized);
  if (!initialized) {
    MPI_Init(argc, argv);
    g_started_here = true;
  }
}
}  // namespace

MpiSession::MpiSession(int* argc, char*** argv) {
  if (launched_by_mpirun()) start_mpi(argc, argv);
}

MpiSession::~MpiSession() {
  if (g_started_here && mpi_running()) MPI_Finalize();
}

void ensure_mpi() {
  // Not launched by mpirun: MPI serves MUMPS on MPI_COMM_SELF only. Open MPI's singleton start
  // would spawn an orted daemon and probe every transport (0.3–0.5 s measured here, a quarter of a
  // small transfer command); isolated, with the self transport only, it takes 0.05–0.09 s. A
  // value the user set is kept (setenv's last argument 0).
  if (!launched_by_mpirun()) {
    setenv("OMPI_MCA_ess_singleton_isolated", "1", 0);
    setenv("OMPI_MCA_pml", "ob1", 0);
    setenv("OMPI_MCA_btl", "self", 0);
    setenv("OMPI_MCA_osc", "^ucx", 0);
    setenv("OMPI_MCA_mtl", "^ofi", 0);
  }
  start_mpi(nullptr, nullptr);
}

int mpi_rank() {
  if (!mpi_running()) return 0;
  int r = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &r);
  return r;
}

int mpi_size() {
  if (!mpi_running()) return 1;
  int s = 1;
  MPI_Comm_size(MPI_COMM_WORLD, &s);
  return s;
}

void mpi_barrier() {
  if (mpi_running()) MPI_Barrier(MPI_COMM_WORLD);
}

}  // namespace shellsound
