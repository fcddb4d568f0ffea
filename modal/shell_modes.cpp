#include "modal/shell_modes.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "common/log.h"

namespace shellsound {

namespace {

// The area-weighted rms over the interior, non-crease edges of the normal curvature across each
// edge, κ_e = 1.5 θ_e ℓ_e / (Ā_T + Ā_F) (θ_e the dihedral angle; 1/R on a sphere of
// near-equilateral triangles, 0 on a plate; on a cylinder 1/R across the axial edges and 0 across
// the circumferential ones), weighted by Ā_T + Ā_F; 0 without such edges. Area-weighted, so that
// a mesh graded at a flat part (the can's bottom edge) does not decide it.
double rms_edge_curvature(const TriMesh& mesh, const EdgeTopology& topo) {
  auto row = [&](int v) { return Eigen::Vector3d(mesh.vertices.row(v).transpose()); };
  double sum = 0, weight = 0;
  for (const auto& e : topo.edges) {
    if (e.tri[1] < 0) continue;
    Eigen::Vector3d n[2];
    double area = 0;
    for (int s = 0; s < 2; ++s) {
      const int t = e.tri[s];
      const Eigen::Vector3d c = (row(mesh.triangles(t, 1)) - row(mesh.triangles(t, 0)))
                                    .cross(row(mesh.triangles(t, 2)) - row(mesh.triangles(t, 0)));
      area += 0.5 * c.norm();
      n[s] = c.normalized();
    }
    const double theta = std::acos(std::clamp(n[0].dot(n[1]), -1.0, 1.0));
    if (theta > kCreaseAngle || area <= 0) continue;
    const double kappa = 1.5 * theta * (row(e.v1) - row(e.v0)).norm() / area;
    sum += area * kappa * kappa;
    weight += area;
  }
  return weight > 0 ? std::sqrt(sum / weight) : 0.0;
}

}  // namespace

std::string very_thin_shell_warning(const TriMesh& mesh, const EdgeTopology& topology, const Material& material,
                                    const ShellModesOptions& options) {
  if (options.membrane == MembraneModel::curved && options.mass == MassModel::consistent) return "";
  const double kappa = rms_edge_curvature(mesh, topology);
  const double h_kappa = material.thickness * kappa;
  if (kappa * bounding_box_diagonal(mesh) < 1e-2 || h_kappa > 1.2e-3) return "";
  char text[512];
  std::snprintf(text, sizeof text,
                "very thin curved shell (thickness x rms curvature = %.2g): with the %s membrane and the %s mass, "
                "mesh-scale modes can mix into or fall among the low ones (free spheres at h/R = 1e-3 and 1e-4 fail "
                "the sphere checks so); with --membrane curved --mass consistent they pass on 20k triangles",
                h_kappa, to_string(options.membrane).c_str(), to_string(options.mass).c_str());
  return text;
}

ModalModel compute_shell_modes(const TriMesh& mesh, const Material& material, bool closed,
                               const ShellModesOptions& options, ShellModesReport* report) {
  const double t0 = wall_seconds();
  const ShellEnergy energy(mesh, material, options.bending, options.membrane);
  if (const std::string warning = very_thin_shell_warning(mesh, energy.topology(), material, options);
      !warning.empty())
    spdlog::warn("{}", warning);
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
