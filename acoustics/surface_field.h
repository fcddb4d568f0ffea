#pragma once
// Neumann data of a mode where the acoustic mesh needs it: the modal displacement φ, linear
// on each triangle of the modal model's mesh, evaluated at the closest point of the surface,
// dotted with that triangle's unit normal (outward for closed bodies, docs/theory.md §0).
#include <Eigen/Core>
#include <unordered_map>
#include <vector>

#include "meshes/tri_mesh.h"

namespace shellsound::acoustics {

class SurfaceLocator {
 public:
  // `triangle_weight` (one per triangle, default 1) multiplies normal_component on that triangle.
  explicit SurfaceLocator(const TriMesh& mesh, std::vector<double> triangle_weight = {});
  struct Hit {
    int triangle = -1;
    Eigen::Vector3d barycentric;  // weights of the triangle's vertices 0, 1, 2
    double distance = 0;
  };
  // Closest point of the surface to x (exact search over the triangles near x).
  Hit closest(const Eigen::Vector3d& x) const;
  const Eigen::Vector3d& normal(int triangle) const { return normals_[size_t(triangle)]; }
  // w_t φ(x)·n at the closest point, for a vertex field φ [N,3].
  double normal_component(const RowMatrixX3d& field, const Eigen::Vector3d& x) const;
  // φ(x) at the closest point (barycentric interpolation of the vertex field; no weight).
  Eigen::Vector3d value(const RowMatrixX3d& field, const Eigen::Vector3d& x) const;

 private:
  std::array<long long, 3> cell_of(const Eigen::Vector3d& x) const;
  long long key(const std::array<long long, 3>& c) const { return (c[0] * 73856093LL) ^ (c[1] * 19349663LL) ^ (c[2] * 83492791LL); }
  const TriMesh& mesh_;
  std::vector<Eigen::Vector3d> normals_;
  std::vector<double> weight_;
  Eigen::Vector3d origin_;
  double cell_size_ = 1;
  std::unordered_map<long long, std::vector<int>> buckets_;
};

}  // namespace shellsound::acoustics
