#include "synthesis/nonlinear/reduced_forces.h"

#include <string>

#include "common/error.h"
#include "synthesis/nonlinear/element_kernel.h"

namespace shellsound {

ReducedBasis modal_basis(const ModalModel& model, int num_modes) {
  require_midedge_shell(model);
  const int r_all = model.num_modes();
  if (num_modes > r_all)
    throw InputError("--modes " + std::to_string(num_modes) + ": the modal model has only " + std::to_string(r_all) +
                         " modes",
                     "ask for at most " + std::to_string(r_all) + " modes, or recompute the model with more");
  const int r = num_modes <= 0 ? r_all : num_modes;
  const int N = model.mesh.num_vertices();
  const int E = int(model.edge_angles.cols());
  ReducedBasis b;
  b.U.resize(3 * N + E, r);
  b.eigenvalues = model.eigenvalues.head(r);
  b.mode_index.resize(size_t(r));
  for (int j = 0; j < r; ++j) {
    const RowMatrixX3d& s = model.shapes[size_t(j)];
    for (int v = 0; v < N; ++v)
      for (int c = 0; c < 3; ++c) b.U(3 * v + c, j) = s(v, c);
    b.U.col(j).tail(E) = model.edge_angles.row(j).transpose();
    b.mode_index[size_t(j)] = j;
  }
  return b;
}

}  // namespace shellsound
