#pragma once
// MPI is started once (docs/performance.md, "Measured facts about the solvers"): ZMUMPS is the OpenMPI build, and
// `mpirun -np N shellsound transfer ...` spreads modes over ranks. Serial runs are rank 0 of 1.
// OpenMPI's MPI_Init costs about a second, so a serial run starts it only when a stage needs it
// (ensure_mpi: ZMUMPS, deal.II); under mpirun (its environment says so) main starts it at once.
namespace shellsound {

class MpiSession {
 public:
  MpiSession(int* argc, char*** argv);  // MPI_Init now when launched by mpirun (else ensure_mpi does it)
  ~MpiSession();                         // MPI_Finalize if this process started MPI
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
};

// Starts MPI if it is not running yet (serial: rank 0 of 1). Call from the main thread.
void ensure_mpi();

int mpi_rank();  // 0 when MPI is not initialized
int mpi_size();  // 1 when MPI is not initialized

}  // namespace shellsound

namespace shellsound {
void mpi_barrier();  // no-op when MPI is not initialized
}  // namespace shellsound
