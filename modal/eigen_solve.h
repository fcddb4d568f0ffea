#pragma once
// The generalized symmetric eigenproblem K φ = λ M φ of a modal model: Spectra's Lanczos in
// shift-invert mode, (K - σM)⁻¹ M, on a CHOLMOD factorization. M may be singular (massless edge
// angles of the mid-edge shell): the Krylov space is started inside the range of the operator, so
// the infinite eigenvalues never appear. Free bodies use a negative shift: their six rigid modes
// (λ = 0) are found, identified by projection on the rigid motions, removed and counted.
#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <string>
#include <vector>

namespace shellsound {

struct EigenSolveOptions {
  // Exactly one selection: `num_modes` elastic modes above the rigid ones, all modes below
  // `fmax_hz`, or all modes in [band_lo_hz, band_hi_hz] (shift inside the band).
  int num_modes = 0;
  double fmax_hz = 0;
  double band_lo_hz = 0, band_hi_hz = 0;
  int max_modes = 0;             // with fmax_hz: at most this many (the lowest; 0: no cap)
  int expected_rigid_modes = 6;  // a free body
  double tolerance = 1e-10;      // Spectra's relative tolerance on the Ritz values
  int max_iterations = 1000;
  int ncv = 0;                   // Lanczos basis size; 0 picks max(2 nev + 1, nev + 20)
  unsigned seed = 20261214;      // the start vector's random generator
  enum class Factorization { cholmod, eigen_simplicial_ldlt } factorization = Factorization::cholmod;
  // Check with the inertia of K − λ_max M (one LDLᵀ) that no eigenvalue below the highest found
  // was missed, and search again for any that were.
  bool verify_count = true;
  bool progress = true;
};

struct EigenSolveResult {
  Eigen::VectorXd eigenvalues;  // λ_i ascending, rigid modes removed
  Eigen::MatrixXd vectors;      // columns, M-orthonormal
  Eigen::VectorXd residuals;    // ‖Kφ − λMφ‖ / ((‖K‖₁ + λ‖M‖₁)‖φ‖)
  int rigid_modes_removed = 0;
  double shift = 0;
  double factor_seconds = 0, lanczos_seconds = 0, verify_seconds = 0, total_seconds = 0;
  int operator_applications = 0;
  long long factor_nonzeros = 0;
  std::vector<std::string> warnings;
};

// K: stiffness (symmetric, PSD), M: mass (symmetric PSD, lumped or consistent; zero rows for
// massless coordinates), rigid_motions: columns that
// span the rigid motions (6 per connected piece; empty for constrained bodies). They are deflated
// and counted, and checked to cost no energy.
EigenSolveResult solve_generalized_modes(const Eigen::SparseMatrix<double>& K, const Eigen::SparseMatrix<double>& M,
                                         const Eigen::MatrixXd& rigid_motions, const EigenSolveOptions& options);

// Number of eigenvalues of K φ = λ M φ below λ (inertia of K - λM by LDLᵀ).
int count_eigenvalues_below(const Eigen::SparseMatrix<double>& K, const Eigen::SparseMatrix<double>& M, double lambda);

}  // namespace shellsound
