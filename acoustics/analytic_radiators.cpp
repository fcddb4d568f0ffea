#include "acoustics/analytic_radiators.h"

#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "acoustics/spherical_functions.h"

namespace shellsound::acoustics {

namespace {

const std::complex<double> kI(0.0, 1.0);

void check(const SphereRadiator& s, const Medium& medium, double omega) {
  if (!(s.radius > 0.0) || !(omega > 0.0) || !(medium.sound_speed > 0.0) || !(medium.air_density > 0.0))
    throw std::invalid_argument("analytic sphere: radius, omega, sound speed and density must be positive");
  if (s.n < 0 || std::abs(s.m) > s.n)
    throw std::invalid_argument("analytic sphere: need n >= 0 and |m| <= n, got n = " + std::to_string(s.n) +
                                ", m = " + std::to_string(s.m));
}

// R_l(x) = h_l(x)/h_{l-1}(x) for l = 1..nmax: R_1 = 1/x - i (h_1 = h_0 (1/x - i)), and
// R_{l+1} = (2l+1)/x - 1/R_l, the three-term recurrence divided by h_l (docs/theory.md §1.1,
// stable forward). Entry 0 is unused.
std::vector<std::complex<double>> hankel_ratios(int nmax, double x) {
  std::vector<std::complex<double>> r(size_t(nmax) + 1, 0.0);
  if (nmax >= 1) r[1] = 1.0 / x - kI;
  for (int l = 1; l < nmax; ++l) r[size_t(l) + 1] = (2.0 * l + 1.0) / x - 1.0 / r[size_t(l)];
  return r;
}

// h_n'(x)/h_n(x) = n/x - R_{n+1}(x) (from h_n' = (n/x) h_n - h_{n+1}).
std::complex<double> log_derivative(int n, double x) { return double(n) / x - hankel_ratios(n + 1, x)[size_t(n) + 1]; }

// h_n(kr)/h_n'(ka) = [h_0(kr)/h_0(ka)] Π_{l=1}^n [R_l(kr)/R_l(ka)] / [h_n'(ka)/h_n(ka)],
// with h_0(kr)/h_0(ka) = (a/r) e^{ik(r-a)}: every factor is of moderate size.
std::complex<double> hankel_over_derivative(int n, double kr, double ka) {
  std::complex<double> ratio = (ka / kr) * std::exp(kI * (kr - ka));
  const auto rr = hankel_ratios(n, kr), ra = hankel_ratios(n, ka);
  for (int l = 1; l <= n; ++l) ratio *= rr[size_t(l)] / ra[size_t(l)];
  return ratio / log_derivative(n, ka);
}

// 1/h_n'(x) = [1/h_0(x)] Π_{l=1}^n [1/R_l(x)] / [h_n'(x)/h_n(x)], 1/h_0(x) = i x e^{-ix}.
std::complex<double> inverse_hankel_derivative(int n, double x) {
  std::complex<double> inv = kI * x * std::exp(-kI * x);
  const auto r = hankel_ratios(n, x);
  for (int l = 1; l <= n; ++l) inv /= r[size_t(l)];
  return inv / log_derivative(n, x);
}

// a_{n,m} = (n+m)! / (m! (n-m)! 2^m), the coefficients of h_n = h_0 Σ_m (-i)^n i^m a_{n,m} x^{-m}.
double series_coefficient(int n, int m) {
  double a = 1.0;
  for (int l = 1; l <= m; ++l) a *= double(n + l) * double(n - l + 1) / (2.0 * l);
  return a;
}

}  // namespace

std::complex<double> exact_pressure(const SphereRadiator& s, const Medium& medium, double omega,
                                    const Eigen::Vector3d& x) {
  check(s, medium, omega);
  const Eigen::Vector3d d = x - s.center;
  const double r = d.norm();
  if (!(r > 0.0)) throw std::invalid_argument("exact_pressure: the point is the sphere's centre");
  const double k = omega / medium.sound_speed;
  const auto [theta, phi] = direction_angles(d);
  const double y = real_spherical_harmonic(s.n, s.m, theta, phi);
  return medium.air_density * omega * omega * s.displacement * y / k *
         hankel_over_derivative(s.n, k * r, k * s.radius);
}

double normal_displacement(const SphereRadiator& s, const Eigen::Vector3d& point_on_sphere) {
  const auto [theta, phi] = direction_angles(point_on_sphere - s.center);
  return s.displacement * real_spherical_harmonic(s.n, s.m, theta, phi);
}

std::complex<double> exact_psi(const SphereRadiator& s, const Medium& medium, double omega, int j, double theta,
                               double phi) {
  check(s, medium, omega);
  if (j < 1) throw std::invalid_argument("exact_psi: the terms are numbered j = 1, 2, ...");
  if (j > s.n + 1) return 0.0;
  const double k = omega / medium.sound_speed;
  const std::complex<double> A =
      medium.air_density * omega * omega * s.displacement / k * inverse_hankel_derivative(s.n, k * s.radius);
  // (-i)^n i^{j-1} = i^{j-1-n}
  const std::complex<double> phase = std::pow(kI, ((j - 1 - s.n) % 4 + 4) % 4);
  return A * phase * series_coefficient(s.n, j - 1) * real_spherical_harmonic(s.n, s.m, theta, phi);
}

double exact_radiated_power(const SphereRadiator& s, const Medium& medium, double omega) {
  check(s, medium, omega);
  const double c = medium.sound_speed, k = omega / c;
  const double inv_abs_h = std::abs(inverse_hankel_derivative(s.n, k * s.radius));
  return 0.5 * medium.air_density * c * c * c * s.displacement * s.displacement * inv_abs_h * inv_abs_h;
}

double exact_radiation_damping(const SphereRadiator& s, const Medium& medium, double omega) {
  return 2.0 * exact_radiated_power(s, medium, omega) / (omega * omega);
}

}  // namespace shellsound::acoustics
