#pragma once
// Spherical Hankel functions of the first kind and spherical harmonics (docs/theory.md §1.1, §1.4).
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

// P̄_n^m(x) = N_nm P_n^m(x) for 0 ≤ m ≤ n ≤ n_max (as real_spherical_harmonic, without the
// Condon–Shortley phase), at index n(n+1)/2 + m: one pass of the same recurrences, O(n_max²)
// (real_spherical_harmonic is O(n) each), equal to it to the last bit.
std::vector<double> normalized_legendre_table(int n_max, double x);

// Every real_spherical_harmonic(n, m, θ, φ) with n ≤ n_max, at index n² + n + m (n = 0.., m = −n..n),
// from normalized_legendre_table and one cos/sin per order: equal to it to the last bit.
std::vector<double> real_spherical_harmonics_upto(int n_max, double theta, double phi);

// f_i(θ_d, φ_d) = Σ_q B(q, i) Y_q(θ_d, φ_d) over the real harmonics of degree ≤ n_max (q in
// real_spherical_harmonics_upto's order), e.g. an outgoing wave's B(nm, i) = c_nm h_n(kR_i):
// [B.cols(), D] at the directions (θ_d, φ_d). B has (n_max + 1)² rows.
Eigen::MatrixXcd harmonic_sum_at(const Eigen::MatrixXcd& B, int n_max, const std::vector<double>& theta,
                                 const std::vector<double>& phi);
// The same on the tensor grid θ_t × φ_f, [B.cols(), nθ nφ] with columns θ-major (t nφ + f), by
// separation of variables: O(n_max) per direction instead of O(n_max²).
Eigen::MatrixXcd harmonic_sum_on_grid(const Eigen::MatrixXcd& B, int n_max, const std::vector<double>& theta,
                                      const std::vector<double>& phi);

// Orthonormal complex spherical harmonic in the physics convention WITH the Condon–Shortley phase
// (as Jackson, Wikipedia, scipy's sph_harm): Y_n^m = (-1)^m N_nm P_n^m(cos θ) e^{imφ} for m >= 0,
// Y_n^{-m} = (-1)^m conj(Y_n^m).
std::complex<double> complex_spherical_harmonic(int n, int m, double theta, double phi);

// Polar angle θ ∈ [0, π] (from +z) and azimuth φ ∈ [0, 2π) (from +x towards +y) of a nonzero
// vector; the zero vector gives (0, 0).
std::pair<double, double> direction_angles(const Eigen::Vector3d& d);

}  // namespace shellsound::acoustics
