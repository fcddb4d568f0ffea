#pragma once
// Linear modal analysis of a thin shell: K = ∇²W(x̄) from the shell energy, lumped M, the
// generalized eigen-solve, and the modal model that later stages read.
#include "modal/eigen_solve.h"
#include "modal/modal_model.h"
#include "modal/shell_energy.h"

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

// `closed` is recorded in the model (from the mesh check). Material thickness must be set.
ModalModel compute_shell_modes(const TriMesh& mesh, const Material& material, bool closed,
                               const ShellModesOptions& options, ShellModesReport* report = nullptr);

}  // namespace shellsound
