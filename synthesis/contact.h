#pragma once
// What an impactor does to a thin shell: the impulse it delivers and the shape of its contact
// force, so that modes above the contact's bandwidth are excited less (a soft mallet sounds dull).
//
// Model (docs/theory.md §13.1): Hertz's contact spring between a ball (mass m, radius
// R) and the surface, linearized so that its undamped half period is Hertz's contact duration
//   τ_H = 2.87 (m² / (R E*² v))^{1/5},   1/E* = (1 − ν_b²)/E_b + (1 − ν_s²)/E_s,
// in series with the shell's local resistance. Hertz alone treats the surface as a rigid
// half-space; a thin shell instead yields like an infinite plate, whose drive-point impedance is
// the real Z = 8 √(D ρh), D = E h³ / (12 (1 − ν²)) (Cremer & Heckl). With the contact stiffness
// k = m (π/τ_H)², the compression s obeys s'' + (k/Z) s' + (k/m) s = 0, s(0) = 0, s'(0) = v, and
// the contact force F = k s has the spectrum
//   F(ω) = m v ω0² / (ω0² − ω² + 2iβω),   ω0² = k/m,  2β = k/Z.
// Underdamped (β < ω0, a thick or stiff surface: Hertz): the ball leaves after half a period,
// J = m v (1 + e^{−βπ/ω_d}); modes get the half-sine spectrum of that duration. Overdamped (thin
// shells: the plate, not the contact spring, stops the ball): the ball sticks and rides the
// wave, J = m v, and modes get |F(ω)| / F(0). Either way a mode's impulse is J·S(ω_i), placed at
// the force's centroid time.
#include <string>

#include "modal/material.h"

namespace shellsound {

struct ContactModel {
  double impulse = 0;             // J (N·s) delivered
  double speed = 0;               // v (m/s) of the impactor
  double hertz_duration = 0;      // τ_H (s)
  double plate_impedance = 0;     // Z (kg/s); 0 for a solid (rigid half-space)
  double omega0 = 0, beta = 0;    // linearized contact (1/s)
  bool plate_controlled = false;  // overdamped: the shell's yield, not Hertz, sets the pulse
  double duration = 0;            // effective pulse width (s): half period, or 2β/ω0² · π for the overdamped pulse
  double centroid = 0;            // s after first touch: when the modal impulse is placed
  std::string description() const;
  // S(ω): a mode at ω gets impulse J·S(ω); S(0) = 1.
  double spectrum(double omega) const;
};

// An impactor (ball of mass m, radius R, material `ball`) at relative speed v on a surface of
// material `surface`; `thickness` > 0 for a thin shell (plate impedance), 0 for a solid.
ContactModel ball_contact(double mass, double radius, const Material& ball, const Material& surface, double thickness,
                          double speed);

// The same contact, given the impulse J instead of the speed: v is found from J (a fixed point:
// J depends on v only through the restitution).
ContactModel ball_contact_for_impulse(double mass, double radius, const Material& ball, const Material& surface,
                                      double thickness, double impulse);

// An explicitly given contact duration τ (s): a half-sine pulse of that width.
ContactModel half_sine_contact(double impulse, double duration);

// The half-sine pulse's spectrum relative to its impulse: cos(ωτ/2) / (1 − (ωτ/π)²).
double half_sine_spectrum(double omega, double duration);

}  // namespace shellsound
