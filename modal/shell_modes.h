#pragma once
// Linear modal analysis of a thin shell: K = ∇²W(x̄) from the shell energy, lumped M, the
// generalized eigen-solve, and the modal model that later stages read.
#include "modal/eigen_solve.h"
#include "modal/modal_model.h"
#include "modal/shell_energy.h"

#include <string>

namespace shellsound {

struct ShellModesOptions {
  BendingModel bending = BendingModel::midedge;
  MembraneModel membrane = MembraneModel::cst;
  MassModel mass = MassModel::lumped;
  EigenSolveOptions solve;
};

struct ShellModesReport {
  EigenSolveResult solve;  // vectors moved into the model
  double assembly_seconds = 0;
  int unknowns = 0;
};

// Empty, or a warning for curved shells so thin for their curvature (thickness × the
// area-weighted rms over the edges of the curvature across them ≤ 1.2e-3) that the constant-strain membrane or the
// lumped mass is known to fail the sphere checks at h/R = 1e-3 and 1e-4 (the curved membrane with the
// consistent mass passes both on 20k triangles: docs/validation.md, "Spheres between thin and very thin"
// and docs/validation.md, "Very thin spherical shell"); flat
// shells (curvature × bounding-box diagonal < 1e-2) never get it.
// compute_shell_modes logs it (topology = build_edge_topology(mesh)).
std::string very_thin_shell_warning(const TriMesh& mesh, const EdgeTopology& topology, const Material& material,
                                    const ShellModesOptions& options);

// `closed` is recorded in the model (from the mesh check). Material thickness must be set.
ModalModel compute_shell_modes(const TriMesh& mesh, const Material& material, bool closed,
                               const ShellModesOptions& options, ShellModesReport* report = nullptr);

}  // namespace shellsound
