#include "modal/object_modes.h"

#include "common/error.h"
#include "common/log.h"

namespace shellsound {

MeshReport prepare_object_mesh(TriMesh& mesh, const ObjectModesOptions& options) {
  MeshCheckOptions check;
  check.source = options.source;
  check.units = options.units;
  check.require_closed = options.require_closed || options.solid;  // a solid is the inside of a closed surface
  const MeshReport rep = check_and_prepare_mesh(mesh, check);
  spdlog::info("{}: {} vertices, {} triangles, {}, {} component(s)", options.source, rep.vertices, rep.triangles,
               rep.closed ? "closed" : "open", rep.components);
  return rep;
}

Material object_material(const std::string& name_or_path, double thickness, bool shell) {
  Material material = load_material(name_or_path);
  material.thickness = shell ? thickness : 0.0;
  validate_material(material, shell);
  return material;
}

namespace {

void check_solid_options(const ObjectModesOptions& o) {
  if (o.fe_degree != 1 && o.fe_degree != 2)
    throw InputError("--fe-degree " + std::to_string(o.fe_degree) + ": solids take 1 or 2",
                     "use --fe-degree 2 (quadratic, default) or 1 (linear)");
  if (o.tetrahedra.min_elements_through_thickness < 1)
    throw InputError("--elements-through-thickness must be at least 1", "e.g. 2 (default)");
  if (o.tetrahedra.max_edge_length < 0)
    throw InputError("--max-edge must be positive", "give a length in metres, or leave it out");
}

}  // namespace

ModalModel compute_object_modes(const TriMesh& prepared, bool closed, const Material& material,
                                const ObjectModesOptions& options, ObjectModesReport* report) {
  ObjectModesReport local;
  ObjectModesReport& r = report ? *report : local;
  int pieces = 0;
  triangle_components(prepared, &pieces);
  r.pieces = pieces;
  ModalModel model;
  if (!options.solid) {
    ShellModesOptions opt = options.shell;
    opt.solve = options.solve;
    opt.solve.expected_rigid_modes = 6 * pieces;  // a free shell: 3 translations + 3 rotations per piece
    ShellModesReport shell;
    model = compute_shell_modes(prepared, material, closed, opt, &shell);
    r.assembly_seconds = shell.assembly_seconds;
    r.unknowns = shell.unknowns;
    r.solve = std::move(shell.solve);
    spdlog::info("eigen-solve: factorization {:.2f} s, Lanczos {:.2f} s (of which inertia check {:.2f} s), {} rigid "
                 "modes removed, max backward error {:.2e}",
                 r.solve.factor_seconds, r.solve.lanczos_seconds, r.solve.verify_seconds, model.rigid_modes_removed,
                 model.residuals.maxCoeff());
    return model;
  }
  if (!closed)
    throw InputError(options.source + ": a solid needs a closed surface", "close the mesh, or analyse it as a shell");
  check_solid_options(options);
  TetMeshOptions to = options.tetrahedra;
  if (to.source.empty() || to.source == "surface") to.source = options.source;
  r.tetrahedra = tetrahedralize(prepared, to);
  const TetMesh& tet = r.tetrahedra;
  SolidModesOptions opt;
  opt.fe_degree = options.fe_degree;
  opt.solve = options.solve;  // its rigid-mode count comes from the tetrahedra's pieces
  SolidModesReport solid;
  model = compute_solid_modes(tet, material, opt, &solid);
  r.mesh_seconds = tet.seconds;
  r.assembly_seconds = solid.assembly_seconds;
  r.unknowns = solid.unknowns;
  r.total_mass = solid.total_mass;
  r.solve = std::move(solid.solve);
  spdlog::info("solid: {} tetrahedra, {} unknowns (P{}), mesh {:.2f} s, assembly {:.2f} s, factorization {:.2f} s, "
               "Lanczos {:.2f} s (of which inertia check {:.2f} s), {} rigid modes removed, max backward error {:.2e}",
               solid.tetrahedra, solid.unknowns, opt.fe_degree, tet.seconds, solid.assembly_seconds,
               r.solve.factor_seconds, r.solve.lanczos_seconds, r.solve.verify_seconds, model.rigid_modes_removed,
               model.residuals.maxCoeff());
  return model;
}

}  // namespace shellsound
