#include <mpi.h>
#include <malloc.h>
#include <metis.h>
#include <zmumps_c.h>

#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>

#include "acoustics/complex_symmetric_solver.h"
#include "common/mpi_session.h"
#include "common/error.h"
#include "common/log.h"

namespace shellsound::acoustics {

const char* to_string(LinearSolverKind kind) { return kind == LinearSolverKind::zmumps ? "zmumps" : "umfpack"; }

// MUMPS's ICNTL/INFOG arrays are documented 1-based.
#define ICNTL(I) icntl[(I)-1]
#define INFOG(I) infog[(I)-1]
#define INFO(I) info[(I)-1]
#define RINFOG(I) rinfog[(I)-1]

namespace {

// Nested dissection of the matrix's graph by METIS (METIS_NodeND): the pivot position of each
// variable, 1-based, as MUMPS's PERM_IN wants it. rows/cols: one triangle, 0-based.
std::vector<int> metis_pivot_order(int n, const std::vector<int>& rows, const std::vector<int>& cols) {
  std::vector<idx_t> degree(size_t(n) + 1, 0);
  for (size_t e = 0; e < rows.size(); ++e)
    if (rows[e] != cols[e]) ++degree[size_t(rows[e]) + 1], ++degree[size_t(cols[e]) + 1];
  std::vector<idx_t> xadj(size_t(n) + 1, 0);
  for (int i = 0; i < n; ++i) xadj[size_t(i) + 1] = xadj[size_t(i)] + degree[size_t(i) + 1];
  std::vector<idx_t> adjncy(size_t(xadj[size_t(n)])), next(xadj.begin(), xadj.end() - 1);
  for (size_t e = 0; e < rows.size(); ++e)
    if (rows[e] != cols[e]) {
      adjncy[size_t(next[size_t(rows[e])]++)] = cols[e];
      adjncy[size_t(next[size_t(cols[e])]++)] = rows[e];
    }
  idx_t nv = n;
  idx_t options[METIS_NOPTIONS];
  METIS_SetDefaultOptions(options);
  options[METIS_OPTION_SEED] = 1;  // the same ordering on every run
  const size_t count = static_cast<size_t>(n);
  std::vector<idx_t> perm(count), iperm(count);
  if (METIS_NodeND(&nv, xadj.data(), adjncy.data(), nullptr, options, perm.data(), iperm.data()) != METIS_OK)
    throw NumericalError("METIS_NodeND failed to order the Helmholtz matrix");
  std::vector<int> order(count);
  for (int i = 0; i < n; ++i) order[size_t(i)] = int(iperm[size_t(i)]) + 1;  // iperm[i]: new position of i
  return order;
}

}  // namespace

struct ZmumpsSymmetricSolver::State {
  ZMUMPS_STRUC_C id{};
  std::vector<int> irn, jcn;  // 1-based, kept alive for MUMPS
  std::vector<int> perm_in;   // 1-based pivot position of each variable (METIS), kept alive
  std::vector<std::complex<double>> values;
  bool initialized = false, analyzed = false, factorized = false;

  void call(int job, const char* what) {
    id.job = job;
    zmumps_c(&id);
    if (id.INFOG(1) < 0) {
      std::ostringstream s;
      s << "ZMUMPS " << what << " failed: INFOG(1) = " << id.INFOG(1) << ", INFOG(2) = " << id.INFOG(2);
      if (id.INFOG(1) == -10 || id.INFOG(1) == -6) s << " (the matrix is numerically singular)";
      if (id.INFOG(1) == -13) s << " (out of memory)";
      throw NumericalError(s.str());
    }
  }
};

ZmumpsSymmetricSolver::ZmumpsSymmetricSolver() : state_(std::make_unique<State>()) {
  int mpi_initialized = 0;
  MPI_Initialized(&mpi_initialized);
  if (!mpi_initialized) ensure_mpi();  // ZMUMPS is the OpenMPI build
  auto& id = state_->id;
  id.comm_fortran = int(MPI_Comm_c2f(MPI_COMM_SELF));  // each rank factorizes its own modes
  id.par = 1;
  id.sym = 2;  // general symmetric: LDL^T, complex symmetric (no conjugation)
  state_->call(-1, "initialization");
  state_->initialized = true;
  id.ICNTL(1) = -1;  // no error, diagnostic, global or statistics output: shellsound reports itself
  id.ICNTL(2) = -1;
  id.ICNTL(3) = -1;
  id.ICNTL(4) = 0;
  id.ICNTL(7) = 1;    // the pivot order is given (METIS, analyze)
  id.ICNTL(14) = 40;  // 40 % workspace slack over the analysis estimate
}

ZmumpsSymmetricSolver::~ZmumpsSymmetricSolver() {
  if (state_ && state_->initialized) {
    state_->id.job = -2;
    zmumps_c(&state_->id);
  }
}

void ZmumpsSymmetricSolver::analyze(int n, std::vector<int> rows, std::vector<int> cols) {
  auto& s = *state_;
  s.irn = rows;
  s.jcn = cols;
  for (auto& r : s.irn) ++r;
  for (auto& c : s.jcn) ++c;
  s.id.n = n;
  s.id.nnz = MUMPS_INT8(s.irn.size());
  s.id.irn = s.irn.data();
  s.id.jcn = s.jcn.data();
  // The pivot order: METIS's nested dissection (the automatic choice of Debian's MUMPS, PORD,
  // took 13 % more flops and time on the can's 439k unknowns:
  // docs/performance.md, "Air meshing and factorization experiments").
  const double t0 = MPI_Wtime();
  s.perm_in = metis_pivot_order(n, rows, cols);
  s.id.perm_in = s.perm_in.data();
  s.id.ICNTL(7) = 1;
  s.call(1, "analysis");
  spdlog::debug("ZMUMPS analysis: {} unknowns, ordering {} (INFOG(7)), {:.3g} flops and {} MB estimated, {:.1f} s", n,
                s.id.INFOG(7), s.id.RINFOG(1), s.id.INFOG(17), MPI_Wtime() - t0);
  s.analyzed = true;
  s.factorized = false;
}

bool ZmumpsSymmetricSolver::analyzed() const { return state_->analyzed; }

double ZmumpsSymmetricSolver::estimated_factor_bytes() const {
  // INFOG(17): estimated total in-core memory (MB) for the factorization, all processes.
  return 1e6 * double(state_->id.INFOG(17));
}

double ZmumpsSymmetricSolver::factor_bytes() const { return 1e6 * double(state_->id.INFOG(22)); }

void ZmumpsSymmetricSolver::factorize(const std::vector<std::complex<double>>& values) {
  auto& s = *state_;
  if (!s.analyzed) throw NumericalError("ZMUMPS: factorize called before analyze");
  if (values.size() != s.irn.size()) throw NumericalError("ZMUMPS: values do not match the analysed pattern");
  s.values = values;
  static_assert(sizeof(std::complex<double>) == sizeof(ZMUMPS_COMPLEX));
  s.id.a = reinterpret_cast<ZMUMPS_COMPLEX*>(s.values.data());
  const double t0 = MPI_Wtime();
  for (int attempt = 0;; ++attempt) {
    try {
      s.call(2, "factorization");
      spdlog::debug("ZMUMPS factorization: {:.3g} flops, {} MB, {:.1f} s", s.id.RINFOG(3), s.id.INFOG(22),
                    MPI_Wtime() - t0);
      break;
    } catch (const NumericalError&) {
      // -8/-9: workspace too small for the pivoting that actually happened: grow and retry.
      if ((s.id.INFOG(1) == -8 || s.id.INFOG(1) == -9) && attempt < 3) {
        s.id.ICNTL(14) *= 2;
        continue;
      }
      throw;
    }
  }
  s.factorized = true;
}

void ZmumpsSymmetricSolver::solve(std::vector<std::complex<double>>& rhs, int nrhs) {
  auto& s = *state_;
  if (!s.factorized) throw NumericalError("ZMUMPS: solve called before factorize");
  s.id.rhs = reinterpret_cast<ZMUMPS_COMPLEX*>(rhs.data());
  s.id.nrhs = nrhs;
  s.id.lrhs = s.id.n;
  s.call(3, "solve");
}

double available_memory_bytes() {
  ::malloc_trim(0);
  std::ifstream in("/proc/meminfo");
  std::string key;
  double kb = 0;
  std::string unit;
  while (in >> key >> kb >> unit)
    if (key == "MemAvailable:") return kb * 1024.0;
  return 0;
}

}  // namespace shellsound::acoustics
