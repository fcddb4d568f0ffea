#pragma once
// The outgoing spherical-wave expansion from which an acoustic transfer (transfer.h) samples its
// shells.
#include <Eigen/Core>
#include <vector>

#include "acoustics/helmholtz_pml.h"

namespace shellsound::acoustics {

// The outgoing spherical-wave expansion of a solved field beyond a sphere R_s (see transfer_expansion.cpp).
class OutgoingExpansion {
 public:
  // Expands solution `index` of the solver in degrees ≤ n_max and keeps those ≤ resolved_degree,
  // the finest the FEM mesh represents on the sphere: above it, what the projection finds is the
  // mesh's own error (waves at its element scale), however large.
  OutgoingExpansion(const HelmholtzPmlSolver& solver, int index, const Eigen::Vector3d& center, double radius,
                    double k, int n_max, double noise_floor, int resolved_degree);
  // p at center + R_i d, [nR, D].
  Eigen::MatrixXcd pressure(const std::vector<double>& radii, const std::vector<Eigen::Vector3d>& directions) const;
  // The same on the tensor grid θ_t × φ_f, columns θ-major (as ffat_grid_directions), by
  // separation of variables.
  Eigen::MatrixXcd pressure_on_grid(const std::vector<double>& radii, const std::vector<double>& theta,
                                    const std::vector<double>& phi) const;
  // sqrt of the energy share of the two highest degrees at R_s: the truncation's size.
  double tail_fraction() const { return tail_; }
  // The highest degree n kept above the noise floor (−1: none): an M-term FFAT expansion holds
  // the expanded field exactly when M ≥ n + 1 (h_n(x) = h_0(x) Σ_{j≤n} b_nj x^{−j}).
  int highest_degree() const;
  // sqrt of the share of degrees ≥ n in ∮|p|² over the sphere of radius R (outside R_s).
  double share_from_degree(int n, double radius) const;
  int max_degree() const { return n_max_; }
  // Power radiated to infinity (W): the far-field flux Σ |c_nm|² / (2ρck²).
  double radiated_power(double air_density, double sound_speed) const;

 private:
  Eigen::MatrixXcd radial_coefficients(const std::vector<double>& radii) const;

  Eigen::Vector3d center_;
  double radius_, k_;
  int n_max_;
  Eigen::VectorXcd coefficients_;  // c_nm, (n, m) in the order n = 0.., m = −n..n
  double tail_ = 0;
};

}  // namespace shellsound::acoustics
