// Eigen-solve benchmark (issue: foundation). A steel bowl of about 20k triangles, 200 elastic
// modes, solved twice in the same process with identical Lanczos settings (nev, ncv, tolerance,
// shift, seeded start vector): once on CHOLMOD's supernodal LLᵀ (OpenBLAS), once on Eigen's
// SimplicialLDLT with its default AMD ordering. Prints factorization and whole-solve times, their
// ratios (median over the repetitions) and the machine's load.
//   ./build/benchmarks/bench_eigensolve [triangles=20000] [modes=200] [repetitions=3]
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include "common/log.h"
#include "meshes/generators.h"
#include "modal/eigen_solve.h"
#include "modal/shell_energy.h"
#include "benchmarks/bench_util.h"

using namespace shellsound;
using bench::loadavg;
using bench::median;

int main(int argc, char** argv) {
  const int triangles = argc > 1 ? std::atoi(argv[1]) : 20000;
  const int modes = argc > 2 ? std::atoi(argv[2]) : 200;
  const int reps = argc > 3 ? std::atoi(argv[3]) : 3;
  set_log_level("warn");
  MeshSize size;
  size.triangles = triangles;
  const TriMesh bowl = make_bowl(0.1, 0.06, size);
  Material steel = load_material("steel");
  steel.thickness = 1e-3;
  const ShellEnergy energy(bowl, steel);
  const double t0 = wall_seconds();
  const Eigen::SparseMatrix<double> K = energy.rest_stiffness();
  const double assembly = wall_seconds() - t0;
  const Eigen::SparseMatrix<double> m = energy.mass_matrix(MassModel::lumped);
  const Eigen::MatrixXd rigid = energy.rigid_motions();
  std::printf("bowl: %d triangles, %d unknowns, %d modes; assembly %.2f s; load %s\n", bowl.num_triangles(),
              energy.num_dofs(), modes, assembly, loadavg().c_str());

  EigenSolveOptions opt;
  opt.num_modes = modes;
  opt.verify_count = false;  // identical work for both: one Lanczos run
  opt.progress = false;
  std::vector<double> f_ch, f_ei, s_ch, s_ei;
  double max_diff = 0;
  for (int r = 0; r < reps; ++r) {
    opt.factorization = EigenSolveOptions::Factorization::cholmod;
    const EigenSolveResult a = solve_generalized_modes(K, m, rigid, opt);
    opt.factorization = EigenSolveOptions::Factorization::eigen_simplicial_ldlt;
    const EigenSolveResult b = solve_generalized_modes(K, m, rigid, opt);
    f_ch.push_back(a.factor_seconds), s_ch.push_back(a.total_seconds);
    f_ei.push_back(b.factor_seconds), s_ei.push_back(b.total_seconds);
    for (int i = 0; i < std::min(a.eigenvalues.size(), b.eigenvalues.size()); ++i)
      max_diff = std::max(max_diff, std::abs(a.eigenvalues[i] / b.eigenvalues[i] - 1));
    std::printf("run %d: CHOLMOD factor %.2f s, solve %.2f s (%d op, L nnz %lld) | Eigen LDLT factor %.2f s, solve %.2f s "
                "(L nnz %lld)\n",
                r, a.factor_seconds, a.total_seconds, a.operator_applications, a.factor_nonzeros, b.factor_seconds,
                b.total_seconds, b.factor_nonzeros);
  }
  std::printf("median: factorization CHOLMOD %.2f s vs Eigen %.2f s -> %.1fx; whole solve %.2f s vs %.2f s -> %.2fx\n",
              median(f_ch), median(f_ei), median(f_ei) / median(f_ch), median(s_ch), median(s_ei),
              median(s_ei) / median(s_ch));
  std::printf("max relative eigenvalue difference between the two: %.2e; load after: %s\n", max_diff,
              loadavg().c_str());
  return 0;
}
