#pragma once
// Least-squares fit of the FFAT coefficients Ψ_j from pressure samples on concentric spheres
// (docs/theory.md §2.4): per direction, q_i = p_i / h_0(kR_i) = Σ_{j=1}^M Ψ_j x_i^{j-1}, x_i = 1/(kR_i).
#include <Eigen/Core>
#include <vector>

namespace shellsound::acoustics {

struct FfatFit {
  // [M, D]: row j-1 holds Ψ_j for each of the D directions (columns as in `pressure`).
  Eigen::MatrixXcd psi;
  // Misfit in p (not q): r_d,i = h_0(kR_i) Σ_j Ψ_j,d x_i^{j-1} - p_d,i, 2-norm over the radii,
  //   relative_residual = max_d ||r_d|| / max_d ||p_d||,
  // i.e. the worst direction's misfit relative to the loudest direction. Dividing each direction
  // by its own ||p_d|| instead would let the nodal directions of a mode (where p is only solver
  // noise) dominate; that per-direction figure is in direction_residual.
  double relative_residual = 0.0;
  // max_d ||r_d|| / ||p_d|| over the directions with ||p_d|| > 0.
  double direction_residual = 0.0;
  // 2-norm condition number σ_max/σ_min of the row-weighted, column-scaled Vandermonde matrix
  // the fit solves. For a field whose q is the same size at every radius (unit weights) it
  // depends only on the radius ratios and M (docs/theory.md §2.4's table).
  double condition = 0.0;
};

// Fits M = `terms` coefficients for every direction. radii: the nR >= M+1 sample radii (any
// order, distinct, > 0); pressure: [nR, D], p(R_i, direction d). Least squares in q weighted
// per radius, w_i = 1 / max_d |q_i,d|, so that each radius's misfit counts relative to the field
// there (the measure a map is judged by; docs/theory.md §2.4 lists the unweighted fit and the one
// weighted by |h_0|², both of which let the near radii dominate at low kR and bias Ψ_1). The
// matrix V_ij = w_i x_i^{j-1}/s_j, s_j = max_i w_i x_i^{j-1}, is the same for every direction: one
// column-pivoted QR solves all of them, then Ψ_j = c_j / s_j.
// Throws InputError for nR < M+1, M < 1, non-positive, non-finite or duplicate radii, a wrong
// number of rows, non-finite samples or k <= 0.
FfatFit fit_ffat(double k, const std::vector<double>& radii, const Eigen::MatrixXcd& pressure, int terms);

// Leave-one-radius-out misfits of fit_ffat's fits, for M = 1..max_terms (entry M − 1): the largest
// over radii o of ‖p̂_o − p_o‖ / ‖p_o‖ over the directions, p̂_o being radius o's samples as
// predicted by the M-term fit to all the other radii. With the row weights fixed (each depends
// only on its own row) the fit is linear in the samples, so the fits run on the nR columns of a
// QR reduction of the samples instead of on every direction: the cost of an nR-direction fit
// per (M, o) after one QR. Needs nR ≥ max_terms + 2 (std::invalid_argument otherwise); the inputs
// are checked as fit_ffat's.
std::vector<double> ffat_leave_one_out_misfits(double k, const std::vector<double>& radii,
                                               const Eigen::MatrixXcd& pressure, int max_terms);

// Contribution of the fit's last term j = M at the sample radii (docs/theory.md §2.3's test of an
// extra term): max over directions d and radii i of |Ψ_M,d| (kR_i)^{1-M} |h_0(kR_i)|, relative
// to max_{d,i} |p_d,i|. Near machine precision when the field holds only M-1 terms.
double extra_term_contribution(const FfatFit& fit, double k, const std::vector<double>& radii,
                               const Eigen::MatrixXcd& pressure);

}  // namespace shellsound::acoustics
