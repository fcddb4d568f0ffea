#include "acoustics/surface_field.h"

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace shellsound::acoustics {
namespace {

// Closest point on triangle (a, b, c) to p (Ericson, Real-Time Collision Detection, §5.1.5);
// returns barycentric weights.
Eigen::Vector3d closest_barycentric(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                    const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return {1, 0, 0};
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return {0, 1, 0};
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const double v = d1 / (d1 - d3);
    return {1 - v, v, 0};
  }
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return {0, 0, 1};
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const double w = d2 / (d2 - d6);
    return {1 - w, 0, w};
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    return {0, 1 - w, w};
  }
  const double denom = 1.0 / (va + vb + vc);
  const double v = vb * denom, w = vc * denom;
  return {1 - v - w, v, w};
}

}  // namespace

SurfaceLocator::SurfaceLocator(const TriMesh& mesh, std::vector<double> triangle_weight)
    : mesh_(mesh), weight_(std::move(triangle_weight)) {
  const int T = mesh.num_triangles();
  if (weight_.empty()) weight_.assign(size_t(T), 1.0);
  if (int(weight_.size()) != T) throw std::invalid_argument("SurfaceLocator: one weight per triangle");
  normals_.resize(size_t(T));
  double edge_sum = 0;
  for (int t = 0; t < T; ++t) {
    const Eigen::Vector3d a = mesh.vertices.row(mesh.triangles(t, 0)), b = mesh.vertices.row(mesh.triangles(t, 1)),
                          c = mesh.vertices.row(mesh.triangles(t, 2));
    normals_[size_t(t)] = (b - a).cross(c - a).normalized();
    edge_sum += (b - a).norm() + (c - b).norm() + (a - c).norm();
  }
  origin_ = mesh.vertices.colwise().minCoeff().transpose();
  cell_size_ = std::max(2.0 * edge_sum / std::max(3 * T, 1), 1e-12);
  // Each triangle goes into every bucket its bounding box touches.
  for (int t = 0; t < T; ++t) {
    Eigen::Vector3d lo = mesh.vertices.row(mesh.triangles(t, 0)), hi = lo;
    for (int k = 1; k < 3; ++k) {
      lo = lo.cwiseMin(mesh.vertices.row(mesh.triangles(t, k)).transpose());
      hi = hi.cwiseMax(mesh.vertices.row(mesh.triangles(t, k)).transpose());
    }
    const auto c0 = cell_of(lo), c1 = cell_of(hi);
    for (long long i = c0[0]; i <= c1[0]; ++i)
      for (long long j = c0[1]; j <= c1[1]; ++j)
        for (long long k = c0[2]; k <= c1[2]; ++k) buckets_[key({i, j, k})].push_back(t);
  }
}

std::array<long long, 3> SurfaceLocator::cell_of(const Eigen::Vector3d& x) const {
  std::array<long long, 3> c;
  for (int d = 0; d < 3; ++d) c[d] = (long long)std::floor((x[d] - origin_[d]) / cell_size_);
  return c;
}

SurfaceLocator::Hit SurfaceLocator::closest(const Eigen::Vector3d& x) const {
  Hit best;
  best.distance = std::numeric_limits<double>::infinity();
  const auto c = cell_of(x);
  // Search growing shells of buckets until the best distance is certainly within reach.
  for (long long radius = 0; radius < 1000000; ++radius) {
    for (long long i = c[0] - radius; i <= c[0] + radius; ++i)
      for (long long j = c[1] - radius; j <= c[1] + radius; ++j)
        for (long long k = c[2] - radius; k <= c[2] + radius; ++k) {
          if (std::max({std::llabs(i - c[0]), std::llabs(j - c[1]), std::llabs(k - c[2])}) != radius) continue;
          const auto it = buckets_.find(key({i, j, k}));
          if (it == buckets_.end()) continue;
          for (int t : it->second) {
            const Eigen::Vector3d a = mesh_.vertices.row(mesh_.triangles(t, 0)),
                                  b = mesh_.vertices.row(mesh_.triangles(t, 1)),
                                  cc = mesh_.vertices.row(mesh_.triangles(t, 2));
            const Eigen::Vector3d w = closest_barycentric(x, a, b, cc);
            const double d = (w[0] * a + w[1] * b + w[2] * cc - x).norm();
            if (d < best.distance) best = {t, w, d};
          }
        }
    // Every triangle within radius*cell_size of x has been seen.
    if (best.triangle >= 0 && best.distance <= double(radius) * cell_size_) break;
    if (radius > 4 && buckets_.empty()) break;
  }
  return best;
}

double SurfaceLocator::normal_component(const RowMatrixX3d& field, const Eigen::Vector3d& x) const {
  const Hit h = closest(x);
  Eigen::Vector3d phi = Eigen::Vector3d::Zero();
  for (int k = 0; k < 3; ++k) phi += h.barycentric[k] * field.row(mesh_.triangles(h.triangle, k)).transpose();
  return weight_[size_t(h.triangle)] * phi.dot(normals_[size_t(h.triangle)]);
}

Eigen::Vector3d SurfaceLocator::value(const RowMatrixX3d& field, const Eigen::Vector3d& x) const {
  const Hit h = closest(x);
  Eigen::Vector3d phi = Eigen::Vector3d::Zero();
  for (int k = 0; k < 3; ++k) phi += h.barycentric[k] * field.row(mesh_.triangles(h.triangle, k)).transpose();
  return phi;
}

}  // namespace shellsound::acoustics
