#pragma once
// Direct solvers for the complex symmetric (not Hermitian) matrices of the PML Helmholtz problem.
//
//   ZMUMPS, called directly (Debian's deal.II has no complex MUMPS wrapper): LDL^T with sym = 2
//   on MPI_COMM_SELF, so every MPI rank factorizes its own modes. The symbolic analysis is kept
//   and reused for every matrix with the same pattern (all modes solved on one mesh).
//   UMFPACK (through deal.II, in helmholtz_pml_dealii.cpp): the general LU baseline.
#include <complex>
#include <memory>
#include <vector>

namespace shellsound::acoustics {

enum class LinearSolverKind { zmumps, umfpack };
const char* to_string(LinearSolverKind kind);

class ZmumpsSymmetricSolver {
 public:
  ZmumpsSymmetricSolver();
  ~ZmumpsSymmetricSolver();
  ZmumpsSymmetricSolver(const ZmumpsSymmetricSolver&) = delete;
  ZmumpsSymmetricSolver& operator=(const ZmumpsSymmetricSolver&) = delete;

  // Symbolic analysis of the pattern of one triangle (0-based (row, col) with row <= col).
  void analyze(int n, std::vector<int> rows, std::vector<int> cols);
  bool analyzed() const;
  // MUMPS's own estimate after analysis of the in-core factorization memory (bytes).
  double estimated_factor_bytes() const;
  // Numerical LDL^T factorization of values in the analysed pattern's order. Throws
  // NumericalError (with MUMPS's INFOG(1), INFOG(2)) when it fails.
  void factorize(const std::vector<std::complex<double>>& values);
  // Solves A X = B in place for nrhs right-hand sides stored column after column.
  void solve(std::vector<std::complex<double>>& rhs_then_solution, int nrhs = 1);
  // Bytes the factors actually took (after factorize).
  double factor_bytes() const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

// Available physical memory (MemAvailable of /proc/meminfo), bytes; 0 when unknown. First hands
// this process's freed heap back to the system (glibc's malloc_trim): glibc keeps the freed
// pages of earlier bands' meshes and factorizations mapped, /proc/meminfo counts them as used,
// and a transfer refused the can's 4.09 kHz band (9.2 GB needed, "9.8 GB available") while
// 14.2 GB of its own resident memory was such free heap.
double available_memory_bytes();

}  // namespace shellsound::acoustics
