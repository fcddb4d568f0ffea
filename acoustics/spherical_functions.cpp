#include "acoustics/spherical_functions.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <stdexcept>
#include <string>

namespace shellsound::acoustics {

namespace {

constexpr double kPi = 3.14159265358979323846264338327950288;
const std::complex<double> kI(0.0, 1.0);

// Fully normalized associated Legendre function P̄_n^m(x) = N_nm P_n^m(x), m >= 0, without the
// Condon–Shortley phase, by the standard recurrences (no factorials):
//   P̄_0^0 = 1/sqrt(4π),  P̄_m^m = sqrt((2m+1)/(2m)) sqrt(1-x²) P̄_{m-1}^{m-1},
//   P̄_{m+1}^m = sqrt(2m+3) x P̄_m^m,
//   P̄_n^m = a_nm (x P̄_{n-1}^m - b_nm P̄_{n-2}^m),
//   a_nm = sqrt((4n²-1)/(n²-m²)),  b_nm = sqrt(((n-1)²-m²)/(4(n-1)²-1)).

// P̄_l^m(x) for l = m..n from P̄_m^m = pmm, upward in the degree by the last two recurrences
// above; store(l, P̄_l^m) receives each.
template <class Store>
void legendre_upward(int n, int m, double x, double pmm, Store&& store) {
  store(m, pmm);
  if (n == m) return;
  double p_prev = pmm;                            // P̄_{l-2}^m
  double p = std::sqrt(2.0 * m + 3.0) * x * pmm;  // P̄_{l-1}^m, l-1 = m+1
  store(m + 1, p);
  for (int l = m + 2; l <= n; ++l) {
    const double ll = double(l), mm = double(m);
    const double a = std::sqrt((4.0 * ll * ll - 1.0) / (ll * ll - mm * mm));
    const double b = std::sqrt(((ll - 1.0) * (ll - 1.0) - mm * mm) / (4.0 * (ll - 1.0) * (ll - 1.0) - 1.0));
    const double next = a * (x * p - b * p_prev);
    p_prev = p;
    p = next;
    store(l, p);
  }
}

// P̄_n^m(x) alone (normalized_legendre_table gives all of them at once).
double normalized_legendre(int n, int m, double x) {
  const double s = std::sqrt(std::max(0.0, (1.0 - x) * (1.0 + x)));
  double pmm = 1.0 / std::sqrt(4.0 * kPi);
  for (int l = 1; l <= m; ++l) pmm *= std::sqrt((2.0 * l + 1.0) / (2.0 * l)) * s;
  double value = pmm;
  legendre_upward(n, m, x, pmm, [&](int, double p) { value = p; });
  return value;
}

void check_degree_order(const char* who, int n, int m) {
  if (n < 0 || std::abs(m) > n)
    throw std::invalid_argument(std::string(who) + ": need n >= 0 and |m| <= n, got n = " + std::to_string(n) +
                                ", m = " + std::to_string(m));
}

}  // namespace

std::vector<std::complex<double>> spherical_hankel1_upto(int nmax, double x) {
  if (!(x > 0.0) || !std::isfinite(x))
    throw std::invalid_argument("spherical_hankel1: argument must be positive and finite, got " + std::to_string(x));
  if (nmax < 0) throw std::invalid_argument("spherical_hankel1: order must be >= 0");
  std::vector<std::complex<double>> h(size_t(nmax) + 1);
  const std::complex<double> e = std::exp(kI * x);
  h[0] = -kI * e / x;                              // h_0 = -i e^{ix}/x
  if (nmax >= 1) h[1] = -e * (x + kI) / (x * x);   // h_1 = -e^{ix}(x+i)/x²
  for (int n = 1; n < nmax; ++n) h[size_t(n) + 1] = (2.0 * n + 1.0) / x * h[size_t(n)] - h[size_t(n) - 1];
  return h;
}

std::complex<double> spherical_hankel1(int n, double x) { return spherical_hankel1_upto(n, x)[size_t(n)]; }

std::complex<double> spherical_hankel1_derivative(int n, double x) {
  if (n == 0) return -spherical_hankel1(1, x);
  const auto h = spherical_hankel1_upto(n, x);
  return h[size_t(n) - 1] - (n + 1.0) / x * h[size_t(n)];
}

double real_spherical_harmonic(int n, int m, double theta, double phi) {
  check_degree_order("real_spherical_harmonic", n, m);
  const int am = std::abs(m);
  const double p = normalized_legendre(n, am, std::cos(theta));
  if (m == 0) return p;
  const double sqrt2 = 1.4142135623730950488016887242097;
  return sqrt2 * p * (m > 0 ? std::cos(am * phi) : std::sin(am * phi));
}

std::vector<double> normalized_legendre_table(int n_max, double x) {
  if (n_max < 0) throw std::invalid_argument("normalized_legendre_table: need n_max >= 0");
  std::vector<double> table(size_t((n_max + 1) * (n_max + 2) / 2));
  // pmm as normalized_legendre builds it, then the same column recurrence: the two agree exactly.
  const double s = std::sqrt(std::max(0.0, (1.0 - x) * (1.0 + x)));
  double pmm = 1.0 / std::sqrt(4.0 * kPi);
  for (int m = 0; m <= n_max; ++m) {
    if (m > 0) pmm *= std::sqrt((2.0 * m + 1.0) / (2.0 * m)) * s;
    legendre_upward(n_max, m, x, pmm, [&](int l, double p) { table[size_t(l * (l + 1) / 2 + m)] = p; });
  }
  return table;
}

std::vector<double> real_spherical_harmonics_upto(int n_max, double theta, double phi) {
  const std::vector<double> p = normalized_legendre_table(n_max, std::cos(theta));
  std::vector<double> cos_m(size_t(n_max + 1)), sin_m(size_t(n_max + 1));
  for (int m = 0; m <= n_max; ++m) {
    cos_m[size_t(m)] = std::cos(m * phi);
    sin_m[size_t(m)] = std::sin(m * phi);
  }
  const double sqrt2 = 1.4142135623730950488016887242097;
  std::vector<double> y(size_t((n_max + 1) * (n_max + 1)));
  for (int n = 0, q = 0; n <= n_max; ++n)
    for (int m = -n; m <= n; ++m, ++q) {
      const int am = std::abs(m);
      const double pn = p[size_t(n * (n + 1) / 2 + am)];
      y[size_t(q)] = m == 0 ? pn : sqrt2 * pn * (m > 0 ? cos_m[size_t(am)] : sin_m[size_t(am)]);
    }
  return y;
}

namespace {
// A B of a real A and a complex B as two real products (a complex product on a cast A would copy
// it as complex and do four times the flops).
Eigen::MatrixXcd real_times_complex(const Eigen::MatrixXd& A, const Eigen::MatrixXcd& B) {
  const Eigen::MatrixXd re = A * B.real(), im = A * B.imag();
  Eigen::MatrixXcd product(re.rows(), re.cols());
  product.real() = re;
  product.imag() = im;
  return product;
}

void check_harmonic_sum(const char* who, const Eigen::MatrixXcd& B, int n_max) {
  if (n_max < 0 || B.rows() != Eigen::Index((n_max + 1) * (n_max + 1)))
    throw std::invalid_argument(std::string(who) + ": B has " + std::to_string(B.rows()) + " rows for degree " +
                                std::to_string(n_max) + " (needs (n_max + 1)^2)");
}
}  // namespace

Eigen::MatrixXcd harmonic_sum_at(const Eigen::MatrixXcd& B, int n_max, const std::vector<double>& theta,
                                 const std::vector<double>& phi) {
  check_harmonic_sum("harmonic_sum_at", B, n_max);
  if (theta.size() != phi.size())
    throw std::invalid_argument("harmonic_sum_at: " + std::to_string(theta.size()) + " polar and " +
                                std::to_string(phi.size()) + " azimuthal angles (one pair per direction)");
  // f = (Y B)ᵀ with Y(d, q) = Y_q(θ_d, φ_d).
  Eigen::MatrixXd Y(Eigen::Index(theta.size()), B.rows());
  for (size_t d = 0; d < theta.size(); ++d) {
    const std::vector<double> y = real_spherical_harmonics_upto(n_max, theta[d], phi[d]);
    Y.row(Eigen::Index(d)) = Eigen::Map<const Eigen::RowVectorXd>(y.data(), Eigen::Index(y.size()));
  }
  return real_times_complex(Y, B).transpose();
}

// Y_nm(θ, φ) = P̄_n^|m|(cos θ) T_m(φ) with T_0 = 1, T_m = √2 cos mφ, T_−m = √2 sin mφ, so
//   f_i(θ_t, φ_f) = Σ_m T_m(φ_f) L_m(θ_t, i),   L_m(θ, i) = Σ_{n ≥ |m|} P̄_n^|m|(cos θ) B(nm, i):
// (2N+1) multiply-adds per direction and column, and (N+1)² per θ, where harmonic_sum_at spends
// (N+1)² per direction (at N = 48 on a 257×512 grid, 25× fewer).
Eigen::MatrixXcd harmonic_sum_on_grid(const Eigen::MatrixXcd& B, int n_max, const std::vector<double>& theta,
                                      const std::vector<double>& phi) {
  check_harmonic_sum("harmonic_sum_on_grid", B, n_max);
  const int N = n_max, orders = 2 * N + 1;
  const Eigen::Index nphi = Eigen::Index(phi.size());
  const double sqrt2 = 1.4142135623730950488016887242097;
  Eigen::MatrixXd T(nphi, orders);  // column m + N
  for (Eigen::Index f = 0; f < nphi; ++f)
    for (int m = -N; m <= N; ++m)
      T(f, m + N) = m == 0 ? 1.0 : sqrt2 * (m > 0 ? std::cos(m * phi[size_t(f)]) : std::sin(-m * phi[size_t(f)]));
  Eigen::MatrixXcd values(B.cols(), Eigen::Index(theta.size()) * nphi);
  Eigen::MatrixXcd L(orders, B.cols());
  for (size_t t = 0; t < theta.size(); ++t) {
    const std::vector<double> P = normalized_legendre_table(N, std::cos(theta[t]));
    L.setZero();
    for (int n = 0, q = 0; n <= N; ++n)
      for (int m = -n; m <= n; ++m, ++q) L.row(m + N) += P[size_t(n * (n + 1) / 2 + std::abs(m))] * B.row(q);
    values.middleCols(Eigen::Index(t) * nphi, nphi) = real_times_complex(T, L).transpose();
  }
  return values;
}

std::complex<double> complex_spherical_harmonic(int n, int m, double theta, double phi) {
  check_degree_order("complex_spherical_harmonic", n, m);
  const int am = std::abs(m);
  const double p = normalized_legendre(n, am, std::cos(theta));
  const double cs = (am % 2) ? -1.0 : 1.0;  // Condon–Shortley phase (-1)^m
  const std::complex<double> y_pos = cs * p * std::exp(kI * (double(am) * phi));
  // Y_n^{-m} = (-1)^m conj(Y_n^m): the phases cancel, leaving P̄ e^{-imφ}.
  return m >= 0 ? y_pos : cs * std::conj(y_pos);
}

std::pair<double, double> direction_angles(const Eigen::Vector3d& d) {
  const double rho = std::hypot(d.x(), d.y());
  // atan2 of (ρ, z) rather than acos(z/r): accurate near the poles.
  const double theta = std::atan2(rho, d.z());
  double phi = std::atan2(d.y(), d.x());
  if (phi < 0.0) phi += 2.0 * kPi;
  if (phi >= 2.0 * kPi) phi = 0.0;  // -tiny + 2π rounds to 2π
  return {theta, phi};
}

}  // namespace shellsound::acoustics
