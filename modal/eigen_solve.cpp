#include "modal/eigen_solve.h"

#include <Eigen/Dense>
#include <Eigen/SparseCholesky>
#include <Spectra/SymGEigsShiftSolver.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

#include "common/error.h"
#include "common/log.h"
#include "modal/sparse_factor.h"

namespace shellsound {
namespace {

constexpr double kTwoPi = 6.283185307179586;

Eigen::SparseMatrix<double> shifted(const Eigen::SparseMatrix<double>& K, const Eigen::SparseMatrix<double>& M,
                                    double sigma) {
  Eigen::SparseMatrix<double> A = K - sigma * M;
  A.makeCompressed();
  return A;
}

// y = (K - σM)⁻¹ x, as Spectra's OpType wants it; σ is fixed at factorization time.
class ShiftSolveOp {
 public:
  using Scalar = double;
  ShiftSolveOp(const Eigen::SparseMatrix<double>& K, const Eigen::SparseMatrix<double>& m, double sigma,
               EigenSolveOptions::Factorization which, bool indefinite)
      : n_(K.rows()), which_(which),
        cholmod_(indefinite ? CholmodFactor::Kind::simplicial_ldlt : CholmodFactor::Kind::supernodal_llt) {
    const Eigen::SparseMatrix<double> A = shifted(K, m, sigma);
    if (which_ == EigenSolveOptions::Factorization::cholmod) {
      cholmod_.factor(A);
      nonzeros_ = cholmod_.factor_nonzeros();
    } else {
      eigen_ldlt_.compute(A);
      if (eigen_ldlt_.info() != Eigen::Success) throw NumericalError("Eigen SimplicialLDLT of K - sigma M failed");
      nonzeros_ = eigen_ldlt_.matrixL().nestedExpression().nonZeros();
    }
  }
  Eigen::Index rows() const { return n_; }
  Eigen::Index cols() const { return n_; }
  void set_shift(double) {}  // the shift is fixed at construction (factorization)
  // Deflation: y ← (I − V VᵀM) y after each solve, V M-orthonormal (rigid motions, modes already
  // found). V spans an invariant subspace of (K − σM)⁻¹M, so the projection commutes with it and
  // Lanczos runs on the M-orthogonal complement: an exactly degenerate cluster (the six rigid
  // modes) can then never be half-found.
  void set_deflation(const Eigen::MatrixXd* V, const Eigen::MatrixXd* MV) { V_ = V, MV_ = MV; }
  // Progress on long solves: restarted Lanczos needs about 2-4 nev solves; say how far it is.
  void report_progress_every(double seconds, int nev) {
    progress_interval_ = seconds, progress_nev_ = nev, progress_start_ = progress_last_ = wall_seconds();
  }
  void perform_op(const double* x_in, double* y_out) const {
    ++applications_;
    if (progress_interval_ > 0) {
      const double now = wall_seconds();
      if (now - progress_last_ >= progress_interval_) {
        progress_last_ = now;
        spdlog::info("Lanczos: {} solves ({:.1f} nev), {:.1f} s elapsed; typically 2-4 nev solves in all",
                     applications_, double(applications_) / progress_nev_, now - progress_start_);
      }
    }
    if (which_ == EigenSolveOptions::Factorization::cholmod) {
      cholmod_.solve(x_in, y_out);
    } else {
      Eigen::Map<const Eigen::VectorXd> x(x_in, n_);
      Eigen::Map<Eigen::VectorXd>(y_out, n_) = eigen_ldlt_.solve(x);
    }
    if (V_ && V_->cols() > 0) {
      Eigen::Map<Eigen::VectorXd> y(y_out, n_);
      y -= *V_ * (MV_->transpose() * y);
    }
  }
  int applications() const { return applications_; }
  long long nonzeros() const { return nonzeros_; }

 private:
  Eigen::Index n_;
  EigenSolveOptions::Factorization which_;
  CholmodFactor cholmod_;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Lower, Eigen::AMDOrdering<int>> eigen_ldlt_;
  long long nonzeros_ = 0;
  mutable int applications_ = 0;
  double progress_interval_ = 0, progress_start_ = 0;
  mutable double progress_last_ = 0;
  int progress_nev_ = 1;
  const Eigen::MatrixXd* V_ = nullptr;
  const Eigen::MatrixXd* MV_ = nullptr;
};

// M-orthonormalizes the columns of X against the M-orthonormal V and among themselves
// (classical Gram-Schmidt applied twice); drops columns that are dependent to 1e-8.
Eigen::MatrixXd m_orthonormalize(const Eigen::MatrixXd& X, const Eigen::SparseMatrix<double>& M,
                                 const Eigen::MatrixXd& V) {
  Eigen::MatrixXd Q(X.rows(), 0);
  for (int j = 0; j < X.cols(); ++j) {
    Eigen::VectorXd x = X.col(j);
    const double norm0 = std::sqrt(x.dot(M * x));
    for (int pass = 0; pass < 2; ++pass) {  // classical Gram-Schmidt, twice (CGS2)
      if (V.cols() > 0) x -= V * (V.transpose() * (M * x));
      if (Q.cols() > 0) x -= Q * (Q.transpose() * (M * x));
    }
    const double norm = std::sqrt(x.dot(M * x));
    if (norm > 1e-8 * norm0) {
      Q.conservativeResize(Eigen::NoChange, Q.cols() + 1);
      Q.col(Q.cols() - 1) = x / norm;
    }
  }
  return Q;
}

// y = M x (lumped or consistent mass).
class MassOp {
 public:
  using Scalar = double;
  explicit MassOp(const Eigen::SparseMatrix<double>& M) : M_(M) {}
  Eigen::Index rows() const { return M_.rows(); }
  Eigen::Index cols() const { return M_.cols(); }
  void perform_op(const double* x_in, double* y_out) const {
    Eigen::Map<Eigen::VectorXd>(y_out, M_.rows()) = M_ * Eigen::Map<const Eigen::VectorXd>(x_in, M_.cols());
  }

 private:
  const Eigen::SparseMatrix<double>& M_;
};

double matrix_one_norm(const Eigen::SparseMatrix<double>& A) {
  double best = 0;
  for (int j = 0; j < A.outerSize(); ++j) {
    double s = 0;
    for (Eigen::SparseMatrix<double>::InnerIterator it(A, j); it; ++it) s += std::abs(it.value());
    best = std::max(best, s);
  }
  return best;
}

}  // namespace

int count_eigenvalues_below(const Eigen::SparseMatrix<double>& K, const Eigen::SparseMatrix<double>& m,
                            double lambda) {
  CholmodFactor ldlt(CholmodFactor::Kind::simplicial_ldlt);
  ldlt.factor(shifted(K, m, lambda));
  // Massless coordinates (edge angles) add positive pivots only: the Schur complement onto the
  // massive ones has the inertia of the finite pencil (Haynsworth).
  return ldlt.negative_pivots();
}

EigenSolveResult solve_generalized_modes(const Eigen::SparseMatrix<double>& K, const Eigen::SparseMatrix<double>& m,
                                         const Eigen::MatrixXd& rigid, const EigenSolveOptions& opt) {
  const double t_start = wall_seconds();
  EigenSolveResult result;
  const int n = int(K.rows());
  const int selections = (opt.num_modes > 0) + (opt.fmax_hz > 0) + (opt.band_hi_hz > 0);
  if (selections != 1)
    throw InputError("choose exactly one of --modes N, --fmax HZ, --band F1 F2",
                     "e.g. --modes 50 (elastic modes above the rigid ones)");
  if (opt.band_hi_hz > 0 && !(opt.band_lo_hz >= 0 && opt.band_lo_hz < opt.band_hi_hz))
    throw InputError("--band F1 F2 needs 0 <= F1 < F2", "give the band's lower then upper frequency in Hz");

  // A scale for the shift below the spectrum: the ratio of stiffness to mass on the massive dofs
  // is about the largest eigenvalue; 1e-6 of it keeps K - σM well conditioned (cond ≲ 1e6)
  // while rigid and low elastic modes stay separated in 1/(λ - σ).
  double diag_k = 0, diag_m = 0;
  const Eigen::VectorXd m_diag = m.diagonal();
  for (int i = 0; i < n; ++i)
    if (m_diag[i] > 0) diag_k += K.coeff(i, i), diag_m += m_diag[i];
  const double lambda_scale = diag_k / diag_m;

  // The rigid motions, M-orthonormalized, are deflated (not searched for) below the spectrum.
  Eigen::MatrixXd V(n, 0);
  if (!(opt.band_hi_hz > 0) && rigid.cols() > 0) V = m_orthonormalize(rigid, m, V);
  const int num_rigid = int(V.cols());

  int nev = 0;
  bool indefinite = false;
  double sigma = -1e-6 * lambda_scale;
  double band_lo = 0, band_hi = 0;
  if (opt.num_modes > 0) {
    nev = opt.num_modes;
  } else if (opt.fmax_hz > 0) {
    const double lambda_max = std::pow(kTwoPi * opt.fmax_hz, 2);
    nev = count_eigenvalues_below(K, m, lambda_max) - num_rigid;
    spdlog::info("{} elastic eigenvalues below {:.1f} Hz (inertia of K - sigma M)", nev, opt.fmax_hz);
    if (nev <= 0)
      throw InputError("no elastic mode below --fmax " + std::to_string(opt.fmax_hz) + " Hz",
                       "raise --fmax, or use --modes N");
    if (opt.max_modes > 0 && nev > opt.max_modes) {
      spdlog::info("keeping the lowest {} of them (mode cap)", opt.max_modes);
      nev = opt.max_modes;
    }
  } else {
    band_lo = std::pow(kTwoPi * opt.band_lo_hz, 2), band_hi = std::pow(kTwoPi * opt.band_hi_hz, 2);
    const int below_lo = opt.band_lo_hz > 0 ? count_eigenvalues_below(K, m, band_lo) : 0;
    nev = count_eigenvalues_below(K, m, band_hi) - below_lo;
    spdlog::info("{} eigenvalues in [{:.1f}, {:.1f}] Hz (inertia)", nev, opt.band_lo_hz, opt.band_hi_hz);
    if (nev <= 0)
      throw InputError("no mode in the band [" + std::to_string(opt.band_lo_hz) + ", " +
                           std::to_string(opt.band_hi_hz) + "] Hz",
                       "widen the band");
    // With σ at the band's centre, the nev eigenvalues nearest σ are exactly those in the band.
    sigma = 0.5 * (band_lo + band_hi);
    indefinite = true;
  }
  if (nev + num_rigid >= n)
    throw InputError("asked for " + std::to_string(nev) + " modes of a model with " + std::to_string(n) +
                         " unknowns",
                     "ask for fewer modes or refine the mesh");
  result.shift = sigma;

  const double t_factor = wall_seconds();
  ShiftSolveOp op(K, m, sigma, opt.factorization, indefinite);
  result.factor_seconds = wall_seconds() - t_factor;
  result.factor_nonzeros = op.nonzeros();
  MassOp mass_op(m);
  std::mt19937_64 rng(opt.seed);
  std::normal_distribution<double> normal;

  // One Lanczos run for `count` modes on the complement of `deflate`; returns M-orthonormal
  // Ritz vectors with their Rayleigh-Ritz eigenvalues, ascending.
  auto lanczos = [&](int count, const Eigen::MatrixXd& deflate, Eigen::VectorXd& lambda, Eigen::MatrixXd& phi) {
    const Eigen::MatrixXd Mdeflate = m * deflate;
    op.set_deflation(&deflate, &Mdeflate);
    const int ncv = std::min(n - int(deflate.cols()), opt.ncv > 0 ? opt.ncv : std::max(2 * count + 1, count + 20));
    Spectra::SymGEigsShiftSolver<ShiftSolveOp, MassOp, Spectra::GEigsMode::ShiftInvert> eigs(
        op, mass_op, count, ncv, sigma);
    // Start inside the range of the (deflated) operator, so that massless coordinates carry no
    // component of the infinite eigenvalues; seeded for reproducibility.
    Eigen::VectorXd r(n), start(n);
    for (int i = 0; i < n; ++i) r[i] = normal(rng);
    r = m * r;
    op.perform_op(r.data(), start.data());
    eigs.init(start.data());
    if (opt.progress) {
      spdlog::info("Lanczos: {} modes, basis {}, {} unknowns", count, ncv, n);
      op.report_progress_every(5.0, count);
    }
    eigs.compute(Spectra::SortRule::LargestMagn, opt.max_iterations, opt.tolerance, Spectra::SortRule::LargestAlge);
    if (eigs.info() != Spectra::CompInfo::Successful)
      throw NumericalError("the eigen-solve did not converge (" + std::to_string(eigs.num_iterations()) +
                           " restarts); try a larger Lanczos basis (ncv) or fewer modes");
    phi = eigs.eigenvectors();
    // Rayleigh-Ritz on the converged space: degenerate multiplets exactly M-orthonormal, K
    // diagonal on them (Spectra's vectors are orthonormal to ~1e-13 already).
    const Eigen::MatrixXd A = phi.transpose() * (K * phi);
    const Eigen::MatrixXd B = phi.transpose() * (m * phi);
    Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> rr(0.5 * (A + A.transpose()), 0.5 * (B + B.transpose()));
    lambda = rr.eigenvalues();
    phi = phi * rr.eigenvectors();
    op.set_deflation(nullptr, nullptr);
  };

  const double t_lanczos = wall_seconds();
  Eigen::VectorXd lambda;
  Eigen::MatrixXd phi;
  lanczos(nev, V, lambda, phi);
  spdlog::debug("first Lanczos run: {:.2f} s, {} operator applications", wall_seconds() - t_lanczos, op.applications());
  auto in_band = [&](double l) { return !indefinite || (l >= band_lo && l <= band_hi); };
  // A single-vector Krylov method can miss a copy of an exactly degenerate eigenvalue. The
  // inertia of K − λ_max M says how many eigenvalues lie below λ_max: any that were missed are
  // searched for again on the complement of everything found.
  // Each pass finds at least one more copy of every exactly degenerate eigenvalue.
  const int max_passes = 8;
  for (int pass = 0; pass <= max_passes && opt.verify_count; ++pass) {
    int missing = 0;
    if (indefinite) {
      int inside = 0;
      for (int i = 0; i < lambda.size(); ++i) inside += in_band(lambda[i]);
      missing = nev - inside;
    } else {
      // top: the nev-th lowest eigenvalue found so far; everything below it must be found.
      std::vector<double> sorted(lambda.data(), lambda.data() + lambda.size());
      std::sort(sorted.begin(), sorted.end());
      const double top = sorted[std::min<size_t>(nev, sorted.size()) - 1] * (1 + 1e-9);
      const int found_below = int(std::count_if(sorted.begin(), sorted.end(), [&](double l) { return l <= top; }));
      const double t_count = wall_seconds();
      missing = count_eigenvalues_below(K, m, top) - num_rigid - found_below;
      result.verify_seconds += wall_seconds() - t_count;
    }
    if (missing <= 0) break;
    if (pass == max_passes) {
      result.warnings.push_back(std::to_string(missing) + " eigenvalue(s) in the range were not found after " +
                                std::to_string(max_passes) + " deflated restarts");
      break;
    }
    spdlog::info("inertia check: {} eigenvalue(s) below the highest found were missed; searching again", missing);
    Eigen::MatrixXd found(n, V.cols() + phi.cols());
    found << V, phi;
    const Eigen::MatrixXd deflate = m_orthonormalize(found, m, Eigen::MatrixXd(n, 0));
    Eigen::VectorXd lambda2;
    Eigen::MatrixXd phi2;
    lanczos(missing, deflate, lambda2, phi2);
    Eigen::VectorXd all_lambda(lambda.size() + lambda2.size());
    all_lambda << lambda, lambda2;
    Eigen::MatrixXd all_phi(n, phi.cols() + phi2.cols());
    all_phi << phi, phi2;
    std::vector<int> order(all_lambda.size());
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](int a, int b) { return all_lambda[a] < all_lambda[b]; });
    lambda.resize(all_lambda.size());
    phi.resize(n, all_phi.cols());
    for (size_t i = 0; i < order.size(); ++i) lambda[i] = all_lambda[order[i]], phi.col(i) = all_phi.col(order[i]);
  }
  result.lanczos_seconds = wall_seconds() - t_lanczos;
  result.operator_applications = op.applications();

  // The deflated rigid motions are the rigid modes: check that they cost no energy.
  result.rigid_modes_removed = num_rigid;
  if (num_rigid > 0) {
    const Eigen::MatrixXd KV = V.transpose() * (K * V);
    const double rigid_energy = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(KV).eigenvalues().cwiseAbs().maxCoeff();
    spdlog::debug("rigid motions: max |eig(V^T K V)| = {:.3e}, lowest elastic lambda = {:.3e}", rigid_energy,
                  lambda.minCoeff());
    if (rigid_energy > 1e-6 * std::abs(lambda.minCoeff()))
      result.warnings.push_back("the rigid motions are not free (their energy is " + std::to_string(rigid_energy) +
                                "): is the body constrained?");
  }
  if (!indefinite && num_rigid != opt.expected_rigid_modes)
    result.warnings.push_back("found " + std::to_string(num_rigid) + " rigid modes, expected " +
                              std::to_string(opt.expected_rigid_modes) +
                              (num_rigid > opt.expected_rigid_modes ? " (is the mesh in several pieces?)" : ""));
  std::vector<int> keep;
  for (int i = 0; i < lambda.size(); ++i) {
    if (!in_band(lambda[i])) continue;
    if (std::abs(lambda[i]) < 1e-9 * lambda_scale)
      result.warnings.push_back("mode with lambda = " + std::to_string(lambda[i]) +
                                " has no stiffness but is not rigid: a mechanism in the mesh?");
    keep.push_back(i);
  }
  if (opt.num_modes > 0 && int(keep.size()) > opt.num_modes) keep.resize(opt.num_modes);
  if (opt.fmax_hz > 0 && opt.max_modes > 0 && int(keep.size()) > opt.max_modes) keep.resize(opt.max_modes);
  if (int(keep.size()) < nev)
    result.warnings.push_back("only " + std::to_string(keep.size()) + " of " + std::to_string(nev) +
                              " modes converged");

  const int r_count = int(keep.size());
  result.eigenvalues.resize(r_count);
  result.vectors.resize(n, r_count);
  result.residuals.resize(r_count);
  const double k_norm = matrix_one_norm(K), m_norm = matrix_one_norm(m);
  for (int j = 0; j < r_count; ++j) {
    const int i = keep[j];
    result.eigenvalues[j] = lambda[i];
    result.vectors.col(j) = phi.col(i);
    const Eigen::VectorXd res = K * phi.col(i) - lambda[i] * (m * phi.col(i));
    result.residuals[j] = res.norm() / ((k_norm + std::abs(lambda[i]) * m_norm) * phi.col(i).norm());
  }
  result.total_seconds = wall_seconds() - t_start;
  for (const auto& w : result.warnings) spdlog::warn("{}", w);
  return result;
}

}  // namespace shellsound
