#pragma once
// Exact exterior fields of spheres vibrating in one spherical harmonic (docs/theory.md §1.2–1.4,
// §2.3): ground truth for the transfer solver, the FFAT fit and the maps. Time convention e^{-iωt}.
#include <Eigen/Core>
#include <complex>

namespace shellsound::acoustics {

struct Medium {
  double sound_speed = 343.0;  // c (m/s)
  double air_density = 1.225;  // ρ (kg/m³)
};

// A sphere of radius a about `center` whose surface has the normal displacement (outward)
//   u_n(θ,φ) = U · Y_n^m(θ,φ),   Y_n^m the orthonormal real harmonic (spherical_functions.h),
// so n = 0 is the pulsating sphere (u_n = U/sqrt(4π)) and n = 1, m = 0 the sphere oscillating
// along z (u_n = U sqrt(3/(4π)) cos θ).
struct SphereRadiator {
  int n = 0;
  int m = 0;
  double radius = 0.1;                                    // a (m)
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  double displacement = 1e-6;                             // U (m)
};

// p(x) = ρω²U Y_n^m(θ,φ) h_n(kr) / (k h_n'(ka)), k = ω/c, r = |x - center|: the outgoing
// solution with the Neumann data ∂p/∂r = ρω² u_n at r = a (docs/theory.md §0, §1.4 with V = -iωU).
// The ratio h_n(kr)/h_n'(ka) is formed from the ratios R_l = h_l/h_{l-1} (§1.1), so it neither
// overflows nor underflows for small ka and large n. Valid for r > 0 (the field is analytic
// there; physically it is the field outside the sphere, r >= a).
std::complex<double> exact_pressure(const SphereRadiator& s, const Medium& medium, double omega,
                                    const Eigen::Vector3d& x);

// u_n = U · Y_n^m in the direction of point_on_sphere - center.
double normal_displacement(const SphereRadiator& s, const Eigen::Vector3d& point_on_sphere);

// Exact FFAT coefficient Ψ_j(θ,φ), j = 1, 2, ... (docs/theory.md §2.3), about the sphere's centre:
//   Ψ_j = A (-i)^n i^{j-1} (n+j-1)! / ((j-1)! (n-j+1)! 2^{j-1}) Y_n^m(θ,φ),   j = 1..n+1,
//   Ψ_j = 0 for j > n+1,   A = ρω²U / (k h_n'(ka)),
// so that p = h_0(kR) Σ_{j=1}^{n+1} Ψ_j (kR)^{1-j} exactly.
std::complex<double> exact_psi(const SphereRadiator& s, const Medium& medium, double omega, int j, double theta,
                               double phi);

// Time-averaged radiated power W = ½ Re ∮ p conj(v_n) dS with v_n = -iω u_n. With ∮ Y² dS = a²:
//   W = ½ a² ρ c ω² |U|² Re[i h_n(ka)/h_n'(ka)] = ½ ρ c³ |U|² / |h_n'(ka)|²,
// the second form by the Wronskian j_n y_n' - j_n' y_n = 1/x² (no cancellation at small ka).
// Pulsating sphere: equals docs/theory.md §1.2's 2πa²ρc|v0|²(ka)²/(1+(ka)²) with v0 = ωU/sqrt(4π).
double exact_radiated_power(const SphereRadiator& s, const Medium& medium, double omega);

// d_rad = 2 W / ω² (1/s) (`/modes/radiation_damping`, docs/file-formats.md#ffath5-ffat-maps): for a
// mode with unit modal amplitude whose surface motion is this sphere's, W = ½ d_rad ω² is the power
// it radiates.
double exact_radiation_damping(const SphereRadiator& s, const Medium& medium, double omega);

}  // namespace shellsound::acoustics
