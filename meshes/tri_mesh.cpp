#include "meshes/tri_mesh.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numeric>
#include <unordered_map>
#include <vector>
#include <string>

#include "common/error.h"

namespace shellsound {

EdgeTopology build_edge_topology(const TriMesh& mesh) {
  // Every triangle contributes three half-edges; sorting them by their undirected key groups
  // each edge's triangles together in O(T log T) without a hash map.
  struct HalfEdge {
    int a, b, tri, local;  // a < b; local = vertex of `tri` opposite this edge
  };
  const int T = mesh.num_triangles();
  std::vector<HalfEdge> half(3 * size_t(T));
  for (int t = 0; t < T; ++t)
    for (int i = 0; i < 3; ++i) {
      const int u = mesh.triangles(t, (i + 1) % 3), w = mesh.triangles(t, (i + 2) % 3);
      half[3 * size_t(t) + i] = {std::min(u, w), std::max(u, w), t, i};
    }
  std::sort(half.begin(), half.end(), [](const HalfEdge& x, const HalfEdge& y) {
    return x.a != y.a ? x.a < y.a : x.b != y.b ? x.b < y.b : x.tri < y.tri;
  });

  EdgeTopology topo;
  topo.triangle_edges.assign(size_t(T), {-1, -1, -1});
  topo.edges.reserve(half.size() / 2 + 1);
  for (size_t k = 0; k < half.size();) {
    size_t end = k + 1;
    while (end < half.size() && half[end].a == half[k].a && half[end].b == half[k].b) ++end;
    if (end - k > 2)
      throw InputError("mesh: edge between vertices " + std::to_string(half[k].a) + " and " +
                           std::to_string(half[k].b) + " is shared by " + std::to_string(end - k) +
                           " triangles (non-manifold)",
                       "repair the mesh so that every edge borders at most two triangles");
    EdgeTopology::Edge e{half[k].a, half[k].b, {half[k].tri, -1}, {half[k].local, -1}};
    if (end - k == 2) {
      e.tri[1] = half[k + 1].tri;
      e.local[1] = half[k + 1].local;
    } else {
      ++topo.num_boundary_edges;
    }
    const int id = int(topo.edges.size());
    for (size_t j = k; j < end; ++j) topo.triangle_edges[size_t(half[j].tri)][size_t(half[j].local)] = id;
    topo.edges.push_back(e);
    k = end;
  }
  return topo;
}

double mean_edge_length(const TriMesh& mesh, const EdgeTopology& topo) {
  double sum = 0;
  for (const auto& e : topo.edges) sum += (mesh.vertices.row(e.v0) - mesh.vertices.row(e.v1)).norm();
  return topo.edges.empty() ? 0.0 : sum / double(topo.edges.size());
}

double surface_area(const TriMesh& mesh) {
  double area = 0;
  for (int t = 0; t < mesh.num_triangles(); ++t) {
    const Eigen::Vector3d a = mesh.vertices.row(mesh.triangles(t, 0));
    const Eigen::Vector3d b = mesh.vertices.row(mesh.triangles(t, 1));
    const Eigen::Vector3d c = mesh.vertices.row(mesh.triangles(t, 2));
    area += 0.5 * (b - a).cross(c - a).norm();
  }
  return area;
}

double signed_volume(const TriMesh& mesh) {
  // Divergence theorem: V = (1/6) Σ a·(b×c). Taken about the bounding-box centre so that a
  // mesh far from the origin does not lose digits to cancellation.
  if (mesh.num_vertices() == 0) return 0;
  const Eigen::RowVector3d centre =
      0.5 * (mesh.vertices.colwise().minCoeff() + mesh.vertices.colwise().maxCoeff());
  double six_volume = 0;
  for (int t = 0; t < mesh.num_triangles(); ++t) {
    const Eigen::Vector3d a = mesh.vertices.row(mesh.triangles(t, 0)) - centre;
    const Eigen::Vector3d b = mesh.vertices.row(mesh.triangles(t, 1)) - centre;
    const Eigen::Vector3d c = mesh.vertices.row(mesh.triangles(t, 2)) - centre;
    six_volume += a.dot(b.cross(c));
  }
  return six_volume / 6.0;
}

double bounding_box_diagonal(const TriMesh& mesh) {
  if (mesh.num_vertices() == 0) return 0;
  return (mesh.vertices.colwise().maxCoeff() - mesh.vertices.colwise().minCoeff()).norm();
}

std::vector<int> triangle_components(const TriMesh& m, int* count) {
  std::vector<int> parent(size_t(m.num_vertices()));
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int v) {
    while (parent[size_t(v)] != v) v = parent[size_t(v)] = parent[size_t(parent[size_t(v)])];
    return v;
  };
  for (int t = 0; t < m.num_triangles(); ++t)
    for (int i = 1; i < 3; ++i) parent[size_t(find(m.triangles(t, i)))] = find(m.triangles(t, 0));
  std::unordered_map<int, int> id;
  std::vector<int> comp(size_t(m.num_triangles()));
  for (int t = 0; t < m.num_triangles(); ++t) {
    const int root = find(m.triangles(t, 0));
    auto it = id.emplace(root, int(id.size())).first;
    comp[size_t(t)] = it->second;
  }
  *count = int(id.size());
  return comp;
}

namespace {
std::vector<char> referenced_vertices(const TriMesh& mesh) {
  std::vector<char> used(size_t(mesh.num_vertices()), 0);
  for (int t = 0; t < mesh.num_triangles(); ++t)
    for (int c = 0; c < 3; ++c) used[size_t(mesh.triangles(t, c))] = 1;
  return used;
}
}  // namespace

BoundingSphere bounding_sphere(const TriMesh& mesh) {
  const std::vector<char> used = referenced_vertices(mesh);
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(HUGE_VAL), hi = -lo;
  for (int v = 0; v < mesh.num_vertices(); ++v)
    if (used[size_t(v)]) lo = lo.cwiseMin(mesh.vertices.row(v).transpose()), hi = hi.cwiseMax(mesh.vertices.row(v).transpose());
  BoundingSphere s;
  s.center = 0.5 * (lo + hi);
  for (int v = 0; v < mesh.num_vertices(); ++v)
    if (used[size_t(v)]) s.radius = std::max(s.radius, (mesh.vertices.row(v).transpose() - s.center).norm());
  return s;
}

int nearest_vertex(const TriMesh& mesh, const Eigen::Vector3d& x) {
  const std::vector<char> used = referenced_vertices(mesh);
  int best = -1;
  double best_d2 = HUGE_VAL;
  for (int v = 0; v < mesh.num_vertices(); ++v) {
    if (!used[size_t(v)]) continue;
    const double d2 = (mesh.vertices.row(v).transpose() - x).squaredNorm();
    if (d2 < best_d2) best_d2 = d2, best = v;
  }
  return best;
}

}  // namespace shellsound
