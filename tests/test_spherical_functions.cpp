// Spherical Hankel functions and harmonics, and the exact fields of vibrating spheres
// (docs/theory.md §1.1–1.4, §2.3) that the acoustic transfer is validated against.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <vector>

#include "acoustics/analytic_radiators.h"
#include "acoustics/spherical_functions.h"

using namespace shellsound::acoustics;
using cd = std::complex<double>;

namespace {

constexpr double kPi = 3.14159265358979323846264338327950288;
const cd I(0.0, 1.0);

// Gauss–Legendre nodes and weights on [-1, 1] (Newton on P_n from a Chebyshev start).
void gauss_legendre(int n, std::vector<double>& x, std::vector<double>& w) {
  x.resize(size_t(n));
  w.resize(size_t(n));
  for (int i = 0; i < n; ++i) {
    double z = std::cos(kPi * (i + 0.75) / (n + 0.5));
    for (int it = 0; it < 100; ++it) {
      const double p = std::legendre(n, z), pm = std::legendre(n - 1, z);
      const double dp = n * (z * p - pm) / (z * z - 1.0);
      const double dz = p / dp;
      z -= dz;
      if (std::fabs(dz) < 1e-16) break;
    }
    const double p = std::legendre(n, z), pm = std::legendre(n - 1, z);
    const double dp = n * (z * p - pm) / (z * z - 1.0);
    x[size_t(i)] = z;
    w[size_t(i)] = 2.0 / ((1.0 - z * z) * dp * dp);
  }
}

double rel(cd a, cd b) { return std::abs(a - b) / std::abs(b); }

Eigen::Vector3d direction(double theta, double phi) {
  return {std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)};
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Hankel functions
// ---------------------------------------------------------------------------------------------

TEST(SphericalHankel, ClosedFormsOfOrdersZeroToTwo) {
  for (double x : {0.05, 0.3, 1.0, 2.7, 11.0, 40.0}) {
    const cd e = std::exp(I * x);
    EXPECT_LT(rel(spherical_hankel1(0, x), -I * e / x), 1e-14) << x;
    EXPECT_LT(rel(spherical_hankel1(1, x), -e * (x + I) / (x * x)), 1e-14) << x;
    EXPECT_LT(rel(spherical_hankel1(2, x), I * e * (x * x + 3.0 * I * x - 3.0) / (x * x * x)), 1e-13) << x;
    EXPECT_LT(rel(spherical_hankel1_derivative(0, x), e * (x + I) / (x * x)), 1e-14) << x;
    EXPECT_LT(rel(spherical_hankel1_derivative(1, x), e * (2.0 * x + I * (2.0 - x * x)) / (x * x * x)), 1e-13) << x;
  }
}

TEST(SphericalHankel, RecurrenceMatchesStdBesselAndNeumann) {
  for (double x : {0.1, 1.0, 5.0, 20.0}) {
    const auto h = spherical_hankel1_upto(10, x);
    ASSERT_EQ(h.size(), 11u);
    for (int n = 0; n <= 10; ++n) {
      const cd want(std::sph_bessel(unsigned(n), x), std::sph_neumann(unsigned(n), x));
      // Relative to |h_n|: for n > x the real part j_n is far below y_n (docs/theory.md §1.1).
      EXPECT_LT(rel(h[size_t(n)], want), 1e-13) << "n=" << n << " x=" << x;
      EXPECT_EQ(h[size_t(n)], spherical_hankel1(n, x));
      // Derivative against the other recurrence form h_n' = (n/x) h_n - h_{n+1}.
      const cd dh = double(n) / x * h[size_t(n)] - spherical_hankel1(n + 1, x);
      EXPECT_LT(rel(spherical_hankel1_derivative(n, x), dh), 1e-13) << "n=" << n << " x=" << x;
    }
    // The finite series of §1.1: h_n = h_0 Σ_m (-i)^n i^m a_{n,m} x^{-m}.
    for (int n = 0; n <= 6; ++n) {
      cd sum = 0.0;
      for (int m = 0; m <= n; ++m) {
        double a = std::tgamma(n + m + 1.0) / (std::tgamma(m + 1.0) * std::tgamma(n - m + 1.0) * std::pow(2.0, m));
        sum += std::pow(-I, n) * std::pow(I, m) * a * std::pow(x, -m);
      }
      EXPECT_LT(rel(h[size_t(n)], h[0] * sum), 1e-12) << "n=" << n << " x=" << x;
    }
  }
  EXPECT_THROW(spherical_hankel1(0, 0.0), std::invalid_argument);
  EXPECT_THROW(spherical_hankel1(0, -1.0), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------
// Spherical harmonics
// ---------------------------------------------------------------------------------------------

TEST(SphericalHarmonics, LowOrdersHaveTheDocumentedSigns) {
  const double c1 = std::sqrt(3.0 / (4.0 * kPi));
  for (double theta : {0.0, 0.4, 1.3, 2.9, kPi})
    for (double phi : {0.0, 0.7, 3.5}) {
      const Eigen::Vector3d d = direction(theta, phi);
      EXPECT_NEAR(real_spherical_harmonic(0, 0, theta, phi), 1.0 / std::sqrt(4.0 * kPi), 1e-15);
      EXPECT_NEAR(real_spherical_harmonic(1, 0, theta, phi), c1 * d.z(), 1e-15);
      EXPECT_NEAR(real_spherical_harmonic(1, 1, theta, phi), c1 * d.x(), 1e-15);
      EXPECT_NEAR(real_spherical_harmonic(1, -1, theta, phi), c1 * d.y(), 1e-15);
      EXPECT_NEAR(real_spherical_harmonic(2, 0, theta, phi),
                  std::sqrt(5.0 / (16.0 * kPi)) * (3.0 * d.z() * d.z() - 1.0), 1e-14);
      EXPECT_NEAR(real_spherical_harmonic(2, -2, theta, phi), std::sqrt(15.0 / (4.0 * kPi)) * d.x() * d.y(), 1e-14);
      // Complex, Condon–Shortley: Y_1^1 = -sqrt(3/8π) sinθ e^{iφ}.
      const cd y11 = complex_spherical_harmonic(1, 1, theta, phi);
      EXPECT_LT(std::abs(y11 + std::sqrt(3.0 / (8.0 * kPi)) * std::sin(theta) * std::exp(I * phi)), 1e-15);
      EXPECT_LT(std::abs(complex_spherical_harmonic(1, -1, theta, phi) + std::conj(y11)), 1e-15);
    }
}

TEST(SphericalHarmonics, RecurrenceMatchesStdAssocLegendre) {
  // libstdc++'s assoc_legendre has no Condon–Shortley phase, like real_spherical_harmonic.
  for (int n = 0; n <= 10; ++n)
    for (int m = 0; m <= n; ++m)
      for (double theta : {0.1, 0.9, 1.7, 2.8}) {
        const double norm = std::sqrt((2.0 * n + 1.0) / (4.0 * kPi) * std::tgamma(n - m + 1.0) / std::tgamma(n + m + 1.0));
        const double want = (m ? std::sqrt(2.0) : 1.0) * norm * std::assoc_legendre(unsigned(n), unsigned(m), std::cos(theta));
        EXPECT_NEAR(real_spherical_harmonic(n, m, theta, 0.0), want, 1e-13 * std::max(1.0, std::fabs(want)))
            << n << " " << m << " " << theta;
      }
}

// The one-pass tables must be the per-harmonic function, bit for bit, up to the degrees the
// outgoing expansion uses (48), at the poles too.
TEST(SphericalHarmonics, OnePassTablesEqualThePerHarmonicFunctionExactly) {
  const int n_max = 48;
  for (double theta : {0.0, 1e-9, 0.3, 1.2, kPi / 2, 2.9, kPi})
    for (double phi : {0.0, 0.7, 3.1, 5.9}) {
      const std::vector<double> y = real_spherical_harmonics_upto(n_max, theta, phi);
      const std::vector<double> p = normalized_legendre_table(n_max, std::cos(theta));
      ASSERT_EQ(y.size(), size_t((n_max + 1) * (n_max + 1)));
      for (int n = 0, q = 0; n <= n_max; ++n)
        for (int m = -n; m <= n; ++m, ++q) {
          EXPECT_EQ(y[size_t(q)], real_spherical_harmonic(n, m, theta, phi)) << n << " " << m << " " << theta << " " << phi;
          if (m == 0) {
            EXPECT_EQ(p[size_t(n * (n + 1) / 2)], y[size_t(q)]) << n << " " << theta;
          }
        }
    }
  EXPECT_THROW(normalized_legendre_table(-1, 0.5), std::invalid_argument);
}

TEST(SphericalHarmonics, OrthonormalByQuadrature) {
  // Gauss–Legendre in cos θ (12 nodes: exact to degree 23) times the trapezoid rule in φ (20
  // nodes: exact for |m ± m'| < 20); products of harmonics with n <= 4 are integrated exactly.
  std::vector<double> x, w;
  gauss_legendre(12, x, w);
  const int nphi = 20;
  struct NM { int n, m; };
  std::vector<NM> all;
  for (int n = 0; n <= 4; ++n)
    for (int m = -n; m <= n; ++m) all.push_back({n, m});
  double worst_real = 0.0, worst_complex = 0.0;
  for (const NM& a : all)
    for (const NM& b : all) {
      double sr = 0.0;
      cd sc = 0.0;
      for (size_t i = 0; i < x.size(); ++i)
        for (int l = 0; l < nphi; ++l) {
          const double theta = std::acos(x[i]), phi = 2.0 * kPi * l / nphi, dw = w[i] * 2.0 * kPi / nphi;
          sr += dw * real_spherical_harmonic(a.n, a.m, theta, phi) * real_spherical_harmonic(b.n, b.m, theta, phi);
          sc += dw * complex_spherical_harmonic(a.n, a.m, theta, phi) *
                std::conj(complex_spherical_harmonic(b.n, b.m, theta, phi));
        }
      const double want = (a.n == b.n && a.m == b.m) ? 1.0 : 0.0;
      worst_real = std::max(worst_real, std::fabs(sr - want));
      worst_complex = std::max(worst_complex, std::abs(sc - want));
    }
  EXPECT_LT(worst_real, 1e-13);
  EXPECT_LT(worst_complex, 1e-13);
  EXPECT_THROW(real_spherical_harmonic(2, 3, 0.1, 0.1), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------
// Exact radiators
// ---------------------------------------------------------------------------------------------

TEST(AnalyticSphere, PressureMeetsTheNeumannCondition) {
  // ∂p/∂r = ρω² u_n at r = a, by a central difference along the radius through the surface
  // point (the field is analytic for r > 0, so the stencil may reach inside the sphere).
  const Medium air;
  for (int n = 0; n <= 6; ++n)
    for (int m : {-n, 0, n}) {
      SphereRadiator s;
      s.n = n, s.m = m, s.radius = 0.12, s.center = {0.3, -0.1, 0.05}, s.displacement = 2e-6;
      for (double ka : {0.3, 2.0, 7.0}) {
        const double omega = ka / s.radius * air.sound_speed;
        for (auto [theta, phi] : {std::pair{0.7, 0.4}, std::pair{1.9, 4.0}}) {
          const Eigen::Vector3d d = direction(theta, phi), xs = s.center + s.radius * d;
          const double h = 1e-5 * s.radius;
          const cd dpdr = (exact_pressure(s, air, omega, xs + h * d) - exact_pressure(s, air, omega, xs - h * d)) / (2 * h);
          const double un = normal_displacement(s, xs);
          EXPECT_NEAR(un, s.displacement * real_spherical_harmonic(n, m, theta, phi), 1e-20);
          const cd want = air.air_density * omega * omega * un;
          EXPECT_LT(std::abs(dpdr - want), 1e-7 * std::abs(want) + 1e-12) << n << " " << m << " ka=" << ka;
        }
      }
    }
}

TEST(AnalyticSphere, PressureSolvesHelmholtzAndIsOutgoing) {
  const Medium air;
  SphereRadiator s;
  s.n = 3, s.m = -2, s.radius = 0.1, s.center = {0.02, 0.0, -0.04};
  const double omega = 2 * kPi * 1500.0, k = omega / air.sound_speed;
  const Eigen::Vector3d x = s.center + Eigen::Vector3d(0.21, -0.13, 0.17);
  const double h = 2e-4;
  cd lap = -6.0 * exact_pressure(s, air, omega, x);
  for (int a = 0; a < 3; ++a) {
    Eigen::Vector3d e = Eigen::Vector3d::Zero();
    e(a) = h;
    lap += exact_pressure(s, air, omega, x + e) + exact_pressure(s, air, omega, x - e);
  }
  lap /= h * h;
  const cd p = exact_pressure(s, air, omega, x);
  EXPECT_LT(std::abs(lap + k * k * p), 1e-5 * k * k * std::abs(p));
  // Sommerfeld: far out, p(2R)/p(R) -> (1/2) e^{ikR} along a ray.
  const Eigen::Vector3d d = (x - s.center).normalized();
  const double R = 2000.0;
  const cd ratio = exact_pressure(s, air, omega, s.center + 2 * R * d) / exact_pressure(s, air, omega, s.center + R * d);
  EXPECT_LT(std::abs(ratio - 0.5 * std::exp(I * k * R)), 1e-3);
}

TEST(AnalyticSphere, PulsatingSphereMatchesClosedForms) {
  // docs/theory.md §1.2 with the velocity v0 = -iωU/sqrt(4π) (v = -iωu, Y_0^0 = 1/sqrt(4π)):
  // p = ρ c v0 (a/r) ka/(ka+i) e^{ik(r-a)}.
  const Medium air;
  SphereRadiator s;
  s.radius = 0.1, s.displacement = 3e-6;
  for (double ka : {0.1, 1.0, 3.0}) {
    const double omega = ka / s.radius * air.sound_speed;
    const cd v0 = -I * omega * s.displacement / std::sqrt(4 * kPi);
    const double rc = air.air_density * air.sound_speed;
    for (double r : {0.1, 0.25, 1.7}) {
      const cd want = rc * v0 * (s.radius / r) * ka / (ka + I) * std::exp(I * ka / s.radius * (r - s.radius));
      EXPECT_LT(rel(exact_pressure(s, air, omega, {0.0, r, 0.0}), want), 1e-13);
    }
    const double W = 2 * kPi * s.radius * s.radius * rc * std::norm(v0) * ka * ka / (1 + ka * ka);
    EXPECT_NEAR(exact_radiated_power(s, air, omega), W, 1e-12 * W);
    EXPECT_NEAR(exact_radiation_damping(s, air, omega), 2 * W / (omega * omega), 1e-12 * 2 * W / (omega * omega));
  }
  // Impedance reference values of §1.2: Z0/ρc = 0.5 - 0.5i at ka = 1.
  const double omega = 1.0 / s.radius * air.sound_speed;
  const cd v0 = -I * omega * s.displacement / std::sqrt(4 * kPi);
  const cd z = exact_pressure(s, air, omega, {s.radius, 0, 0}) / (v0 * air.air_density * air.sound_speed);
  EXPECT_LT(std::abs(z - cd(0.5, -0.5)), 1e-14);
  // §2.3's example: a = 0.1 m, f = 2 kHz, v0 = 1 m/s gives |Ψ_1| = 1485.054 Pa.
  const double w2k = 2 * kPi * 2000.0;
  s.displacement = std::sqrt(4 * kPi) / w2k;  // v0 = 1 m/s
  EXPECT_NEAR(std::abs(exact_psi(s, air, w2k, 1, 0.3, 0.2)), 1485.054, 1e-3);
}

TEST(AnalyticSphere, OscillatingSphereMatchesClosedForms) {
  // docs/theory.md §1.3: velocity U_v along z, v_n = U_v cos θ; our n = 1, m = 0 has
  // u_n = U sqrt(3/4π) cos θ, so U_v = -iωU sqrt(3/4π).
  const Medium air;
  SphereRadiator s;
  s.n = 1, s.m = 0, s.radius = 0.07, s.displacement = 1e-6;
  const double rc = air.air_density * air.sound_speed;
  for (auto [ka, z_re] : {std::pair{1.0, 0.2}, std::pair{3.0, 0.95294}}) {
    const double omega = ka / s.radius * air.sound_speed, k = ka / s.radius;
    const cd uv = -I * omega * s.displacement * std::sqrt(3 / (4 * kPi));
    const cd z1 = rc * ka * (1.0 - I * ka) / (2 * ka + I * (2 - ka * ka));
    EXPECT_NEAR(z1.real() / rc, z_re, 1e-5);
    for (double r : {0.07, 0.2, 3.0})
      for (double theta : {0.2, 1.1, 2.5}) {
        const cd want = rc * uv * std::cos(theta) * ka * std::pow(s.radius / r, 2) * (1.0 - I * k * r) *
                        std::exp(I * k * (r - s.radius)) / (2 * ka + I * (2 - ka * ka));
        EXPECT_LT(rel(exact_pressure(s, air, omega, r * direction(theta, 0.9)), want), 1e-12);
      }
    // W = ½ Re(z1) U_v² ∮ cos²θ dS = ½ Re(z1) U_v² 4πa²/3.
    const double W = 0.5 * z1.real() * std::norm(uv) * 4 * kPi * s.radius * s.radius / 3;
    EXPECT_NEAR(exact_radiated_power(s, air, omega), W, 1e-12 * W);
  }
}

TEST(AnalyticSphere, PowerEqualsSurfaceIntegralOfIntensity) {
  // W = ½ Re ∮ p conj(-iω u_n) dS by quadrature of the exact surface field: checks the
  // Wronskian form of exact_radiated_power independently, for a non-axisymmetric mode.
  const Medium air;
  std::vector<double> x, w;
  gauss_legendre(16, x, w);
  for (auto [n, m] : {std::pair{2, 1}, std::pair{4, -3}}) {
    SphereRadiator s;
    s.n = n, s.m = m, s.radius = 0.05, s.center = {0.01, 0.02, 0.03};
    for (double ka : {0.5, 4.0}) {
      const double omega = ka / s.radius * air.sound_speed;
      double W = 0.0;
      const int nphi = 24;
      for (size_t i = 0; i < x.size(); ++i)
        for (int l = 0; l < nphi; ++l) {
          const Eigen::Vector3d xs = s.center + s.radius * direction(std::acos(x[i]), 2 * kPi * l / nphi);
          const cd p = exact_pressure(s, air, omega, xs), v = -I * omega * normal_displacement(s, xs);
          W += 0.5 * (p * std::conj(v)).real() * w[i] * 2 * kPi / nphi * s.radius * s.radius;
        }
      // The quadrature takes Re of a nearly imaginary p conj(v) (reactance ≫ resistance at small
      // ka, high n: ratio ~1e-7 for n = 4, ka = 0.5), so it, not the Wronskian form, limits this.
      EXPECT_NEAR(exact_radiated_power(s, air, omega), W, 1e-8 * W) << n << " " << m << " ka=" << ka;
    }
  }
}

TEST(AnalyticSphere, StableForSmallAndLargeKaAndHighOrder) {
  const Medium air;
  for (int n = 0; n <= 10; ++n)
    for (double ka : {0.01, 0.1, 1.0, 20.0}) {
      SphereRadiator s;
      s.n = n, s.m = n / 2, s.radius = 0.1;
      const double omega = ka / s.radius * air.sound_speed, k = ka / s.radius;
      const Eigen::Vector3d x = 0.37 * direction(0.8, 0.3);
      const cd p = exact_pressure(s, air, omega, x);
      ASSERT_TRUE(std::isfinite(p.real()) && std::isfinite(p.imag())) << n << " " << ka;
      // Against the direct quotient of Hankel functions (no overflow for these arguments).
      const cd direct = air.air_density * omega * omega * s.displacement * real_spherical_harmonic(n, s.m, 0.8, 0.3) *
                        spherical_hankel1(n, k * 0.37) / (k * spherical_hankel1_derivative(n, ka));
      EXPECT_LT(rel(p, direct), 1e-12) << n << " " << ka;
      const double W = exact_radiated_power(s, air, omega);
      ASSERT_TRUE(std::isfinite(W) && W > 0.0) << n << " " << ka;
      // Against ½ a² ρ c ω² U² Re[i h_n/h_n'], accurate where the reactance does not dominate.
      if (ka >= 1.0) {
        const cd ratio = I * spherical_hankel1(n, ka) / spherical_hankel1_derivative(n, ka);
        const double W2 = 0.5 * s.radius * s.radius * air.air_density * air.sound_speed * omega * omega *
                          s.displacement * s.displacement * ratio.real();
        EXPECT_NEAR(W, W2, 1e-8 * W) << n << " " << ka;
      }
    }
  // Radiation efficiency falls as (ka)^{2n+2} at small ka: order 10 at ka = 0.01 is tiny but not 0.
  SphereRadiator s;
  s.n = 10, s.radius = 0.1;
  const double W = exact_radiated_power(s, air, 0.01 / s.radius * air.sound_speed);
  EXPECT_GT(W, 0.0);
  EXPECT_LT(W, 1e-40);
}

TEST(AnalyticSphere, ExactPsiReproducesPressure) {
  // p = h_0(kR) Σ_{j=1}^{n+1} Ψ_j (kR)^{1-j} exactly (docs/theory.md §2.3), and Ψ_j = 0 beyond.
  const Medium air;
  for (int n = 0; n <= 6; ++n) {
    SphereRadiator s;
    s.n = n, s.m = -n / 2, s.radius = 0.09, s.center = {0.1, 0.2, -0.3};
    const double omega = 2 * kPi * 900.0, k = omega / air.sound_speed;
    for (double R : {0.09, 0.2, 0.5, 3.0})
      for (auto [theta, phi] : {std::pair{0.3, 5.0}, std::pair{2.2, 1.2}}) {
        cd sum = 0.0;
        for (int j = 1; j <= n + 1; ++j) sum += exact_psi(s, air, omega, j, theta, phi) * std::pow(k * R, 1.0 - j);
        const cd p = exact_pressure(s, air, omega, s.center + R * direction(theta, phi));
        EXPECT_LT(rel(spherical_hankel1(0, k * R) * sum, p), 1e-12) << n << " R=" << R;
      }
    EXPECT_EQ(exact_psi(s, air, omega, n + 2, 0.3, 0.1), cd(0.0));
  }
  // The oscillating sphere's Ψ_2 = i Ψ_1 (§2.3).
  SphereRadiator s;
  s.n = 1;
  const double omega = 2 * kPi * 700.0;
  EXPECT_LT(std::abs(exact_psi(s, air, omega, 2, 0.4, 0) / exact_psi(s, air, omega, 1, 0.4, 0) - I), 1e-14);
}
