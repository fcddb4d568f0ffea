// shellsound modes mesh.obj -o obj.modes.h5: modal analysis of a surface mesh, as a thin shell
// (default) or, with --solid, the solid it encloses (tetrahedra, deal.II).
#include <cstdio>
#include <memory>
#include <string>

#include "cli/commands.h"
#include "cli/modes_options.h"
#include "common/atomic_file.h"
#include "meshes/mesh_io.h"

namespace shellsound {

void add_modes_command(CLI::App& app) {
  auto args = std::make_shared<ModesArgs>();
  ModesArgs& a = *args;
  auto* cmd = app.add_subcommand("modes", "Modal analysis of a surface mesh -> *.modes.h5: a thin shell (default), or "
                                          "with --solid the solid it encloses (tetrahedra, deal.II)");
  cmd->add_option("mesh", a.mesh, "surface mesh (.obj, .stl, .ply, .msh)")->required();
  cmd->add_option("--units", a.units, "m | cm | mm: the mesh file's length unit");
  cmd->add_flag("--require-closed", a.require_closed, "refuse an open mesh (for objects that must be closed)");
  cmd->add_option("-o,--output", a.output, "output modal model (*.modes.h5)")->required();
  add_modes_options(cmd, a);
  // Solid options (modal/solid_modes.h, meshes/tetrahedralize.h).
  cmd->add_flag("--solid", a.solid, "fill the closed surface with tetrahedra and analyse the solid");
  cmd->add_option("--fe-degree", a.fe_degree, "solid: 2 quadratic (default) | 1 linear (locks in bending)")
      ->capture_default_str();
  cmd->add_option("--max-edge", a.max_edge, "solid: largest tetrahedron edge (m; default the surface's mean edge)");
  cmd->add_option("--elements-through-thickness", a.elements_through,
                  "solid: refine the surface so that at least this many elements span every wall")
      ->capture_default_str();
  cmd->add_flag("--no-count-check", a.no_count_check,
                "solid: skip the inertia count that checks no mode was missed (one simplicial LDL^T of K - lambda M; "
                "on 3-D P2 meshes it costs several times the whole Lanczos solve)");
  cmd->final_callback([args]() {
    const ModesArgs& a = *args;
    require_writable_output(a.output);
    const ModalModel model = run_modes(a, read_mesh(a.mesh), a.mesh);
    write_outputs(model, a);
    print_frequency_table(model, stdout);
    std::printf("wrote %s (%d modes, %d rigid removed)\n", a.output.c_str(), model.num_modes(),
                model.rigid_modes_removed);
  });
}

}  // namespace shellsound
