// The transfer presets by name, and the mesh path's names (transfer_options.h).
#include "acoustics/transfer_options.h"

#include "common/error.h"

namespace shellsound::acoustics {

TransferPreset transfer_preset(const std::string& name) {
  TransferPreset p;
  p.name = name;
  if (name == "draft") {
    p.fe_degree = 2;
    p.points_per_wavelength = 8;
    p.max_layer_ratio = 0.35;
    p.angular_points_per_order = 8;
    p.min_cells_per_cube_edge = 3;
    p.sample_radii = 4;
    p.max_terms = 3;
    p.fit_tolerance = 1e-2;
    p.pml_layers = 6;
    p.angular_tolerance = 0.02;
    p.expansion_floor = 1e-2;
    p.free_edge_ratio = 0.25;
  } else if (name == "standard") {
    // the defaults of TransferPreset
  } else if (name == "reference") {
    p.fe_degree = 3;
    p.points_per_wavelength = 20;
    p.max_layer_ratio = 0.15;
    p.angular_points_per_order = 16;
    p.min_cells_per_cube_edge = 6;
    p.sample_radii = 7;
    p.max_terms = 6;
    p.fit_tolerance = 1e-4;
    p.pml_layers = 10;
    p.angular_tolerance = 5e-4;  // the maps err as their bilinear grid does: 2e-3 gave 1.2–1.8e-3 for n = 1–3
    p.max_grid_refinements = 5;
    p.expansion_floor = 1e-4;
    p.free_edge_ratio = 0.0625;
    p.generic_pml_max_wavelengths = 0;  // the 0.5a PML at every ka
  } else if (name == "standard-direct") {
    p.sampling = "fem";
    p.sample_outer = 2.5;
  } else if (name == "naive") {
    // What a plain FEM + PML run does (benchmarks/transfer_vs_naive.sh): the same sample shells
    // as standard (1.25a..6a), each sampled from the FEM solution, so the domain reaches
    // 6a·(1 + gap) + PML; uniform layers, no grading. Refined by points_per_wavelength.
    p.sampling = "fem";
    p.uniform_layers = true;
  } else {
    throw InputError("unknown transfer preset '" + name + "'",
                     "use --preset draft, standard, reference, standard-direct or naive");
  }
  return p;
}

MeshPath parse_mesh_path(const std::string& name) {
  if (name == "auto") return MeshPath::automatic;
  if (name == "generic") return MeshPath::generic;
  if (name == "shells") return MeshPath::shells;
  throw InputError("unknown mesh path '" + name + "'", "use --mesh-path auto, generic or shells");
}

const char* to_string(MeshPath path) {
  switch (path) {
    case MeshPath::automatic: return "auto";
    case MeshPath::generic: return "generic";
    case MeshPath::shells: return "shells";
  }
  return "?";
}

}  // namespace shellsound::acoustics
