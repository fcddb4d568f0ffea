#include "common/mpi_session.h"

#include <mpi.h>

namespace shellsound {
namespace {
bool g_started_here = false;
bool mpi_running() {
  int initialized = 0, finalized = 0;
  MPI_Initialized(&initialized);
  MPI_Finalized(&finalized);
  return initialized && !finalized;
}
}  // namespace

MpiSession::MpiSession(int* argc, char*** argv) {
  int initialized = 0;
  MPI_Initialized(&initialized);
  if (!initialized) {
    MPI_Init(argc, argv);
    g_started_here = true;
  }
}

MpiSession::~MpiSession() {
  if (g_started_here && mpi_running()) MPI_Finalize();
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

}  // namespace shellsound

namespace shellsound {
void mpi_barrier() {
  if (mpi_running()) MPI_Barrier(MPI_COMM_WORLD);
}
}  // namespace shellsound
