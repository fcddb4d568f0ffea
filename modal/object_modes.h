#pragma once
// The one way to compute an object's modes from its surface mesh, used by `shellsound modes`,
// `shellsound demo`, the scene pipeline and the validation studies:
//   1. prepare_object_mesh: the mesh checks (meshes/mesh_checks.h: units, orientation, manifold,
//      closed where required; a solid is always the inside of a closed surface);
//   2. object_material: the material by name or JSON file, checked (a shell needs a thickness);
//   3. compute_object_modes: a thin shell (modal/shell_modes.h), whose eigen-solve expects six
//      rigid modes per connected piece, or the solid the closed surface encloses (tetrahedra,
//      modal/solid_modes.h, six rigid modes per piece counted on the tetrahedra).
// Steps 1 and 3 are separate because the scene pipeline checks and caches meshes before it plans.
#include <string>

#include "meshes/mesh_checks.h"
#include "meshes/tetrahedralize.h"
#include "modal/material.h"
#include "modal/modal_model.h"
#include "modal/shell_modes.h"
#include "modal/solid_modes.h"

namespace shellsound {

struct ObjectModesOptions {
  bool solid = false;             // false: thin shell of the surface; true: the solid inside it
  std::string source = "mesh";    // names the object in messages and logs
  LengthUnit units = LengthUnit::unspecified;  // the mesh file's unit (unspecified: plausible scales only)
  bool require_closed = false;    // shells: refuse an open mesh (solids always do)
  ShellModesOptions shell;        // bending, membrane, mass (shell.solve is ignored: see `solve`)
  int fe_degree = 2;              // solids: 2 quadratic, 1 linear tetrahedra
  TetMeshOptions tetrahedra;      // solids: element size, elements through the wall
  EigenSolveOptions solve;        // which modes; expected_rigid_modes is set here, per piece
};

struct ObjectModesReport {
  int pieces = 0;                 // connected pieces of the surface (6 rigid modes each)
  EigenSolveResult solve;         // timings and warnings (vectors moved into the model)
  double assembly_seconds = 0, mesh_seconds = 0;  // mesh_seconds: solids' tetrahedralization
  long long unknowns = 0;
  TetMesh tetrahedra;             // solids: the mesh the modes were computed on
  double total_mass = 0;          // solids: tᵀ M t for a unit translation t (ρ V, a check of M)
};

// Step 1: checks the surface and prepares it in place (scaled to metres, oriented); logs a line.
MeshReport prepare_object_mesh(TriMesh& mesh, const ObjectModesOptions& options);

// Step 2: loads `name_or_path` (modal/material.h) and checks it; a shell takes `thickness` (m),
// a solid ignores it (stored as 0).
Material object_material(const std::string& name_or_path, double thickness, bool shell);

// Step 3: the modes of a prepared surface (`closed` from its MeshReport). Throws InputError for a
// solid of an open surface and for bad options; logs the eigen-solve's summary.
ModalModel compute_object_modes(const TriMesh& prepared, bool closed, const Material& material,
                                const ObjectModesOptions& options, ObjectModesReport* report = nullptr);

}  // namespace shellsound
