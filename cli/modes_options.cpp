#include "cli/modes_options.h"

#include <algorithm>

#include "common/error.h"
#include "meshes/mesh_checks.h"
#include "modal/vtu_writer.h"

namespace shellsound {
namespace {

// --modes N, --fmax F or --band F1 F2 (default: 50 modes), checked.
void set_mode_selection(const ModesArgs& a, EigenSolveOptions& solve) {
  if (a.modes_given()) {
    if (a.modes <= 0) throw InputError("--modes " + std::to_string(a.modes) + ": must be at least 1",
                                       "give the number of elastic modes wanted, e.g. --modes 50");
    solve.num_modes = a.modes;
  }
  if (a.fmax != 0) {
    if (a.fmax < 0) throw InputError("--fmax must be positive", "give a frequency in Hz, e.g. --fmax 5000");
    solve.fmax_hz = a.fmax;
  }
  if (!a.band.empty()) {
    solve.band_lo_hz = a.band[0];
    solve.band_hi_hz = a.band[1];
  }
  if (!a.modes_given() && a.fmax == 0 && a.band.empty()) solve.num_modes = 50;
}

}  // namespace

void print_frequency_table(const ModalModel& model, std::FILE* out) {
  std::fprintf(out, "%6s %14s %12s\n", "mode", "frequency_Hz", "residual");
  for (int i = 0; i < model.num_modes(); ++i)
    std::fprintf(out, "%6d %14.4f %12.3e\n", i, model.frequency_hz(i), model.residuals[i]);
}

ObjectModesOptions object_modes_options(const ModesArgs& a, const std::string& source) {
  ObjectModesOptions o;
  o.solid = a.solid;
  o.source = source;
  o.require_closed = a.require_closed;
  if (!a.units.empty()) o.units = parse_length_unit(a.units);
  o.shell.bending = parse_bending_model(a.bending);
  o.shell.mass = parse_mass_model(a.mass);
  o.shell.membrane = parse_membrane_model(a.membrane);
  o.fe_degree = a.fe_degree;
  o.tetrahedra.max_edge_length = a.max_edge;
  o.tetrahedra.min_elements_through_thickness = a.elements_through;
  o.tetrahedra.source = source;
  set_mode_selection(a, o.solve);
  if (a.solid) o.solve.verify_count = !a.no_count_check;
  return o;
}

ModalModel run_modes(const ModesArgs& a, const TriMesh& input_mesh, const std::string& source) {
  const ObjectModesOptions options = object_modes_options(a, source);
  const Material material = object_material(a.material, a.thickness, !a.solid);
  TriMesh mesh = input_mesh;
  const MeshReport rep = prepare_object_mesh(mesh, options);
  return compute_object_modes(mesh, rep.closed, material, options);
}

void write_outputs(const ModalModel& model, const ModesArgs& a) {
  write_modal_model(model, a.output);
  if (!a.vtu_dir.empty()) {
    std::vector<int> which;
    for (int i = 0; i < std::min(a.vtu_count, model.num_modes()); ++i) which.push_back(i);
    write_modes_vtu(model, a.vtu_dir, which);
  }
}

void add_modes_options(CLI::App* cmd, ModesArgs& a) {
  cmd->add_option("--material", a.material, "steel | aluminium | brass | glass | ceramic | abs | polystyrene | wood, "
                                            "or my.json")->capture_default_str();
  cmd->add_option("--thickness", a.thickness, "shell thickness (m)")->capture_default_str();
  auto* modes = cmd->add_option("--modes", a.modes, "number of elastic modes (default 50)");
  cmd->add_option("--fmax", a.fmax, "all modes below this frequency (Hz)")->excludes(modes);
  cmd->add_option("--band", a.band, "all modes in [F1, F2] Hz (shift inside the band)")->expected(2)->excludes(modes);
  cmd->add_option("--bending", a.bending, "midedge (convergent, default) | hinge (reference only)")
      ->capture_default_str();
  cmd->add_option("--mass", a.mass, "lumped (default) | consistent | averaged")->capture_default_str();
  cmd->add_option("--membrane", a.membrane, "cst (constant-strain triangles, default) | curved (quadratic patch through the rest curvature) | smoothed (edge-smoothed strain)")
      ->capture_default_str();
  cmd->add_option("--vtu", a.vtu_dir, "write mode shapes for ParaView into this directory");
  cmd->add_option("--vtu-modes", a.vtu_count, "how many modes --vtu writes")->capture_default_str();
  a.modes_option = modes;
}

}  // namespace shellsound
