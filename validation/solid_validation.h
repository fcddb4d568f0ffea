#pragma once
// Validation of the solid modal analysis (modal/solid_modes.h) against exact and beam-theory
// references (formulas.md §4.4–§4.5): the free–free bar (Timoshenko bending across the thin
// side, axial, Saint-Venant torsion), the free solid sphere (Lamb's T₂ and S₂ multiplets), and
// shear locking of linear against quadratic tetrahedra. Modes are identified by shape: the
// fraction of a mode's vertex-lumped mass norm captured by a family of fields (least squares).
// The tests assert on these results; `shellsound validate solids` writes them as a report.
#include <string>
#include <vector>

#include "meshes/tetrahedralize.h"
#include "modal/material.h"
#include "modal/modal_model.h"

namespace shellsound {

// ---- references ----
// Free–free Timoshenko beam of length L, rectangular section b × h, bending across h
// (I = b h³/12, A = b h, Cowper's κ = 10(1+ν)/(12+11ν)): the first `count` frequencies (Hz),
// from the roots of the 2×2 free-end determinant of the transfer of the 4-state ODE
//   κGA (w'' − ψ') + ρAω² w = 0,   EI ψ'' + κGA (w' − ψ) + ρIω² ψ = 0,   ψ' = w' − ψ = 0 at both ends.
std::vector<double> timoshenko_free_free_hz(const Material& m, double L, double b, double h, int count);
// Euler–Bernoulli, the same beam (formulas.md §4.4): (β_n L)² sqrt(EI / (ρ A L⁴)) / 2π.
std::vector<double> euler_bernoulli_free_free_hz(const Material& m, double L, double h, int count);
double axial_bar_hz(const Material& m, double L, int n);                     // n/(2L) sqrt(E/ρ)
// n/(2L) sqrt(G J / (ρ I_p)), J = β b h³ from the Saint-Venant series, I_p = b h (b² + h²)/12.
double torsion_bar_hz(const Material& m, double L, double b, double h, int n);
double saint_venant_beta(double b_over_h);  // 0.229 at b/h = 2 (formulas.md §4.5)
// Free solid sphere (Lamb 1882): ω a / c_S of T₂ (root of j₂(x) − x j₃(x) = 0, computed) and S₂
// (formulas.md's table for ν = 0.25, 0.29, 0.30, interpolated linearly in ν inside it; throws
// std::invalid_argument outside).
double sphere_t2_omega_a_over_cs();
double sphere_s2_omega_a_over_cs(double nu);

// A box surface [0, L] × [−b/2, b/2] × [−h/2, h/2], structured triangles of edge ≈ `spacing`
// (alternating diagonals), outward.
TriMesh make_box_surface(double L, double b, double h, double spacing);

// A structured tetrahedral mesh of the same box: n cells through h (cubes of edge h/n, the box's
// sides multiples of it), each cube cut into the 6 Kuhn tetrahedra along its main diagonal
// (conforming), so that n = 1, 2, 3, ... is a uniform family for convergence rates.
TetMesh make_box_tet_mesh(double L, double b, double h, int n);

// ---- checks ----
struct ModeMatch {
  std::string family;  // "bending", "axial", "torsion", "T2", "S2"
  int order = 0;       // 1, 2, 3 (bars); 1..5 multiplet member (spheres)
  int mode = -1;       // index in the model, -1 when not found
  double captured = 0; // fraction of the mode's mass norm in the family's fields
  double reference_hz = 0, computed_hz = 0, error = 0;  // error = computed / reference − 1
};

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

// The `validate solids` report (Markdown).
struct SolidStudyOptions {
  bool quick = false;  // smaller convergence meshes (for a fast look)
};
std::string run_solid_study(const SolidStudyOptions& options);

// The `validate solids-cost` benchmark (Markdown): error of the first weak-axis bending frequency
// of the free-free aluminium bar (0.3 x 0.02 x 0.01 m, L/h = 30) against the cost of P1 and P2 on
// the structured meshes make_box_tet_mesh; P1 is refined until it reaches the error of the
// coarsest-but-one P2 mesh, until its estimated peak memory (the factor, and the process's RSS
// scaled from the last run's RSS-to-factor ratio) passes 20 GB, or until its estimated time passes
// `time_limit_s` (0: no time limit); beyond that its cost is extrapolated.
std::string run_solid_cost_study(double time_limit_s = 120);

}  // namespace shellsound
