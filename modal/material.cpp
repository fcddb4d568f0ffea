#include "modal/material.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>

#include "common/error.h"

namespace shellsound {

// Elastic constants and Rayleigh pairs from docs/theory.md §7.2: table A is the
// James lab pipeline (jhwang7628/acoustics material_parameters.py), table B NeuralSound
// (femModel.py); handbook ranges where noted. Thickness is the object's, not the material's.
const std::vector<Material>& builtin_materials() {
  static const std::vector<Material> table = {
      {"steel", 2.0e11, 0.29, 7850, 0, 5, 3e-8, "docs/theory.md §7.2 table A (James lab) = table B (NeuralSound)"},
      {"aluminium", 7.0e10, 0.33, 2700, 0, 0, 1e-7,
       "E, nu, rho: handbook (69-71 GPa, 0.33, 2700); damping: O'Brien et al. 2002 chime via a "
       "secondary source (docs/theory.md §7.2 table D, unverified)"},
      {"brass", 1.0e11, 0.34, 8500, 0, 5, 3e-8,
       "E, nu, rho: handbook (97-110 GPa, 0.34, ~8500); damping: unsourced estimate (steel's pair)"},
      {"glass", 6.2e10, 0.20, 2600, 0, 1, 1e-7, "docs/theory.md §7.2 table B (NeuralSound)"},
      {"ceramic", 7.4e10, 0.19, 2300, 0, 40, 1e-7, "docs/theory.md §7.2 table A (James lab)"},
      {"abs", 2.3e9, 0.35, 1050, 0, 30, 1e-6,
       "E, nu, rho: handbook (2.0-2.6 GPa, 0.35, 1050); damping: NeuralSound 'plastic' (table B)"},
      {"polystyrene", 3.5e9, 0.34, 1050, 0, 30, 8e-7, "docs/theory.md §7.2 table A (James lab)"},
      {"wood", 1.1e10, 0.25, 750, 0, 60, 2e-6,
       "docs/theory.md §7.2 table A (James lab); an isotropic surrogate of an orthotropic material"},
  };
  return table;
}

void validate_material(const Material& m, bool needs_thickness) {
  const std::string who = "material '" + m.name + "'";
  auto finite = [&](double v, const char* field) {
    if (!std::isfinite(v)) throw InputError(who + ": " + field + " is not a finite number", "give a number");
  };
  finite(m.youngs_modulus, "youngs_modulus");
  finite(m.poisson_ratio, "poisson_ratio");
  finite(m.density, "density");
  finite(m.thickness, "thickness");
  finite(m.mass_damping, "mass_damping");
  finite(m.stiffness_damping, "stiffness_damping");
  if (m.youngs_modulus <= 0)
    throw InputError(who + ": youngs_modulus = " + std::to_string(m.youngs_modulus) + " Pa must be positive",
                     "give E in pascals, e.g. 2.0e11 for steel");
  if (m.poisson_ratio <= -1 || m.poisson_ratio >= 0.5)
    throw InputError(who + ": poisson_ratio = " + std::to_string(m.poisson_ratio) + " is outside (-1, 0.5)",
                     "an isotropic solid needs -1 < nu < 0.5 (0.5 is incompressible); e.g. 0.3");
  if (m.density <= 0)
    throw InputError(who + ": density = " + std::to_string(m.density) + " kg/m^3 must be positive",
                     "give the density in kg/m^3, e.g. 7850 for steel");
  if (m.mass_damping < 0 || m.stiffness_damping < 0)
    throw InputError(who + ": damping coefficients must be >= 0",
                     "mass_damping is in 1/s (e.g. 5), stiffness_damping in s (e.g. 3e-8)");
  if (needs_thickness && m.thickness <= 0)
    throw InputError(who + ": thickness = " + std::to_string(m.thickness) + " m must be positive",
                     "pass --thickness in metres, e.g. --thickness 5e-4");
  if (m.thickness < 0)
    throw InputError(who + ": thickness = " + std::to_string(m.thickness) + " m is negative",
                     "pass a positive --thickness in metres");
}

namespace {
Material load_material_json(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open the material file", "check the path");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError(path + ": broken JSON (" + std::string(e.what()) + ")",
                     "fix the syntax; an example: {\"name\": \"mysteel\", \"youngs_modulus\": 2e11, "
                     "\"poisson_ratio\": 0.29, \"density\": 7850, \"mass_damping\": 5, \"stiffness_damping\": 3e-8}");
  }
  if (!j.is_object()) throw InputError(path + ": the material must be a JSON object", "write {\"name\": ..., ...}");
  static const std::set<std::string> known = {"name", "youngs_modulus", "poisson_ratio", "density",
                                              "mass_damping", "stiffness_damping", "thickness", "source"};
  for (auto it = j.begin(); it != j.end(); ++it)
    if (!known.count(it.key()))
      throw InputError(path + ": unknown key '" + it.key() + "'",
                       "use only name, youngs_modulus (Pa), poisson_ratio, density (kg/m^3), mass_damping "
                       "(1/s), stiffness_damping (s), thickness (m), source");
  Material m;
  m.name = std::filesystem::path(path).stem().string();
  m.source = "user file " + path;
  auto number = [&](const char* key, bool required, double fallback) {
    if (!j.contains(key)) {
      if (required) throw InputError(path + ": missing key '" + std::string(key) + "'", "add it (SI units)");
      return fallback;
    }
    if (!j[key].is_number())
      throw InputError(path + ": '" + std::string(key) + "' must be a number", "write it without quotes, in SI units");
    return j[key].get<double>();
  };
  if (j.contains("name")) {
    if (!j["name"].is_string()) throw InputError(path + ": 'name' must be a string", "quote it");
    m.name = j["name"].get<std::string>();
  }
  if (j.contains("source") && j["source"].is_string()) m.source = j["source"].get<std::string>();
  m.youngs_modulus = number("youngs_modulus", true, 0);
  m.poisson_ratio = number("poisson_ratio", true, 0);
  m.density = number("density", true, 0);
  m.mass_damping = number("mass_damping", false, 0);
  m.stiffness_damping = number("stiffness_damping", false, 0);
  m.thickness = number("thickness", false, 0);
  validate_material(m, false);
  return m;
}
}  // namespace

Material load_material(const std::string& name_or_path) {
  for (const Material& m : builtin_materials())
    if (m.name == name_or_path) return m;
  if (name_or_path == "aluminum") return load_material("aluminium");
  if (std::filesystem::path(name_or_path).extension() == ".json") return load_material_json(name_or_path);
  std::string names;
  for (const Material& m : builtin_materials()) names += (names.empty() ? "" : ", ") + m.name;
  throw InputError("unknown material '" + name_or_path + "'",
                   "use one of " + names + ", or a JSON file (my.json) with youngs_modulus, poisson_ratio, density");
}

}  // namespace shellsound
