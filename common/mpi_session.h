#pragma once
// MPI is started once, in main (DESIGN.md): ZMUMPS is the OpenMPI build, and
// `mpirun -np N shellsound transfer ...` spreads modes over ranks. Serial runs are rank 0 of 1.
namespace shellsound {

class MpiSession {
 public:
  MpiSession(int* argc, char*** argv);  // MPI_Init unless already initialized
  ~MpiSession();                         // MPI_Finalize if this session started MPI
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
};

int mpi_rank();  // 0 when MPI is not initialized
int mpi_size();  // 1 when MPI is not initialized

}  // namespace shellsound

namespace shellsound {
void mpi_barrier();  // no-op when MPI is not initialized
}  // namespace shellsound
