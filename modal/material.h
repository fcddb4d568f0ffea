#pragma once
// Isotropic linear-elastic materials with Rayleigh damping C = mass_damping M + stiffness_damping K.
#include <string>
#include <vector>

namespace shellsound {

struct Material {
  std::string name;
  double youngs_modulus = 0;     // E, Pa
  double poisson_ratio = 0;      // nu, dimensionless, -1 < nu < 0.5
  double density = 0;            // rho, kg/m^3
  double thickness = 0;          // h, m (shells; 0 for solids)
  double mass_damping = 0;       // alpha, 1/s
  double stiffness_damping = 0;  // beta, s
  std::string source;            // where the numbers come from, or "unsourced estimate"
};

// The built-in table: steel, aluminium, brass, glass, ceramic, abs, polystyrene, wood.
const std::vector<Material>& builtin_materials();
// A built-in name, or a path to a JSON file with the field names of docs/theory.md §7.2. Throws InputError for
// unknown names, broken JSON, unknown or missing keys, and non-physical values.
Material load_material(const std::string& name_or_path);
// Throws InputError unless E > 0, rho > 0, -1 < nu < 0.5, damping >= 0, thickness > 0 (when
// `needs_thickness`), all finite.
void validate_material(const Material& m, bool needs_thickness);

}  // namespace shellsound
