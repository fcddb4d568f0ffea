#pragma once
// The checks of the solid modes: the free–free bar and the free solid sphere against their
// references (validation/solid_references.h), modes identified by shape
// (validation/mode_identification.h), and the convergence of the bar's first bending eigenvalue.
#include <string>
#include <vector>

#include "validation/mode_identification.h"

namespace shellsound {

struct SolidCheck {
  std::string name;
  int fe_degree = 2;
  long long tetrahedra = 0, unknowns = 0;
  int rigid_modes_removed = 0;
  double max_residual = 0, min_wall_thickness = 0, spacing = 0;
  double mass_error = 0;  // tᵀ M t / (ρ V_mesh) − 1
  double mesh_seconds = 0, solve_seconds = 0;
  std::vector<ModeMatch> matches;
  std::vector<double> frequencies_hz;
  const ModeMatch* find(const std::string& family, int order) const;
};

struct BarSpec {
  double length = 0.3, width = 0.02, thickness = 0.01;  // L, b, h (L/h = 30)
  double spacing = 0.005;                               // surface edge (h/2: two elements through h)
  int fe_degree = 2;
  int modes = 14;                                       // reaches axial 1 and torsion 1–2
  int bending_modes = 3, axial_modes = 1, torsion_modes = 2;
  int elements_through = 2;                             // tetrahedralize's thin-wall rule
  // Keep the structured surface grid as built (no bisection of its √2-long diagonals): then
  // exactly h / spacing cells span the thickness on the surface, the interior filled to match.
  bool keep_surface_grid = false;
  std::string material = "aluminium";
};
SolidCheck check_free_bar(const BarSpec& spec);

struct SphereSpec {
  double radius = 0.1;
  double edge = 0.02;  // surface and volume edge length
  int fe_degree = 2;
  int modes = 12;
  std::string material = "steel";  // ν = 0.29: S₂ from the table
};
SolidCheck check_free_sphere_solid(const SphereSpec& spec);

// Convergence of the first weak-axis bending eigenvalue under surface spacings s_k.
struct ConvergenceRow {
  double spacing = 0;
  long long tetrahedra = 0, unknowns = 0;
  double frequency_hz = 0, eigenvalue = 0, seconds = 0;
};
std::vector<ConvergenceRow> bar_bending_convergence(const BarSpec& spec, const std::vector<double>& spacings);
// The same on the structured meshes make_box_tet_mesh(…, n) for each n (spacing h/n).
std::vector<ConvergenceRow> bar_bending_convergence_structured(const BarSpec& spec, const std::vector<int>& cells_through);
// The order p with (s0^p − s1^p) / (s1^p − s2^p) = d0 / d1 for d_k = λ_k − λ_{k+1} on spacings
// s0 > s1 > s2 (λ = λ∞ + C s^p; any ratios), by bisection on [0.25, 16]; NaN without a root.
double observed_order(double s0, double s1, double s2, double d0, double d1);

}  // namespace shellsound
