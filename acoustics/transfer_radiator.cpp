// What radiates, from its surface, and the wavelength of a mode's data on it (transfer_radiator.h).
#include "acoustics/transfer_radiator.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <vector>

namespace shellsound::acoustics {

double modal_surface_wavelength(const TriMesh& mesh, const RowMatrixX3d& shape) {
  RowMatrixX3d vertex_normal = RowMatrixX3d::Zero(mesh.num_vertices(), 3);
  for (int t = 0; t < mesh.num_triangles(); ++t) {
    const Eigen::Vector3d a = mesh.vertices.row(mesh.triangles(t, 0)), b = mesh.vertices.row(mesh.triangles(t, 1)),
                          d = mesh.vertices.row(mesh.triangles(t, 2));
    const Eigen::RowVector3d n = (b - a).cross(d - a).transpose();  // |n| = 2 × area
    for (int c = 0; c < 3; ++c) vertex_normal.row(mesh.triangles(t, c)) += n;
  }
  Eigen::VectorXd w(mesh.num_vertices());
  for (int v = 0; v < mesh.num_vertices(); ++v) {
    const double len = vertex_normal.row(v).norm();
    w[v] = len > 0 ? shape.row(v).dot(vertex_normal.row(v)) / len : 0.0;
  }
  double gradient = 0, value = 0;
  for (int t = 0; t < mesh.num_triangles(); ++t) {
    const int i = mesh.triangles(t, 0), j = mesh.triangles(t, 1), k = mesh.triangles(t, 2);
    const Eigen::Vector3d a = mesh.vertices.row(i), b = mesh.vertices.row(j), d = mesh.vertices.row(k);
    const Eigen::Vector3d n = (b - a).cross(d - a);
    const double area = 0.5 * n.norm();
    if (!(area > 0)) continue;
    // ∇w of the P1 interpolant: Σ w_v (n̂ × e_v)/(2A), e_v the edge opposite v.
    const Eigen::Vector3d nh = n.normalized();
    const Eigen::Vector3d g = (w[i] * nh.cross(d - b) + w[j] * nh.cross(a - d) + w[k] * nh.cross(b - a)) / (2 * area);
    gradient += area * g.squaredNorm();
    // ∫ w² over the triangle (P1): A/6 (w_i² + w_j² + w_k² + w_i w_j + w_j w_k + w_k w_i).
    value += area / 6 * (w[i] * w[i] + w[j] * w[j] + w[k] * w[k] + w[i] * w[j] + w[j] * w[k] + w[k] * w[i]);
  }
  if (!(value > 0)) return 0.0;
  if (!(gradient > 0)) return HUGE_VAL;
  return 2 * M_PI / std::sqrt(gradient / value);
}

Radiator make_radiator(const TriMesh& surface) {
  Radiator r;
  r.surface = surface;
  // Only the vertices the triangles use: a solid's file also holds its interior FE vertices.
  std::vector<char> used(size_t(surface.num_vertices()), 0);
  for (int t = 0; t < surface.num_triangles(); ++t)
    for (int c = 0; c < 3; ++c) used[size_t(surface.triangles(t, c))] = 1;
  const BoundingSphere sphere = bounding_sphere(surface);
  r.center = sphere.center;
  r.bounding_radius = sphere.radius;
  const int count = int(std::count(used.begin(), used.end(), char(1)));
  double mean = 0;
  for (int v = 0; v < surface.num_vertices(); ++v)
    if (used[size_t(v)]) mean += (surface.vertices.row(v).transpose() - r.center).norm() / count;
  double spread = 0;
  for (int v = 0; v < surface.num_vertices(); ++v)
    if (used[size_t(v)]) spread = std::max(spread, std::abs((surface.vertices.row(v).transpose() - r.center).norm() - mean));
  r.open_screen = build_edge_topology(surface).num_boundary_edges > 0;
  if (spread <= 5e-3 * mean && !r.open_screen) r.sphere_radius = mean;
  return r;
}

}  // namespace shellsound::acoustics
