#pragma once
// Spherical Hankel functions of the first kind and spherical harmonics (formulas.md §1.1, §1.4).
// Time convention e^{-iωt}: h_n = h_n^{(1)} = j_n + i y_n is the outgoing radial function.
#include <Eigen/Core>
#include <complex>
#include <utility>
#include <vector>

namespace shellsound::acoustics {

// h_n^{(1)}(x) for x > 0, n >= 0 (upward recurrence from the closed-form h_0, h_1; stable, §1.1).
std::complex<double> spherical_hankel1(int n, double x);

// d/dx h_n^{(1)}(x): h_0' = -h_1, h_n' = h_{n-1} - (n+1)/x h_n (§1.1).
std::complex<double> spherical_hankel1_derivative(int n, double x);

// h_0(x) .. h_nmax(x): h_{n+1} = (2n+1)/x h_n - h_{n-1}, from h_0 = -i e^{ix}/x and
// h_1 = -e^{ix}(x+i)/x^2. Follows the dominant y_n for n > x, so it is accurate relative to |h_n|
// (not to j_n = Re h_n, which is tiny there). Throws std::invalid_argument for x <= 0 or nmax < 0.
std::vector<std::complex<double>> spherical_hankel1_upto(int nmax, double x);

// Orthonormal real spherical harmonic, ∫ Y² dΩ = 1, for n >= 0, |m| <= n:
//   m = 0:  N_n0 P_n(cos θ)
//   m > 0:  sqrt(2) N_nm P_n^m(cos θ) cos(m φ)
//   m < 0:  sqrt(2) N_n|m| P_n^|m|(cos θ) sin(|m| φ),    N_nm = sqrt((2n+1)/(4π) (n-m)!/(n+m)!).
// Sign: P_n^m WITHOUT the Condon–Shortley phase (as libstdc++'s std::assoc_legendre), so that
// Y_1^1 ∝ +x, Y_1^{-1} ∝ +y, Y_1^0 ∝ +z. Computed by the normalized three-term recurrence (no
// factorials, stable for all n used here). Throws std::invalid_argument for |m| > n or n < 0.
double real_spherical_harmonic(int n, int m, double theta, double phi);

// Orthonormal complex spherical harmonic in the physics convention WITH the Condon–Shortley phase
// (as Jackson, Wikipedia, scipy's sph_harm): Y_n^m = (-1)^m N_nm P_n^m(cos θ) e^{imφ} for m >= 0,
// Y_n^{-m} = (-1)^m conj(Y_n^m).
std::complex<double> complex_spherical_harmonic(int n, int m, double theta, double phi);

// Polar angle θ ∈ [0, π] (from +z) and azimuth φ ∈ [0, 2π) (from +x towards +y) of a nonzero
// vector; the zero vector gives (0, 0).
std::pair<double, double> direction_angles(const Eigen::Vector3d& d);

}  // namespace shellsound::acoustics
