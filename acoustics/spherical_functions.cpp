#include "acoustics/spherical_functions.h"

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
double normalized_legendre(int n, int m, double x) {
  const double s = std::sqrt(std::max(0.0, (1.0 - x) * (1.0 + x)));
  double pmm = 1.0 / std::sqrt(4.0 * kPi);
  for (int l = 1; l <= m; ++l) pmm *= std::sqrt((2.0 * l + 1.0) / (2.0 * l)) * s;
  if (n == m) return pmm;
  double p_prev = pmm;                                   // P̄_{l-2}^m
  double p = std::sqrt(2.0 * m + 3.0) * x * pmm;         // P̄_{l-1}^m, l-1 = m+1
  for (int l = m + 2; l <= n; ++l) {
    const double ll = double(l), mm = double(m);
    const double a = std::sqrt((4.0 * ll * ll - 1.0) / (ll * ll - mm * mm));
    const double b = std::sqrt(((ll - 1.0) * (ll - 1.0) - mm * mm) / (4.0 * (ll - 1.0) * (ll - 1.0) - 1.0));
    const double next = a * (x * p - b * p_prev);
    p_prev = p;
    p = next;
  }
  return p;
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
