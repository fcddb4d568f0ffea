#include "meshes/tetrahedralize.h"

#include <Eigen/Geometry>
#include <gmsh.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <queue>
#include <utility>
#include <sstream>
#include <unordered_map>

#include "common/format.h"
#include "meshes/gmsh_surface.h"
#include "common/error.h"
#include "meshes/mesh_io.h"

namespace shellsound {

TriMesh TetMesh::surface() const {
  TriMesh m;
  m.vertices = vertices.topRows(num_surface_vertices);
  m.triangles = surface_triangles;
  return m;
}

namespace {

double now_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

Eigen::Vector3d vtx(const TriMesh& m, int v) { return m.vertices.row(v).transpose(); }

// Möller–Trumbore: the ray parameter t of the hit of o + t d with triangle (a, b, c), or +inf.
double ray_triangle(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& a,
                    const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d e1 = b - a, e2 = c - a, p = d.cross(e2);
  const double det = e1.dot(p);
  if (std::abs(det) < 1e-300) return std::numeric_limits<double>::infinity();
  const Eigen::Vector3d s = o - a;
  const double u = s.dot(p) / det;
  if (u < 0 || u > 1) return std::numeric_limits<double>::infinity();
  const Eigen::Vector3d q = s.cross(e1);
  const double v = d.dot(q) / det;
  if (v < 0 || u + v > 1) return std::numeric_limits<double>::infinity();
  const double t = e2.dot(q) / det;
  return t > 0 ? t : std::numeric_limits<double>::infinity();
}

// Whether x lies inside the closed triangles `tris` of m: parity of the crossings of a ray in a
// direction chosen not to be aligned with mesh features.
bool inside(const TriMesh& m, const std::vector<int>& tris, const Eigen::Vector3d& x) {
  const Eigen::Vector3d d = Eigen::Vector3d(0.5377, 0.3112, 0.7834).normalized();
  int crossings = 0;
  for (int t : tris)
    if (std::isfinite(ray_triangle(x, d, vtx(m, m.triangles(t, 0)), vtx(m, m.triangles(t, 1)), vtx(m, m.triangles(t, 2)))))
      ++crossings;
  return crossings % 2 == 1;
}

using FaceKey = std::array<int, 3>;
FaceKey sorted_key(int a, int b, int c) {
  FaceKey k{a, b, c};
  std::sort(k.begin(), k.end());
  return k;
}

struct CoordHash {
  size_t operator()(const std::array<double, 3>& k) const {
    const std::hash<double> h;
    return h(k[0]) ^ (h(k[1]) * 31) ^ (h(k[2]) * 1000003);
  }
};


}  // namespace

std::pair<int, int> find_self_intersection(const TriMesh& m) {
  const int T = m.num_triangles();
  std::vector<Eigen::Vector3d> lo(static_cast<size_t>(T)), hi(static_cast<size_t>(T));
  for (int t = 0; t < T; ++t) {
    const Eigen::Vector3d a = vtx(m, m.triangles(t, 0)), b = vtx(m, m.triangles(t, 1)), c = vtx(m, m.triangles(t, 2));
    lo[size_t(t)] = a.cwiseMin(b).cwiseMin(c);
    hi[size_t(t)] = a.cwiseMax(b).cwiseMax(c);
  }
  const double diag = bounding_box_diagonal(m), eps = 1e-12 * diag;
  // Whether segment p -> q meets triangle t (closed: touching counts), t sharing no vertex with it.
  auto segment_hits = [&](const Eigen::Vector3d& p, const Eigen::Vector3d& q, int t) {
    const Eigen::Vector3d a = vtx(m, m.triangles(t, 0)), b = vtx(m, m.triangles(t, 1)), c = vtx(m, m.triangles(t, 2));
    const Eigen::Vector3d d = q - p, e1 = b - a, e2 = c - a, h = d.cross(e2);
    const double det = e1.dot(h);
    if (std::abs(det) < 1e-30 * d.norm() * e1.norm() * e2.norm()) return false;  // parallel: coplanar pairs are decided apart
    const Eigen::Vector3d s = p - a;
    const double u = s.dot(h) / det, tol = 1e-12;
    if (u < -tol || u > 1 + tol) return false;
    const Eigen::Vector3d k = s.cross(e1);
    const double v = d.dot(k) / det;
    if (v < -tol || u + v > 1 + tol) return false;
    const double r = e2.dot(k) / det;
    return r >= -tol && r <= 1 + tol;
  };
  // Coplanar pairs: edge-against-triangle tests see nothing (every edge is parallel to the
  // other plane), so they are decided in the common plane.
  auto normal_of = [&](int t) {
    const Eigen::Vector3d a = vtx(m, m.triangles(t, 0));
    return (vtx(m, m.triangles(t, 1)) - a).cross(vtx(m, m.triangles(t, 2)) - a);
  };
  auto coplanar = [&](int ta, int tb) {
    const Eigen::Vector3d n = normal_of(ta).normalized(), a = vtx(m, m.triangles(ta, 0));
    for (int i = 0; i < 3; ++i)
      if (std::abs(n.dot(vtx(m, m.triangles(tb, i)) - a)) > 1e-9 * diag) return false;
    return true;
  };
  // 2-D helpers in the plane of normal n: orient(p, q, r) > 0 when p, q, r turn counter-clockwise.
  auto orient = [](const Eigen::Vector3d& n, const Eigen::Vector3d& p, const Eigen::Vector3d& q, const Eigen::Vector3d& r) {
    return n.dot((q - p).cross(r - p));
  };
  // Whether two coplanar triangles with no shared vertex overlap (interiors or edges meet).
  auto coplanar_overlap = [&](int ta, int tb) {
    const Eigen::Vector3d n = normal_of(ta).normalized();
    Eigen::Vector3d A[3], B[3];
    for (int i = 0; i < 3; ++i) A[i] = vtx(m, m.triangles(ta, i)), B[i] = vtx(m, m.triangles(tb, i));
    const double scale = 1e-12 * diag * diag;
    auto segments_cross = [&](const Eigen::Vector3d& p, const Eigen::Vector3d& q, const Eigen::Vector3d& r,
                              const Eigen::Vector3d& u) {
      const double d1 = orient(n, p, q, r), d2 = orient(n, p, q, u), d3 = orient(n, r, u, p), d4 = orient(n, r, u, q);
      return ((d1 > scale && d2 < -scale) || (d1 < -scale && d2 > scale)) &&
             ((d3 > scale && d4 < -scale) || (d3 < -scale && d4 > scale));
    };
    auto inside = [&](const Eigen::Vector3d& x, const Eigen::Vector3d* tri) {
      const double s0 = orient(n, tri[0], tri[1], x), s1 = orient(n, tri[1], tri[2], x), s2 = orient(n, tri[2], tri[0], x);
      return (s0 > scale && s1 > scale && s2 > scale) || (s0 < -scale && s1 < -scale && s2 < -scale);
    };
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        if (segments_cross(A[i], A[(i + 1) % 3], B[j], B[(j + 1) % 3])) return true;
    return inside(A[0], B) || inside(B[0], A);
  };
  // Two triangles sharing exactly vertex v (a fold through it): they meet beyond v when some
  // direction from v enters both. Coplanar: their angular sectors at v overlap. Otherwise the
  // only candidates are ±(n_a × n_b), the line common to both planes.
  auto fold_through_vertex = [&](int ta, int tb, int v) {
    auto sector = [&](int t, Eigen::Vector3d& e1, Eigen::Vector3d& e2) {
      int k = 0;
      while (m.triangles(t, k) != v) ++k;
      const Eigen::Vector3d x = vtx(m, v);
      e1 = vtx(m, m.triangles(t, (k + 1) % 3)) - x;
      e2 = vtx(m, m.triangles(t, (k + 2) % 3)) - x;
    };
    Eigen::Vector3d a1, a2, b1, b2;
    sector(ta, a1, a2);
    sector(tb, b1, b2);
    const Eigen::Vector3d na = a1.cross(a2), nb = b1.cross(b2);
    // d strictly inside the sector (e1, e2) of normal n (the sector's angle is below π).
    auto within = [](const Eigen::Vector3d& n, const Eigen::Vector3d& e1, const Eigen::Vector3d& e2, const Eigen::Vector3d& d) {
      const double tol = 1e-9 * n.norm() * d.norm();
      return n.dot(e1.cross(d)) > tol && n.dot(d.cross(e2)) > tol;
    };
    const Eigen::Vector3d line = na.normalized().cross(nb.normalized());
    if (line.norm() < 1e-6) {  // coplanar (or nearly): compare sectors in the plane
      if (na.dot(nb) < 0) {    // opposite orientation in the same plane: compare with b's edges swapped
        std::swap(b1, b2);
      }
      return within(na, a1, a2, b1) || within(na, a1, a2, b2) || within(na, b1, b2, a1) || within(na, b1, b2, a2) ||
             within(na, a1, a2, (b1.normalized() + b2.normalized()));
    }
    for (const Eigen::Vector3d& d : {line, Eigen::Vector3d(-line)})
      if (within(na, a1, a2, d) && within(nb, b1, b2, d)) return true;
    return false;
  };
  // Two triangles sharing an edge fold onto each other only when they are coplanar with their
  // opposite vertices on the same side of the edge.
  auto fold_over_edge = [&](int ta, int tb, int u, int w) {
    if (!coplanar(ta, tb)) return false;
    auto opposite = [&](int t) {
      for (int k = 0; k < 3; ++k)
        if (m.triangles(t, k) != u && m.triangles(t, k) != w) return vtx(m, m.triangles(t, k));
      return vtx(m, u);
    };
    const Eigen::Vector3d n = normal_of(ta).normalized(), p = vtx(m, u), q = vtx(m, w);
    return orient(n, p, q, opposite(ta)) * orient(n, p, q, opposite(tb)) > 0;
  };
  // Sweep along x over the triangles' boxes.
  std::vector<int> order(static_cast<size_t>(T));
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return lo[size_t(a)].x() < lo[size_t(b)].x(); });
  for (size_t i = 0; i < order.size(); ++i) {
    const int ta = order[i];
    for (size_t j = i + 1; j < order.size() && lo[size_t(order[j])].x() <= hi[size_t(ta)].x() + eps; ++j) {
      const int tb = order[j];
      if ((lo[size_t(tb)].array() > hi[size_t(ta)].array() + eps).any() || (lo[size_t(ta)].array() > hi[size_t(tb)].array() + eps).any())
        continue;
      std::vector<int> shared;
      for (int x = 0; x < 3; ++x)
        for (int y = 0; y < 3; ++y)
          if (m.triangles(ta, x) == m.triangles(tb, y)) shared.push_back(m.triangles(ta, x));
      if (shared.size() == 1) {
        if (fold_through_vertex(ta, tb, shared[0])) return {ta, tb};
        continue;
      }
      if (shared.size() == 2) {
        if (fold_over_edge(ta, tb, shared[0], shared[1])) return {ta, tb};
        continue;
      }
      if (shared.size() == 3) return {ta, tb};  // the same triangle twice
      if (coplanar(ta, tb)) {
        if (coplanar_overlap(ta, tb)) return {ta, tb};
        continue;
      }
      for (int pass = 0; pass < 2; ++pass) {
        const int s = pass ? tb : ta, t = pass ? ta : tb;
        for (int e = 0; e < 3; ++e)
          if (segment_hits(vtx(m, m.triangles(s, e)), vtx(m, m.triangles(s, (e + 1) % 3)), t)) return {ta, tb};
      }
    }
  }
  return {-1, -1};
}

std::vector<double> ray_wall_thickness(const TriMesh& m) {
  const int N = m.num_vertices(), T = m.num_triangles();
  std::vector<std::vector<int>> incident(static_cast<size_t>(N));
  std::vector<Eigen::Vector3d> normal(static_cast<size_t>(T));
  std::vector<Eigen::Vector3d> lo(static_cast<size_t>(T)), hi(static_cast<size_t>(T));
  for (int t = 0; t < T; ++t) {
    const Eigen::Vector3d a = vtx(m, m.triangles(t, 0)), b = vtx(m, m.triangles(t, 1)), c = vtx(m, m.triangles(t, 2));
    normal[size_t(t)] = (b - a).cross(c - a).normalized();
    lo[size_t(t)] = a.cwiseMin(b).cwiseMin(c);
    hi[size_t(t)] = a.cwiseMax(b).cwiseMax(c);
    for (int i = 0; i < 3; ++i) incident[size_t(m.triangles(t, i))].push_back(t);
  }
  std::vector<double> thickness(static_cast<size_t>(N), std::numeric_limits<double>::infinity());
  for (int v = 0; v < N; ++v) {
    const Eigen::Vector3d x = vtx(m, v);
    std::vector<Eigen::Vector3d> dirs;
    for (int t : incident[size_t(v)]) {
      const Eigen::Vector3d d = -normal[size_t(t)];
      if (std::none_of(dirs.begin(), dirs.end(), [&](const Eigen::Vector3d& e) { return e.dot(d) > 0.999; }))
        dirs.push_back(d);
    }
    for (const Eigen::Vector3d& d : dirs) {
      double best = thickness[size_t(v)];
      for (int t = 0; t < T; ++t) {
        const int* tv = &m.triangles(t, 0);
        if (tv[0] == v || tv[1] == v || tv[2] == v) continue;
        // Slab test against the triangle's box, limited to the best hit so far.
        double t0 = 0, t1 = best;
        bool miss = false;
        for (int k = 0; k < 3 && !miss; ++k) {
          if (std::abs(d[k]) < 1e-300) {
            miss = x[k] < lo[size_t(t)][k] || x[k] > hi[size_t(t)][k];
          } else {
            double a = (lo[size_t(t)][k] - x[k]) / d[k], b = (hi[size_t(t)][k] - x[k]) / d[k];
            if (a > b) std::swap(a, b);
            t0 = std::max(t0, a);
            t1 = std::min(t1, b);
            miss = t0 > t1;
          }
        }
        if (miss) continue;
        best = std::min(best, ray_triangle(x, d, vtx(m, tv[0]), vtx(m, tv[1]), vtx(m, tv[2])));
      }
      thickness[size_t(v)] = best;
    }
  }
  return thickness;
}

int refine_surface_to_targets(TriMesh& mesh, std::vector<double>& target, long long max_vertices) {
  std::vector<Eigen::Vector3d> X(size_t(mesh.num_vertices()));
  for (int v = 0; v < mesh.num_vertices(); ++v) X[size_t(v)] = vtx(mesh, v);
  std::vector<std::array<int, 3>> tris(size_t(mesh.num_triangles()));
  for (int t = 0; t < mesh.num_triangles(); ++t) tris[size_t(t)] = {mesh.triangles(t, 0), mesh.triangles(t, 1), mesh.triangles(t, 2)};
  // Undirected edge -> its triangles (two on a closed manifold surface).
  std::map<std::pair<int, int>, std::vector<int>> edge_tris;
  auto key = [](int a, int b) { return std::make_pair(std::min(a, b), std::max(a, b)); };
  auto ratio = [&](int a, int b) { return (X[size_t(a)] - X[size_t(b)]).norm() / std::min(target[size_t(a)], target[size_t(b)]); };
  using Item = std::pair<double, std::pair<int, int>>;
  std::priority_queue<Item> queue;  // longest edge (relative to its target) first: Rivara-like bisection
  for (int t = 0; t < int(tris.size()); ++t)
    for (int i = 0; i < 3; ++i) {
      const auto k = key(tris[size_t(t)][size_t(i)], tris[size_t(t)][size_t((i + 1) % 3)]);
      auto& list = edge_tris[k];
      list.push_back(t);
      if (list.size() == 1 && ratio(k.first, k.second) > 1) queue.push({ratio(k.first, k.second), k});
    }
  auto replace = [&](const std::pair<int, int>& k, int old_t, int new_t) {
    auto& list = edge_tris[k];
    std::replace(list.begin(), list.end(), old_t, new_t);
  };
  auto length = [&](const std::pair<int, int>& e) { return (X[size_t(e.first)] - X[size_t(e.second)]).norm(); };
  auto longest_edge = [&](int t) {
    const auto& tri = tris[size_t(t)];
    std::pair<int, int> best = key(tri[0], tri[1]);
    for (int i = 1; i < 3; ++i) {
      const auto e = key(tri[size_t(i)], tri[size_t((i + 1) % 3)]);
      if (length(e) > length(best)) best = e;
    }
    return best;
  };
  int splits = 0;
  while (!queue.empty()) {
    const auto wanted = queue.top().second;
    queue.pop();
    if (!edge_tris.count(wanted) || ratio(wanted.first, wanted.second) <= 1) continue;
    // Rivara's longest-edge propagation path: bisect only an edge that is the longest of every
    // triangle around it (walking to longer edges until one is), so that angles stay bounded
    // below (by half the smallest input angle) and the refinement terminates. Splitting short
    // edges first would grow needles whose long medians inherit the small target.
    std::pair<int, int> k = wanted;
    for (bool moved = true; moved;) {
      moved = false;
      for (int t : edge_tris[k]) {
        const auto L = longest_edge(t);
        if (length(L) > length(k) * (1 + 1e-12)) {
          k = L;
          moved = true;
          break;
        }
      }
    }
    if (k != wanted) queue.push({ratio(wanted.first, wanted.second), wanted});  // still to do
    const auto it = edge_tris.find(k);
    if ((long long)X.size() >= max_vertices)
      throw InputError("refining the surface to the requested element size needs more than " +
                           std::to_string(max_vertices) + " surface vertices",
                       "give a larger --max-edge (m) or check the mesh's units");
    const std::vector<int> around = it->second;
    edge_tris.erase(it);
    const int m = int(X.size());
    X.push_back(0.5 * (X[size_t(k.first)] + X[size_t(k.second)]));
    target.push_back(std::min(target[size_t(k.first)], target[size_t(k.second)]));
    for (int t : around) {
      // Rotate t to (p, q, c) with p -> q the split edge, then (p, m, c) stays t, (m, q, c) is new:
      // both keep t's orientation.
      std::array<int, 3> tri = tris[size_t(t)];
      while (key(tri[0], tri[1]) != k) std::rotate(tri.begin(), tri.begin() + 1, tri.end());
      const int p = tri[0], q = tri[1], c = tri[2];
      const int nt = int(tris.size());
      tris[size_t(t)] = {p, m, c};
      tris.push_back({m, q, c});
      replace(key(q, c), t, nt);
      edge_tris[key(p, m)].push_back(t);
      edge_tris[key(m, q)].push_back(nt);
      auto& mc = edge_tris[key(m, c)];
      mc.push_back(t);
      mc.push_back(nt);
      if (ratio(m, c) > 1) queue.push({ratio(m, c), key(m, c)});
    }
    for (const auto& e : {key(k.first, m), key(m, k.second)})
      if (ratio(e.first, e.second) > 1) queue.push({ratio(e.first, e.second), e});
    ++splits;
  }
  mesh.vertices.resize(Eigen::Index(X.size()), 3);
  for (size_t v = 0; v < X.size(); ++v) mesh.vertices.row(Eigen::Index(v)) = X[v].transpose();
  mesh.triangles.resize(Eigen::Index(tris.size()), 3);
  for (size_t t = 0; t < tris.size(); ++t)
    for (int i = 0; i < 3; ++i) mesh.triangles(Eigen::Index(t), i) = tris[t][size_t(i)];
  return splits;
}

TetMesh tetrahedralize(const TriMesh& input, const TetMeshOptions& options) {
  const double start = now_seconds();
  const std::string& who = options.source;
  if (input.num_triangles() == 0) throw InputError(who + ": the surface has no triangles", "give a closed surface mesh");
  const EdgeTopology topo = build_edge_topology(input);  // InputError when non-manifold
  if (topo.num_boundary_edges > 0)
    throw InputError(who + ": the surface is open (" + std::to_string(topo.num_boundary_edges) +
                         " boundary edges); a solid needs a closed surface to fill with tetrahedra",
                     "close the holes (e.g. MeshLab's 'Close Holes' or Blender's 'Fill'), or model the object "
                     "as a thin shell (shellsound modes without --solid)");
  const auto crossing = find_self_intersection(input);
  if (crossing.first >= 0)
    throw InputError(who + ": the surface self-intersects or touches itself (triangles " + std::to_string(crossing.first) +
                         " and " + std::to_string(crossing.second) + " meet away from shared vertices), so it bounds no "
                         "well-defined solid",
                     "repair the surface (e.g. MeshLab's 'Select Self Intersecting Faces', or a boolean union of "
                     "overlapping parts in Blender or gmsh/OpenCASCADE)");
  TetMesh out;
  out.input_triangles = input.num_triangles();

  // ---- components and nesting: a component inside an odd number of others bounds a cavity ----
  TriMesh surface = input;
  int n_comp = 0;
  std::vector<int> comp = triangle_components(surface, &n_comp);
  std::vector<std::vector<int>> comp_tris(static_cast<size_t>(n_comp));
  for (int t = 0; t < surface.num_triangles(); ++t) comp_tris[size_t(comp[size_t(t)])].push_back(t);
  std::vector<std::vector<int>> contains(static_cast<size_t>(n_comp));  // contains[i]: the components inside i
  std::vector<int> depth(static_cast<size_t>(n_comp), 0);
  for (int i = 0; i < n_comp; ++i)
    for (int j = 0; j < n_comp; ++j)
      if (i != j && inside(surface, comp_tris[size_t(j)], vtx(surface, surface.triangles(comp_tris[size_t(i)][0], 0)))) {
        ++depth[size_t(i)];
        contains[size_t(j)].push_back(i);
      }
  for (int i = 0; i < n_comp; ++i)
    if (depth[size_t(i)] % 2 == 1)  // a cavity wall: outward from the material is into the cavity
      for (int t : comp_tris[size_t(i)]) std::swap(surface.triangles(t, 1), surface.triangles(t, 2));

  // ---- size: edge targets from the wall thickness (ray casts), then bisection ----
  const double mean_edge = mean_edge_length(input, topo);
  const double h_max = options.max_edge_length > 0 ? options.max_edge_length : mean_edge;
  if (!(h_max > 0) || !std::isfinite(h_max))
    throw InputError(who + ": max edge length " + short_number(h_max) + " is not positive", "give --max-edge in metres");
  const int through = std::max(1, options.min_elements_through_thickness);
  const std::vector<double> thickness = ray_wall_thickness(surface);
  std::vector<double> target(thickness.size());
  out.min_wall_thickness = std::numeric_limits<double>::infinity();
  for (size_t v = 0; v < thickness.size(); ++v) {
    out.min_wall_thickness = std::min(out.min_wall_thickness, thickness[v]);
    target[v] = std::min(h_max, thickness[v] / through);
  }
  out.max_edge_length = h_max;
  double volume = 0;
  for (int i = 0; i < n_comp; ++i) {
    double v = 0;
    for (int t : comp_tris[size_t(i)])
      v += vtx(surface, surface.triangles(t, 0)).dot(vtx(surface, surface.triangles(t, 1)).cross(vtx(surface, surface.triangles(t, 2)))) / 6;
    volume += v;  // cavities count negative after the flip
  }
  // Estimate before refining: tetrahedra of the target size filling the volume (a regular
  // tetrahedron of edge h fills h³/(6√2), i.e. 8.5 per h³; gmsh makes about 11, see
  // acoustic_domain_mesh.cpp), with the smallest target everywhere as the upper bound's stand-in
  // for a uniform wall.
  const double h_min_target = *std::min_element(target.begin(), target.end());
  if (!(h_min_target > 1e-6 * bounding_box_diagonal(surface)))
    throw InputError(who + ": a wall is only " + short_number(out.min_wall_thickness) + " m thick (bounding box " +
                         short_number(bounding_box_diagonal(surface)) + " m)",
                     "thicken the part, or repair nearly touching surfaces");
  const double estimate = 11.0 * std::abs(volume) / std::pow(std::max(h_min_target, 1e-300), 3);
  spdlog::info("{}: {} triangles, {} component(s), enclosed volume {:.4g} m^3, thinnest wall {:.4g} m, target edge "
               "{:.4g}..{:.4g} m", who, input.num_triangles(), n_comp, volume, out.min_wall_thickness, h_min_target, h_max);
  if (!(volume > 0))
    throw InputError(who + ": the surface encloses no positive volume (" + short_number(volume) + " m^3)",
                     "orient the triangles outward (check_and_prepare_mesh does it) and make sure the surface is closed");
  const double refined_surface_estimate =
      4.0 * double(input.num_triangles()) + 4.0 * surface_area(surface) / (std::sqrt(3.0) * h_min_target * h_min_target);
  if (refined_surface_estimate > 4.0 * double(options.max_tetrahedra))
    throw InputError(who + ": the element size asked for (" + short_number(h_min_target) + " m at the thinnest wall, " +
                         short_number(out.min_wall_thickness) + " m thick) would need about " + short_number(refined_surface_estimate) +
                         " surface triangles",
                     "give a larger --max-edge, fewer --elements-through-thickness, or check the mesh's units");
  (void)estimate;
  out.surface_edges_split = refine_surface_to_targets(surface, target, 2 * options.max_tetrahedra);
  const int Ns = surface.num_vertices();

  // ---- gmsh: one discrete surface per component, one volume per piece of material ----
  int n_comp2 = 0;
  comp = triangle_components(surface, &n_comp2);  // the same components, with the refined triangles
  if (n_comp2 != n_comp) throw std::logic_error("tetrahedralize: refinement changed the number of components");
  comp_tris.assign(size_t(n_comp2), {});
  for (int t = 0; t < surface.num_triangles(); ++t) comp_tris[size_t(comp[size_t(t)])].push_back(t);
  // The refinement keeps each component's first triangle at its index, so the numbering of the
  // components is unchanged (both numberings follow the first triangle of each).
  std::vector<std::size_t> node_tags;
  std::vector<double> node_xyz;
  std::vector<std::vector<std::size_t>> tets_per_volume;
  std::vector<int> surfaces;
  std::unordered_map<std::size_t, int> index_of_tag;
  {
    GmshSession session("shellsound_solid");
    GmshOptionGuard opt;
    try {
      const bool debug = spdlog::should_log(spdlog::level::debug);
      opt.set("General.Terminal", debug ? 1 : 0);
      opt.set("General.Verbosity", debug ? 4 : 1);
      for (int c = 0; c < n_comp2; ++c) {
        surfaces.push_back(add_discrete_surface(surface, comp_tris[size_t(c)]));
      }
      // A volume for each component at even depth (outer walls), with holes for the components
      // directly inside it (odd depth, one deeper).
      namespace geo = gmsh::model::geo;
      std::vector<int> volumes;
      for (int c = 0; c < n_comp2; ++c) {
        if (depth[size_t(c)] % 2 == 1) continue;
        std::vector<int> loops{geo::addSurfaceLoop({surfaces[size_t(c)]})};
        for (int h : contains[size_t(c)])
          if (depth[size_t(h)] == depth[size_t(c)] + 1) loops.push_back(geo::addSurfaceLoop({surfaces[size_t(h)]}));
        volumes.push_back(geo::addVolume(loops));
      }
      geo::synchronize();
      // Interior sizes grow from the surface edges (MeshSizeExtendFromBoundary) up to h_max, with
      // gmsh's ~1.3 ratio of mean Delaunay edge to requested size (acoustic_domain_mesh.cpp).
      opt.set("Mesh.MeshSizeExtendFromBoundary", 1);
      opt.set("Mesh.MeshSizeFromCurvature", 0);
      opt.set("Mesh.MeshSizeMax", h_max / 1.3);
      opt.set("Mesh.MeshSizeMin", 0);
      opt.set("Mesh.Algorithm3D", 1);  // Delaunay (the 3D frontal needs Netgen, absent from Debian's build)
      opt.set("Mesh.Optimize", 1);
      opt.set("Mesh.ElementOrder", 1);
      gmsh::model::mesh::generate(3);

      // Surface nodes are matched to the refined surface's vertices by their coordinates (gmsh
      // may renumber while meshing); its triangles must be exactly the ones given.
      std::unordered_map<std::array<double, 3>, int, CoordHash> vertex_at;
      for (int v = 0; v < Ns; ++v) vertex_at.emplace(std::array<double, 3>{surface.vertices(v, 0), surface.vertices(v, 1), surface.vertices(v, 2)}, v);
      std::vector<double> param;
      gmsh::model::mesh::getNodes(node_tags, node_xyz, param, -1, -1, true, false);
      int next = Ns, matched = 0;
      for (size_t k = 0; k < node_tags.size(); ++k) {
        if (index_of_tag.count(node_tags[k])) continue;  // (a node may be listed once per entity)
        const auto it = vertex_at.find({node_xyz[3 * k], node_xyz[3 * k + 1], node_xyz[3 * k + 2]});
        if (it != vertex_at.end()) ++matched;
        index_of_tag[node_tags[k]] = it != vertex_at.end() ? it->second : next++;
      }
      std::vector<FaceKey> got, want;
      for (int s : surfaces) {
        std::vector<std::size_t> tri_tags, tri_nodes;
        gmsh::model::mesh::getElementsByType(2, tri_tags, tri_nodes, s);
        for (size_t k = 0; k + 2 < tri_nodes.size(); k += 3)
          got.push_back(sorted_key(index_of_tag[tri_nodes[k]], index_of_tag[tri_nodes[k + 1]], index_of_tag[tri_nodes[k + 2]]));
      }
      for (int t = 0; t < surface.num_triangles(); ++t)
        want.push_back(sorted_key(surface.triangles(t, 0), surface.triangles(t, 1), surface.triangles(t, 2)));
      std::sort(got.begin(), got.end());
      std::sort(want.begin(), want.end());
      if (got != want || matched != Ns) {
        spdlog::debug("{}: {} of {} surface vertices matched; triangle sets {}", who, matched, Ns, got == want ? "equal" : "differ");
        throw InputError(who + ": gmsh changed the surface while tetrahedralizing it (" + std::to_string(want.size()) +
                             " triangles given, " + std::to_string(got.size()) + " after meshing)",
                         "the surface self-intersects or has nearly touching parts: repair it (e.g. MeshLab's "
                         "'Select Self Intersecting Faces', or a boolean union of overlapping parts)");
      }
      for (int v : volumes) {
        std::vector<std::size_t> tags, nodes;
        gmsh::model::mesh::getElementsByType(4, tags, nodes, v);
        tets_per_volume.push_back(nodes);
      }
    } catch (const InputError&) {
      throw;
    } catch (const std::string& e) {  // gmsh 4.8 throws its error message as a std::string
      throw InputError(who + ": gmsh could not tetrahedralize the surface (" + e + ")",
                       "the surface must be closed and free of self-intersections: repair it (e.g. MeshLab's "
                       "'Select Self Intersecting Faces'), or coarsen it");
    } catch (const std::exception& e) {
      throw InputError(who + ": gmsh could not tetrahedralize the surface (" + e.what() + ")",
                       "the surface must be closed and free of self-intersections: repair it, or coarsen it");
    }
  }
  long long n_tets = 0;
  for (const auto& v : tets_per_volume) n_tets += (long long)(v.size() / 4);
  for (size_t v = 0; v < tets_per_volume.size(); ++v)
    if (tets_per_volume[v].empty())
      throw InputError(who + ": gmsh made no tetrahedra for piece " + std::to_string(v) + " of the solid",
                       "the surface self-intersects or is degenerate: repair it");
  if (n_tets > options.max_tetrahedra)
    throw InputError(who + ": " + std::to_string(n_tets) + " tetrahedra, more than the limit " +
                         std::to_string(options.max_tetrahedra),
                     "give a larger --max-edge");

  out.vertices.resize(Eigen::Index(index_of_tag.size()), 3);
  for (size_t k = 0; k < node_tags.size(); ++k)
    for (int c = 0; c < 3; ++c) out.vertices(index_of_tag[node_tags[k]], c) = node_xyz[3 * k + size_t(c)];
  out.tetrahedra.resize(n_tets, 4);
  long long t = 0;
  for (const auto& nodes : tets_per_volume)
    for (size_t k = 0; k + 3 < nodes.size(); k += 4, ++t)
      for (int i = 0; i < 4; ++i) out.tetrahedra(t, i) = index_of_tag[nodes[k + size_t(i)]];
  // Positive orientation (deal.II wants it); a flat tetrahedron is gmsh's failure.
  for (long long e = 0; e < n_tets; ++e) {
    const Eigen::Vector3d x0 = out.vertices.row(out.tetrahedra(e, 0));
    const double det = (out.vertices.row(out.tetrahedra(e, 1)).transpose() - x0)
                           .dot((out.vertices.row(out.tetrahedra(e, 2)).transpose() - x0)
                                    .cross(out.vertices.row(out.tetrahedra(e, 3)).transpose() - x0));
    if (det < 0) std::swap(out.tetrahedra(e, 2), out.tetrahedra(e, 3));
    else if (!(det > 0)) throw InputError(who + ": gmsh made a flat tetrahedron", "repair or remesh the surface");
  }
  double edge_sum = 0;
  for (long long e = 0; e < n_tets; ++e)
    for (int i = 0; i < 4; ++i)
      for (int j = i + 1; j < 4; ++j) edge_sum += (out.vertices.row(out.tetrahedra(e, i)) - out.vertices.row(out.tetrahedra(e, j))).norm();
  out.mean_tet_edge = edge_sum / (6.0 * double(n_tets));  // each edge counted once per tetrahedron around it
  out.surface_triangles = surface.triangles;
  out.num_surface_vertices = Ns;
  out.num_volumes = int(tets_per_volume.size());
  out.seconds = now_seconds() - start;
  spdlog::info("{}: {} tetrahedra, {} nodes ({} on the surface, {} edges split), mean edge {:.4g} m, {} piece(s), {:.2f} s",
               who, n_tets, out.vertices.rows(), Ns, out.surface_edges_split, out.mean_tet_edge, out.num_volumes, out.seconds);
  return out;
}

}  // namespace shellsound
