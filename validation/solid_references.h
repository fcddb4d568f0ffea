#pragma once
// Exact and beam-theory references for the solid modes (docs/theory.md §4.4–§4.5): the free–free
// bar (Timoshenko bending across the thin side, Euler–Bernoulli, axial, Saint-Venant torsion) and
// the free solid sphere (Lamb's T₂ and S₂).
#include <vector>

#include "modal/material.h"

namespace shellsound {

// Free–free Timoshenko beam of length L, rectangular section b × h, bending across h
// (I = b h³/12, A = b h, Cowper's κ = 10(1+ν)/(12+11ν)): the first `count` frequencies (Hz),
// from the roots of the 2×2 free-end determinant of the transfer of the 4-state ODE
//   κGA (w'' − ψ') + ρAω² w = 0,   EI ψ'' + κGA (w' − ψ) + ρIω² ψ = 0,   ψ' = w' − ψ = 0 at both ends.
std::vector<double> timoshenko_free_free_hz(const Material& m, double L, double b, double h, int count);
// Euler–Bernoulli, the same beam (docs/theory.md §4.4): (β_n L)² sqrt(EI / (ρ A L⁴)) / 2π.
std::vector<double> euler_bernoulli_free_free_hz(const Material& m, double L, double h, int count);
double axial_bar_hz(const Material& m, double L, int n);                     // n/(2L) sqrt(E/ρ)
// n/(2L) sqrt(G J / (ρ I_p)), J = β b h³ from the Saint-Venant series, I_p = b h (b² + h²)/12.
double torsion_bar_hz(const Material& m, double L, double b, double h, int n);
double saint_venant_beta(double b_over_h);  // 0.229 at b/h = 2 (docs/theory.md §4.5)
// Free solid sphere (Lamb 1882): ω a / c_S of T₂ (root of j₂(x) − x j₃(x) = 0, computed) and S₂
// (the values of docs/theory.md §4.5 for ν = 0.25, 0.29, 0.30, interpolated linearly in ν inside it; throws
// std::invalid_argument outside).
double sphere_t2_omega_a_over_cs();
double sphere_s2_omega_a_over_cs(double nu);

}  // namespace shellsound
