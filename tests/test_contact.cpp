// The impactor contact model (synthesis/contact.h): Hertz against the textbook duration, the
// series model's limits (rigid half-space: elastic Hertz; thin shell: the plate stops the ball),
// its force spectrum against a direct time integration, and J(v) inverted consistently.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdio>

#include "common/error.h"
#include "modal/material.h"
#include "synthesis/contact.h"

using namespace shellsound;

namespace {
double ball_mass(double radius, const Material& m) { return m.density * 4.0 / 3.0 * M_PI * radius * radius * radius; }

// Integrates m x'' = -k s, Z y' = k s (s = x - y) with RK4 and returns the force spectrum
// |∫ F e^{-iωt} dt| / ∫ F dt at ω, and the impulse.
std::pair<double, double> integrate_series_contact(const ContactModel& c, double mass, double omega) {
  const double k = mass * c.omega0 * c.omega0, Z = c.plate_impedance > 0 ? c.plate_impedance : 1e300;
  double s = 0, v = c.speed, t = 0;  // compression and ball velocity (towards the surface)
  const double dt = 1e-3 / c.omega0;
  std::complex<double> F_hat = 0;
  double J = 0;
  auto deriv = [&](double s_, double v_, double& ds, double& dv) {
    const double F = k * std::max(s_, 0.0);
    dv = -F / mass;
    ds = v_ - F / Z;  // x' - y'
  };
  for (int step = 0; step < 50000000; ++step) {
    const double F = k * std::max(s, 0.0);
    F_hat += F * std::exp(std::complex<double>(0, -omega * t)) * dt;
    J += F * dt;
    double a1, b1, a2, b2, a3, b3, a4, b4;
    deriv(s, v, a1, b1);
    deriv(s + 0.5 * dt * a1, v + 0.5 * dt * b1, a2, b2);
    deriv(s + 0.5 * dt * a2, v + 0.5 * dt * b2, a3, b3);
    deriv(s + dt * a3, v + dt * b3, a4, b4);
    s += dt / 6 * (a1 + 2 * a2 + 2 * a3 + a4);
    v += dt / 6 * (b1 + 2 * b2 + 2 * b3 + b4);
    t += dt;
    if (s < 0 && t > 1.0 / c.omega0) break;          // the ball has left
    if (t > 200 / c.omega0 + 50 * c.centroid) break;  // stuck: the force has decayed
  }
  return {std::abs(F_hat) / J, J};
}
}  // namespace

TEST(Contact, HertzDurationOfASteelBallOnAHalfSpace) {
  const Material steel = load_material("steel");
  const double R = 0.005, m = ball_mass(R, steel), v = 1.0;
  const ContactModel c = ball_contact(m, R, steel, steel, 0.0, v);
  // τ = 2.87 (m² / (R E*² v))^{1/5}, E* = E / (2 (1 − ν²)) for equal materials.
  const double E_star = steel.youngs_modulus / (2 * (1 - steel.poisson_ratio * steel.poisson_ratio));
  const double tau = 2.87 * std::pow(m * m / (R * E_star * E_star * v), 0.2);
  std::printf("10 mm steel ball at 1 m/s on steel: Hertz %.2f µs; model %s\n", tau * 1e6, c.description().c_str());
  EXPECT_NEAR(c.hertz_duration, tau, 1e-12 * tau);
  EXPECT_FALSE(c.plate_controlled);
  EXPECT_NEAR(c.impulse, 2 * m * v, 1e-12);  // rigid half-space: elastic rebound
  EXPECT_NEAR(c.duration, tau, 1e-9);
  EXPECT_DOUBLE_EQ(c.spectrum(0), 1.0);
  EXPECT_NEAR(c.spectrum(M_PI / tau), M_PI / 4, 1e-12);  // half-sine at ωτ = π
}

TEST(Contact, ThinShellStopsTheBallAndItsSpectrumMatchesTheIntegratedForce) {
  const Material steel = load_material("steel");
  const double R = 0.005, m = ball_mass(R, steel), v = 1.0;
  for (double h : {5e-4, 2e-3, 2e-2}) {
    const ContactModel c = ball_contact(m, R, steel, steel, h, v);
    for (double f : {500.0, 2000.0, 8000.0}) {
      const double w = 2 * M_PI * f;
      const auto [S, J] = integrate_series_contact(c, m, w);
      std::printf("h %.1f mm: %s; S(%.0f Hz) model %.4f, integrated %.4f; J model %.4g, integrated %.4g\n", h * 1e3,
                  c.plate_controlled ? "plate-controlled" : "Hertz", f, c.spectrum(w), S, c.impulse, J);
      // The overdamped force is exact; the underdamped half-sine is Hertz's shape (the series
      // model's pulse is not exactly a half-sine), within 1 % up to 8 kHz here.
      EXPECT_NEAR(c.spectrum(w), S, c.plate_controlled ? 2e-3 : 0.01);
      EXPECT_NEAR(c.impulse, J, 2e-3 * J);
    }
  }
  EXPECT_TRUE(ball_contact(m, R, steel, steel, 5e-4, v).plate_controlled);
  EXPECT_FALSE(ball_contact(m, R, steel, steel, 2e-2, v).plate_controlled);
}

TEST(Contact, ImpulseGivenRecoversTheSpeed) {
  const Material steel = load_material("steel"), glass = load_material("glass");
  const double R = 0.004, m = ball_mass(R, steel);
  for (double h : {0.0, 1e-3, 1e-2}) {
    const ContactModel fwd = ball_contact(m, R, steel, glass, h, 2.5);
    const ContactModel inv = ball_contact_for_impulse(m, R, steel, glass, h, fwd.impulse);
    EXPECT_NEAR(inv.speed, 2.5, 1e-9);
    EXPECT_NEAR(inv.duration, fwd.duration, 1e-12);
  }
  EXPECT_THROW(ball_contact(0, R, steel, glass, 0, 1), InputError);
  EXPECT_THROW(ball_contact_for_impulse(m, R, steel, glass, 0, -1), InputError);
}
