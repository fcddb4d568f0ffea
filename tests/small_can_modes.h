#pragma once
// The small steel can of the nonlinear-shell tests: radius 0.04 m, height 0.08 m, open top,
// wall 0.5 mm (the bending–stretching coupling of a curved shell, boundary edges at the rim, a
// crease at the bottom), meshed with about `triangles` triangles, its first `modes` elastic modes.
#include <algorithm>
#include <cmath>

#include "meshes/generators.h"
#include "modal/material.h"
#include "modal/shell_modes.h"
#include "synthesis/object_dynamics.h"

namespace shellsound::testing_helpers {

inline ModalModel small_can_modes(int triangles, int modes) {
  MeshSize size;
  size.triangles = triangles;
  const TriMesh mesh = make_can(0.04, 0.08, size);
  Material steel = load_material("steel");
  steel.thickness = 5e-4;
  ShellModesOptions opt;
  opt.solve.num_modes = modes;
  opt.solve.progress = false;
  return compute_shell_modes(mesh, steel, false, opt);
}

// Peak vertex deflection of the linear response to modal impulse J, bounded by Σ_i |φ_i(v)| |J_i|/ω_i.
inline double linear_peak_deflection(const ModalModel& m, const Eigen::VectorXd& J) {
  double peak = 0;
  for (int v = 0; v < m.mesh.num_vertices(); ++v) {
    Eigen::Vector3d u = Eigen::Vector3d::Zero();
    for (int i = 0; i < m.num_modes(); ++i) u += m.shapes[size_t(i)].row(v).transpose() * std::abs(J[i]) / std::sqrt(m.eigenvalues[i]);
    peak = std::max(peak, u.norm());
  }
  return peak;
}

// An inward radial impulse at `vertex` (default: the vertex nearest the middle of the small can's
// wall, z = 0.04 m, y = 0), scaled so that the linear peak deflection is `deflection`: it
// excites most of the can's modes.
inline ModalImpulse wall_strike(const ModalModel& m, double deflection, int vertex = -1) {
  if (vertex < 0) {
    double best = 1e9;
    for (int v = 0; v < m.mesh.num_vertices(); ++v) {
      const Eigen::Vector3d x = m.mesh.vertices.row(v);
      const double d = std::abs(x.z() - 0.04) + std::abs(std::hypot(x.x(), x.y()) - 0.04) + std::abs(x.y());
      if (d < best) best = d, vertex = v;
    }
  }
  const Eigen::Vector3d x = m.mesh.vertices.row(vertex);
  ModalImpulse j = modal_impulse(m, vertex, -Eigen::Vector3d(x.x(), x.y(), 0).normalized(), 0.0);
  j.modal *= deflection / linear_peak_deflection(m, j.modal);
  return j;
}

}  // namespace shellsound::testing_helpers
