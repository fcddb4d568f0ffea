// Spherical-harmonic analysis on a sphere for the transfer: the sphere quadrature, the Neumann
// data's angular degree, and the outgoing expansion of a solved field (transfer_expansion.h).
#include "acoustics/transfer_expansion.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <string>

#include "acoustics/spherical_functions.h"
#include "acoustics/transfer_internal.h"
#include "common/log.h"

namespace shellsound::acoustics {

using cplx = std::complex<double>;

namespace {

// Gauss–Legendre nodes and weights on [−1, 1] (Newton on P_n).
void gauss_legendre(int n, std::vector<double>* x, std::vector<double>* w) {
  x->resize(size_t(n));
  w->resize(size_t(n));
  for (int i = 0; i < n; ++i) {
    double z = std::cos(M_PI * (i + 0.75) / (n + 0.5)), dp = 1;
    for (int it = 0; it < 100; ++it) {
      double p0 = 1, p1 = z;
      for (int j = 2; j <= n; ++j) {
        const double p2 = ((2 * j - 1) * z * p1 - (j - 1) * p0) / j;
        p0 = p1;
        p1 = p2;
      }
      dp = n * (z * p1 - p0) / (z * z - 1);
      const double dz = p1 / dp;
      z -= dz;
      if (std::abs(dz) < 1e-15) break;
    }
    (*x)[size_t(i)] = z;
    (*w)[size_t(i)] = 2 / ((1 - z * z) * dp * dp);
  }
}

// Gauss–Legendre in cos θ (nq nodes) times the trapezoid rule in φ (2 n_max + 2 nodes): exact for
// products of harmonics of degree ≤ n_max when nq ≥ n_max + 1.
struct SphereQuadrature {
  int n_max, nq, nphi;
  std::vector<double> x, w;
  SphereQuadrature(int n_max_, int nq_) : n_max(n_max_), nq(nq_), nphi(2 * n_max_ + 2) { gauss_legendre(nq, &x, &w); }
  double theta(int i) const { return std::acos(x[size_t(i)]); }
  double phi(int j) const { return 2 * M_PI * j / nphi; }
  // Unit directions of the nodes, θ-major.
  std::vector<Eigen::Vector3d> directions() const {
    std::vector<Eigen::Vector3d> d;
    for (int i = 0; i < nq; ++i)
      for (int j = 0; j < nphi; ++j)
        d.emplace_back(std::sin(theta(i)) * std::cos(phi(j)), std::sin(theta(i)) * std::sin(phi(j)), std::cos(theta(i)));
    return d;
  }
  // c_nm = ∮ f Y_nm dΩ from f at directions(), (n, m) in real_spherical_harmonics_upto's order.
  std::vector<cplx> project(const std::vector<cplx>& f) const {
    const int Q = (n_max + 1) * (n_max + 1);
    std::vector<cplx> c(size_t(Q), 0.0);
    for (int i = 0; i < nq; ++i)
      for (int j = 0; j < nphi; ++j) {
        const cplx weighted = w[size_t(i)] * (2 * M_PI / nphi) * f[size_t(i * nphi + j)];
        const std::vector<double> y = real_spherical_harmonics_upto(n_max, theta(i), phi(j));
        for (int q = 0; q < Q; ++q) c[size_t(q)] += weighted * y[size_t(q)];
      }
    return c;
  }
};

}  // namespace

namespace transfer_detail {

// The data on the sphere projected by Gauss–Legendre in cos θ and the trapezoid rule in φ, exact
// for degrees ≤ n_max; the degree whose cumulative energy first reaches 1 − 1e-4 of the total.
int estimate_angular_degree(const NeumannData& g, const Eigen::Vector3d& center, double a) {
  const int n_max = 24;
  const SphereQuadrature quadrature(n_max, n_max + 2);
  std::vector<cplx> values;
  for (const Eigen::Vector3d& n : quadrature.directions()) values.push_back(g(center + a * n, n));
  const std::vector<cplx> c = quadrature.project(values);
  std::vector<double> energy(size_t(n_max + 1), 0.0);
  for (int n = 0, q = 0; n <= n_max; ++n)
    for (int m = -n; m <= n; ++m, ++q) energy[size_t(n)] += std::norm(c[size_t(q)]);
  double total = 0;
  for (double e : energy) total += e;
  double cumulative = 0;
  for (int n = 0; n <= n_max; ++n) {
    cumulative += energy[n];
    if (cumulative >= (1 - 1e-4) * total) return n;
  }
  return n_max;
}

}  // namespace transfer_detail

// The FEM solution on the sphere R_s expanded in outgoing waves (docs/theory.md §1.4, §2.2):
//   c_nm = ∮ p(R_s, ·) Y_nm dΩ / h_n(k R_s),   p(R, θ, φ) = Σ_nm c_nm h_n(kR) Y_nm(θ, φ),
// exact for R ≥ R_s when every source lies inside R_s. The quadrature (Gauss–Legendre in cos θ
// times the trapezoid rule in φ) integrates the products exactly up to degree n_max.
OutgoingExpansion::OutgoingExpansion(const HelmholtzPmlSolver& solver, int index, const Eigen::Vector3d& center,
                                     double radius, double k, int n_max, double noise_floor, int resolved_degree)
    : center_(center), radius_(radius), k_(k), n_max_(n_max) {
  const SphereQuadrature quadrature(n_max, n_max + 1);
  std::vector<Eigen::Vector3d> points;
  for (const Eigen::Vector3d& d : quadrature.directions()) points.push_back(center + radius * d);
  const std::vector<cplx> c = quadrature.project(solver.pressure(index, points));
  coefficients_ = Eigen::Map<const Eigen::VectorXcd>(c.data(), Eigen::Index(c.size()));
  const std::vector<cplx> h = spherical_hankel1_upto(n_max, k * radius);
  // Energy per degree at R_s, before dividing by h_n.
  std::vector<double> degree_energy(size_t(n_max + 1), 0.0);
  for (int n = 0, q = 0; n <= n_max; ++n)
    for (int m = -n; m <= n; ++m, ++q) {
      degree_energy[size_t(n)] += std::norm(coefficients_[q]);
      coefficients_[q] /= h[size_t(n)];
    }
  double total = 0;
  for (double e : degree_energy) total += e;
  if (spdlog::should_log(spdlog::level::debug)) {
    std::string spectrum;
    for (int n = 0; n <= n_max; ++n)
      spectrum += fmt::format(" {}:{:.1e}", n, total > 0 ? std::sqrt(degree_energy[size_t(n)] / total) : 0.0);
    spdlog::debug("outgoing expansion at R = {:.4g} m, kR = {:.3g}, share per degree:{}", radius, k * radius, spectrum);
  }
  // Coefficients whose wave at R_s is below the noise floor (relative to the largest), or of a
  // degree finer than the mesh resolves, are the FEM's discretization error, not radiation:
  // dropped, so that the FFAT fit does not turn them into spurious higher terms. The second kind
  // can be above the floor: on the shells path's cube sphere (40 Q2 nodes around a great circle)
  // the order-3 sphere at ka = π had 2.5e-3 of its field at R_s in degrees 17–21, at two nodes
  // per wavelength; decaying like (R_s/R)^{n+1} they are gone by 1.5a, but close in the fit's
  // fifth term held them, at 1.4e-2 of |p| (test TransferShells.OrderThreeExtraTermStandard).
  double largest = 0;
  for (int n = 0, q = 0; n <= n_max; ++n)
    for (int m = -n; m <= n; ++m, ++q) largest = std::max(largest, std::abs(coefficients_[q] * h[size_t(n)]));
  for (int n = 0, q = 0; n <= n_max; ++n)
    for (int m = -n; m <= n; ++m, ++q)
      if (n > resolved_degree || std::abs(coefficients_[q] * h[size_t(n)]) < noise_floor * largest) coefficients_[q] = 0;
  if (resolved_degree < n_max && spdlog::should_log(spdlog::level::debug)) {
    double above = 0;
    for (int n = resolved_degree + 1; n <= n_max; ++n) above += degree_energy[size_t(n)];
    spdlog::debug("outgoing expansion: degrees {}-{}, finer than the mesh resolves, dropped ({:.1e} of the field at R_s)",
                  resolved_degree + 1, n_max, total > 0 ? std::sqrt(above / total) : 0.0);
  }
  tail_ = total > 0 ? std::sqrt((degree_energy[size_t(n_max)] + (n_max > 0 ? degree_energy[size_t(n_max - 1)] : 0)) / total)
                    : 0;
}

int OutgoingExpansion::highest_degree() const {
  for (int n = n_max_; n >= 0; --n)
    for (int q = n * n; q < (n + 1) * (n + 1); ++q)
      if (coefficients_[q] != cplx(0)) return n;
  return -1;
}

// Y_nm are orthonormal: ∮|p|² dΩ at R is Σ |c_nm h_n(kR)|².
double OutgoingExpansion::share_from_degree(int n_from, double radius) const {
  const std::vector<cplx> h = spherical_hankel1_upto(n_max_, k_ * radius);
  double above = 0, total = 0;
  for (int n = 0, q = 0; n <= n_max_; ++n)
    for (int m = -n; m <= n; ++m, ++q) {
      const double e = std::norm(coefficients_[q] * h[size_t(n)]);
      total += e;
      if (n >= n_from) above += e;
    }
  return total > 0 ? std::sqrt(above / total) : 0;
}

// Far field p → Σ c_nm (−i)^{n+1} e^{ikR}/(kR) Y_nm, so W = ∮ |p|²/(2ρc) R² dΩ = Σ |c_nm|² / (2ρck²).
double OutgoingExpansion::radiated_power(double air_density, double sound_speed) const {
  return coefficients_.squaredNorm() / (2 * air_density * sound_speed * k_ * k_);
}

// B(q, i) = c_q h_n(q)(k R_i): the expansion's coefficients at each radius, [Q, nR].
Eigen::MatrixXcd OutgoingExpansion::radial_coefficients(const std::vector<double>& radii) const {
  Eigen::MatrixXcd B(coefficients_.size(), Eigen::Index(radii.size()));
  for (size_t i = 0; i < radii.size(); ++i) {
    const std::vector<cplx> h = spherical_hankel1_upto(n_max_, k_ * radii[i]);
    for (int n = 0, q = 0; n <= n_max_; ++n)
      for (int m = -n; m <= n; ++m, ++q) B(q, Eigen::Index(i)) = coefficients_[q] * h[size_t(n)];
  }
  return B;
}

Eigen::MatrixXcd OutgoingExpansion::pressure(const std::vector<double>& radii,
                                             const std::vector<Eigen::Vector3d>& directions) const {
  std::vector<double> theta, phi;
  for (const Eigen::Vector3d& d : directions) {
    const auto [t, f] = direction_angles(d);
    theta.push_back(t);
    phi.push_back(f);
  }
  return harmonic_sum_at(radial_coefficients(radii), n_max_, theta, phi);
}

Eigen::MatrixXcd OutgoingExpansion::pressure_on_grid(const std::vector<double>& radii, const std::vector<double>& theta,
                                                     const std::vector<double>& phi) const {
  return harmonic_sum_on_grid(radial_coefficients(radii), n_max_, theta, phi);
}

}  // namespace shellsound::acoustics
