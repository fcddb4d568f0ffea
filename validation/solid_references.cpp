#include "validation/solid_references.h"

#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "modal/eigen_solve.h"
#include "validation/solid_common.h"

namespace shellsound {

// ---------------------------------------------------------------------------------------------
// References
// ---------------------------------------------------------------------------------------------

std::vector<double> timoshenko_free_free_hz(const Material& m, double L, double b, double h, int count) {
  // A 1-D Timoshenko FE model, converged far below the 3-D tolerances: linear w and ψ on n
  // elements, shear strain γ = w' − ψ integrated at the midpoint (the standard locking-free
  // choice; error O(l_e²) with l_e = L/n), consistent mass for ρA ẅ and ρI ψ̈. Shooting on the
  // 4-state ODE instead loses the bending solutions under the e^{L sqrt(κGA/EI)} growth of the
  // shear ones, hence the FE model. The two rigid motions (w = 1; w = x, ψ = 1) are deflated.
  const int n = 1000;
  const double E = m.youngs_modulus, nu = m.poisson_ratio, rho = m.density, G = E / (2 * (1 + nu));
  const double kappa = 10 * (1 + nu) / (12 + 11 * nu), A = b * h, I = b * h * h * h / 12, le = L / n;
  std::vector<Eigen::Triplet<double>> kt, mt;
  for (int e = 0; e < n; ++e) {
    const int d[4] = {2 * e, 2 * e + 1, 2 * e + 2, 2 * e + 3};  // w1, ψ1, w2, ψ2
    const double bs[4] = {-1 / le, -0.5, 1 / le, -0.5};         // γ = (w2 − w1)/l_e − (ψ1 + ψ2)/2
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) kt.emplace_back(d[i], d[j], kappa * G * A * le * bs[i] * bs[j]);
    const double kb = E * I / le;  // ∫ EI ψ'²
    kt.emplace_back(d[1], d[1], kb), kt.emplace_back(d[3], d[3], kb);
    kt.emplace_back(d[1], d[3], -kb), kt.emplace_back(d[3], d[1], -kb);
    for (int k : {0, 1}) {  // ρA (w) and ρI (ψ), consistent: l_e/6 [[2, 1], [1, 2]]
      const double c = (k == 0 ? rho * A : rho * I) * le / 6;
      mt.emplace_back(d[k], d[k], 2 * c), mt.emplace_back(d[k + 2], d[k + 2], 2 * c);
      mt.emplace_back(d[k], d[k + 2], c), mt.emplace_back(d[k + 2], d[k], c);
    }
  }
  const int N = 2 * (n + 1);
  Eigen::SparseMatrix<double> K(N, N), M(N, N);
  K.setFromTriplets(kt.begin(), kt.end());
  M.setFromTriplets(mt.begin(), mt.end());
  Eigen::MatrixXd rigid = Eigen::MatrixXd::Zero(N, 2);
  for (int i = 0; i <= n; ++i) {
    rigid(2 * i, 0) = 1;
    rigid(2 * i, 1) = i * le / L;
    rigid(2 * i + 1, 1) = 1 / L;
  }
  EigenSolveOptions o;
  o.num_modes = count;
  o.expected_rigid_modes = 2;
  o.progress = false;
  const EigenSolveResult r = solve_generalized_modes(K, M, rigid, o);
  std::vector<double> f;
  for (int i = 0; i < count; ++i) f.push_back(std::sqrt(r.eigenvalues[i]) / (2 * kPi));
  return f;
}

std::vector<double> euler_bernoulli_free_free_hz(const Material& m, double L, double h, int count) {
  static const double beta_L[] = {4.730040745, 7.853204624, 10.995607838, 14.137165491, 17.278759657, 20.420352246};
  std::vector<double> f;
  for (int i = 0; i < count; ++i) {
    const double bl = i < 6 ? beta_L[i] : (2 * i + 3) * kPi / 2;
    // I/A = h²/12
    f.push_back(bl * bl * std::sqrt(m.youngs_modulus * h * h / 12 / (m.density * std::pow(L, 4))) / (2 * kPi));
  }
  return f;
}

double axial_bar_hz(const Material& m, double L, int n) { return n / (2 * L) * std::sqrt(m.youngs_modulus / m.density); }

double saint_venant_beta(double r) {
  // J = β b h³ with β = (1/3) [1 − (192/π⁵)(h/b) Σ_{k odd} tanh(kπ b/(2h)) / k⁵]  (Timoshenko &
  // Goodier, torsion of a rectangle; r = b/h ≥ 1).
  double s = 0;
  for (int k = 1; k < 200; k += 2) s += std::tanh(k * kPi * r / 2) / std::pow(k, 5);
  return (1 - 192 / std::pow(kPi, 5) / r * s) / 3;
}

double torsion_bar_hz(const Material& m, double L, double b, double h, int n) {
  const double G = m.youngs_modulus / (2 * (1 + m.poisson_ratio));
  const double bb = std::max(b, h), hh = std::min(b, h);
  const double J = saint_venant_beta(bb / hh) * bb * hh * hh * hh, Ip = b * h * (b * b + h * h) / 12;
  return n / (2 * L) * std::sqrt(G * J / (m.density * Ip));
}

double sphere_t2_omega_a_over_cs() {
  // (n − 1) j_n(x) − x j_{n+1}(x) = 0 with n = 2 (docs/theory.md §4.5), j_n by upward recurrence
  // (stable here, x > n), bisection on [2, 3].
  auto g = [](double x) {
    const double j0 = std::sin(x) / x, j1 = std::sin(x) / (x * x) - std::cos(x) / x;
    const double j2 = 3 / x * j1 - j0, j3 = 5 / x * j2 - j1;
    return j2 - x * j3;
  };
  double lo = 2, hi = 3;
  if (g(lo) * g(hi) > 0) throw std::logic_error("sphere_t2_omega_a_over_cs: no bracket");
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    (g(lo) * g(mid) <= 0 ? hi : lo) = mid;
  }
  return 0.5 * (lo + hi);
}

double sphere_s2_omega_a_over_cs(double nu) {
  // docs/theory.md §4.5 (traction-free determinant): ν = 0.25, 0.29, 0.30.
  static const double table[][2] = {{0.25, 2.6399}, {0.29, 2.6450}, {0.30, 2.6462}};
  for (int i = 0; i < 2; ++i)
    if (nu >= table[i][0] - 1e-12 && nu <= table[i + 1][0] + 1e-12) {
      const double t = (nu - table[i][0]) / (table[i + 1][0] - table[i][0]);
      return table[i][1] + t * (table[i + 1][1] - table[i][1]);
    }
  throw std::invalid_argument("sphere_s2_omega_a_over_cs: tabulated for 0.25 <= nu <= 0.30 only");
}

}  // namespace shellsound
