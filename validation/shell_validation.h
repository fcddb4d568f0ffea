#pragma once
// Validation runs of the thin-shell modal analysis against exact solutions (docs/theory.md §4):
// the free spherical shell (lower branch n = 2..8 by radial harmonic content, the torsional
// n = 2 multiplet and the breathing mode found by shifts inside their bands) and free plates.
// The tests assert on these results; `shellsound validate shells` writes them as a report.
#include <string>
#include <vector>

#include "meshes/tri_mesh.h"
#include "modal/material.h"
#include "modal/shell_energy.h"

namespace shellsound {

struct MultipletCheck {
  int degree = 0;
  double exact_hz = 0;
  int candidates = 0;                 // modes with ≥ 0.99 of u_r in degree n
  std::vector<int> members;           // those of them in the multiplet (the 2n+1 most radial)
  std::vector<double> frequencies_hz;
  double max_relative_error = 0;      // over the members
  double spread = 0;                  // (max − min) / min over the members
};

struct SphereCheck {
  int triangles = 0;
  int rigid_modes_removed = 0;
  double max_residual = 0;
  double max_orthonormality_error = 0;  // ‖ΦᵀMΦ − I‖_max
  std::vector<MultipletCheck> lower_branch;
  double torsional_exact_hz = 0;
  std::vector<double> torsional_captured, torsional_hz;  // per exact torsional field
  double breathing_exact_hz = 0;
  std::vector<double> breathing_hz;  // modes in the band with ≥ 0.95 breathing shape
  double breathing_captured = 0;     // the exact breathing shape's fraction in the band's modes
  double breathing_subspace_hz = 0;  // and its frequency there (see match_field)
  double seconds = 0;
};

// Free shell of mid-radius R centred at the origin, material with thickness set.
SphereCheck check_free_sphere(const TriMesh& mesh, double radius, const Material& material,
                              MassModel mass = MassModel::lumped, MembraneModel membrane = MembraneModel::cst);

struct PlateCheck {
  std::string name;
  int triangles = 0;
  std::vector<double> exact_hz, computed_hz;
  double max_relative_error = 0;
};
PlateCheck check_square_plate(int triangles);    // 0.2 m steel (ν = 0.3), 1 mm; first five elastic modes
PlateCheck check_circular_plate(int triangles);  // radius 0.1 m; (2,0)×2, (0,1), (3,0)×2

std::string shells_validation_markdown(const std::vector<std::pair<std::string, SphereCheck>>& spheres,
                                       const std::vector<PlateCheck>& plates);

}  // namespace shellsound
