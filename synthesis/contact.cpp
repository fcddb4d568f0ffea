#include "synthesis/contact.h"

#include <cmath>
#include <complex>
#include <cstdio>

#include "common/error.h"

namespace shellsound {

double half_sine_spectrum(double omega, double tau) {
  const double x = omega * tau / M_PI;
  if (std::abs(1 - x * x) < 1e-6) return M_PI / 4;  // the removable singularity at ωτ = π
  return std::cos(0.5 * omega * tau) / (1 - x * x);
}

double ContactModel::spectrum(double omega) const {
  if (duration <= 0) return 1.0;  // ideal impulse
  if (!plate_controlled) return half_sine_spectrum(omega, duration);
  const std::complex<double> den(omega0 * omega0 - omega * omega, 2 * beta * omega);
  return omega0 * omega0 / std::abs(den);
}

std::string ContactModel::description() const {
  char s[400];
  if (hertz_duration <= 0) {
    std::snprintf(s, sizeof s, "half-sine pulse of %.3g ms (given)", duration * 1e3);
  } else if (plate_controlled) {
    std::snprintf(s, sizeof s,
                  "plate-controlled contact (Hertz %.3g µs in series with the shell's impedance %.3g kg/s: the ball "
                  "sticks, J = m v = %.3g N·s, pulse %.3g ms)",
                  hertz_duration * 1e6, plate_impedance, impulse, duration * 1e3);
  } else {
    std::snprintf(s, sizeof s, "Hertz contact, %.3g µs, J = %.3g N·s at %.3g m/s", duration * 1e6, impulse, speed);
  }
  return s;
}

ContactModel half_sine_contact(double impulse, double duration) {
  ContactModel c;
  c.impulse = impulse;
  c.duration = duration;
  c.centroid = 0.5 * duration;
  return c;
}

ContactModel ball_contact(double mass, double radius, const Material& ball, const Material& surface, double thickness,
                          double speed) {
  if (!(mass > 0) || !(radius > 0) || !(speed > 0))
    throw InputError("the impactor needs a positive mass, radius and speed", "check the impact's \"impactor\" and \"speed\"");
  ContactModel c;
  c.speed = speed;
  const double e_star =
      1.0 / ((1 - ball.poisson_ratio * ball.poisson_ratio) / ball.youngs_modulus +
             (1 - surface.poisson_ratio * surface.poisson_ratio) / surface.youngs_modulus);
  c.hertz_duration = 2.87 * std::pow(mass * mass / (radius * e_star * e_star * speed), 0.2);
  c.omega0 = M_PI / c.hertz_duration;
  const double k = mass * c.omega0 * c.omega0;
  if (thickness > 0) {
    const double D = surface.youngs_modulus * std::pow(thickness, 3) / (12 * (1 - surface.poisson_ratio * surface.poisson_ratio));
    c.plate_impedance = 8 * std::sqrt(D * surface.density * thickness);
    c.beta = 0.5 * k / c.plate_impedance;
  }
  if (c.beta < c.omega0) {
    // Underdamped: s = (v/ω_d) e^{−βt} sin ω_d t until s returns to 0 at π/ω_d;
    // J = ∫ k s dt = m v (1 + e^{−βπ/ω_d}).
    const double wd = std::sqrt(c.omega0 * c.omega0 - c.beta * c.beta);
    c.duration = M_PI / wd;
    c.impulse = mass * speed * (1 + std::exp(-c.beta * M_PI / wd));
    c.centroid = 0.5 * c.duration;
  } else {
    // Overdamped: the force never returns to zero before the ball has given all its momentum
    // (J = m v). Centroid of F(t): −F'(0)/F(0) in Laplace terms = 2β/ω0².
    c.plate_controlled = true;
    c.impulse = mass * speed;
    c.centroid = 2 * c.beta / (c.omega0 * c.omega0);
    c.duration = M_PI * c.centroid;  // reported only: the spectrum is |F(ω)| / F(0) itself
  }
  return c;
}

ContactModel ball_contact_for_impulse(double mass, double radius, const Material& ball, const Material& surface,
                                      double thickness, double impulse) {
  if (!(impulse > 0)) throw InputError("the impulse must be positive", "give N·s > 0");
  double v = impulse / (2 * mass);
  ContactModel c;
  for (int it = 0; it < 50; ++it) {
    c = ball_contact(mass, radius, ball, surface, thickness, v);
    const double v_new = v * impulse / c.impulse;
    if (std::abs(v_new - v) <= 1e-12 * v) break;
    v = v_new;
  }
  c = ball_contact(mass, radius, ball, surface, thickness, v);
  return c;
}

}  // namespace shellsound
