#include "modal/shell_modes.h"

#include "common/log.h"

namespace shellsound {

ModalModel compute_shell_modes(const TriMesh& mesh, const Material& material, bool closed,
                               const ShellModesOptions& options, ShellModesReport* report) {
  const double t0 = wall_seconds();
  const ShellEnergy energy(mesh, material, options.bending, options.membrane);
  const Eigen::SparseMatrix<double> K = energy.rest_stiffness();
  const Eigen::SparseMatrix<double> m = energy.mass_matrix(options.mass);
  const double assembly_seconds = wall_seconds() - t0;
  spdlog::info("shell model: {} vertices, {} triangles, {} unknowns, {} membrane, {} bending; assembled in {:.2f} s",
               mesh.num_vertices(), mesh.num_triangles(), energy.num_dofs(), to_string(options.membrane),
               to_string(options.bending), assembly_seconds);

  EigenSolveResult solved = solve_generalized_modes(K, m, energy.rigid_motions(), options.solve);

  ModalModel model;
  model.mesh = mesh;
  model.material = material;
  model.kind = "shell";
  model.closed = closed;
  model.bending_model = to_string(options.bending);
  model.mass_model = to_string(options.mass);
  // Written only when it is not the default, so that files stay what other programs write.
  if (options.membrane != MembraneModel::cst) model.membrane_model = to_string(options.membrane);
  model.rigid_modes_removed = solved.rigid_modes_removed;
  model.eigenvalues = solved.eigenvalues;
  model.residuals = solved.residuals;
  const int r = int(solved.eigenvalues.size()), N = mesh.num_vertices();
  model.shapes.resize(r);
  const bool has_angles = options.bending == BendingModel::midedge;
  if (has_angles) model.edge_angles.resize(r, energy.num_edges());
  for (int i = 0; i < r; ++i) {
    model.shapes[i].resize(N, 3);
    for (int v = 0; v < N; ++v)
      for (int c = 0; c < 3; ++c) model.shapes[i](v, c) = solved.vectors(3 * v + c, i);
    if (has_angles) model.edge_angles.row(i) = solved.vectors.col(i).tail(energy.num_edges()).transpose();
  }
  if (report) {
    report->assembly_seconds = assembly_seconds;
    report->unknowns = energy.num_dofs();
    solved.vectors.resize(0, 0);
    report->solve = std::move(solved);
  }
  return model;
}

}  // namespace shellsound
