#include "acoustics/open_shell_surrogate.h"

#include <Eigen/Geometry>

#include "common/error.h"

namespace shellsound::acoustics {

ThickenedShell thicken_open_shell(const TriMesh& mid, double thickness) {
  if (!(thickness > 0))
    throw InputError("surrogate thickness must be positive", "give a thickness of a few mm or less");
  const EdgeTopology topo = build_edge_topology(mid);
  if (topo.num_boundary_edges == 0)
    throw InputError("the surface is closed: there is no open shell to thicken", "transfer it as a closed body");
  const int N = mid.num_vertices(), T = mid.num_triangles();
  // Area-weighted vertex normals of the (consistently oriented) mid-surface.
  RowMatrixX3d normal = RowMatrixX3d::Zero(N, 3);
  for (int t = 0; t < T; ++t) {
    const Eigen::Vector3d a = mid.vertices.row(mid.triangles(t, 0)), b = mid.vertices.row(mid.triangles(t, 1)),
                          c = mid.vertices.row(mid.triangles(t, 2));
    const Eigen::Vector3d area_normal = 0.5 * (b - a).cross(c - a);
    for (int k = 0; k < 3; ++k) normal.row(mid.triangles(t, k)) += area_normal.transpose();
  }
  ThickenedShell s;
  s.surface.vertices.resize(2 * N, 3);
  s.source_vertex.resize(size_t(2 * N));
  for (int v = 0; v < N; ++v) {
    const Eigen::RowVector3d n = normal.row(v).normalized();
    s.surface.vertices.row(v) = mid.vertices.row(v) + 0.5 * thickness * n;      // the face the normals point to
    s.surface.vertices.row(N + v) = mid.vertices.row(v) - 0.5 * thickness * n;  // the other face
    s.source_vertex[size_t(v)] = s.source_vertex[size_t(N + v)] = v;
  }
  std::vector<Eigen::Vector3i> tris;
  auto area = [&](const Eigen::Vector3i& f) {
    const Eigen::Vector3d a = s.surface.vertices.row(f[0]), b = s.surface.vertices.row(f[1]),
                          c = s.surface.vertices.row(f[2]);
    return 0.5 * (b - a).cross(c - a).norm();
  };
  for (int t = 0; t < T; ++t) {
    const Eigen::Vector3i f = mid.triangles.row(t);
    const Eigen::Vector3d a = mid.vertices.row(f[0]), b = mid.vertices.row(f[1]), c = mid.vertices.row(f[2]);
    const double mid_area = 0.5 * (b - a).cross(c - a).norm();
    tris.emplace_back(f[0], f[1], f[2]);              // outer face keeps the orientation
    tris.emplace_back(N + f[0], N + f[2], N + f[1]);  // inner face reversed
    s.flux_scale.push_back(mid_area / area(tris[tris.size() - 2]));
    s.flux_scale.push_back(mid_area / area(tris.back()));
  }
  // Rim: a boundary edge runs i -> j in its triangle; the quad (i, j) outer to (j, i) inner closes it.
  for (const auto& e : topo.edges) {
    if (e.tri[1] >= 0) continue;
    const int t = e.tri[0], local = e.local[0];
    const int i = mid.triangles(t, (local + 1) % 3), j = mid.triangles(t, (local + 2) % 3);
    tris.emplace_back(j, i, N + i);
    tris.emplace_back(j, N + i, N + j);
    s.flux_scale.push_back(0.0);
    s.flux_scale.push_back(0.0);
  }
  s.surface.triangles.resize(int(tris.size()), 3);
  for (size_t t = 0; t < tris.size(); ++t) s.surface.triangles.row(int(t)) = tris[t].transpose();
  if (signed_volume(s.surface) < 0)  // normals pointed inward: flip every triangle
    for (int t = 0; t < s.surface.num_triangles(); ++t) std::swap(s.surface.triangles(t, 1), s.surface.triangles(t, 2));
  return s;
}

}  // namespace shellsound::acoustics
