#pragma once
// The modal-analysis options that `shellsound modes` and `shellsound demo` share, and what both
// do with them: the mode selection, the one way to compute modes (modal/object_modes.h), the
// outputs and the frequency table.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <string>
#include <vector>

#include "modal/modal_model.h"
#include "modal/object_modes.h"

namespace shellsound {

struct ModesArgs {
  std::string mesh, material = "steel", units, output, vtu_dir, bending = "midedge", mass = "lumped", membrane = "cst";
  double thickness = 1e-3, fmax = 0;
  std::vector<double> band;
  int modes = 0;
  bool require_closed = false;
  CLI::Option* modes_option = nullptr;  // set when --modes was given
  int vtu_count = 10;
  // Solids (--solid): the closed surface's inside on tetrahedra.
  bool solid = false, no_count_check = false;
  int fe_degree = 2, elements_through = 2;
  double max_edge = 0;
  bool modes_given() const { return modes_option && modes_option->count() > 0; }
};

// --material, --thickness, --modes/--fmax/--band, --bending, --mass, --membrane, --vtu, --vtu-modes.
void add_modes_options(CLI::App* cmd, ModesArgs& a);

// Checks the selection and the models' names and fills the one way's options; `source` names the mesh.
ObjectModesOptions object_modes_options(const ModesArgs& a, const std::string& source);

// The surface's checks, the material and the modes, as modal/object_modes.h does them.
ModalModel run_modes(const ModesArgs& a, const TriMesh& input_mesh, const std::string& source);

// The model file and, with --vtu, the first --vtu-modes shapes for ParaView.
void write_outputs(const ModalModel& model, const ModesArgs& a);

void print_frequency_table(const ModalModel& model, std::FILE* out);

}  // namespace shellsound
