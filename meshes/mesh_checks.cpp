#include "meshes/mesh_checks.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <queue>
#include <unordered_set>

#include "common/error.h"
#include "common/log.h"

namespace shellsound {
namespace {

std::string fmt_g(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", x);
  return buf;
}

std::string triangle_text(const TriMesh& m, int t) {
  return "triangle " + std::to_string(t) + " (vertices " + std::to_string(m.triangles(t, 0)) + " " +
         std::to_string(m.triangles(t, 1)) + " " + std::to_string(m.triangles(t, 2)) + ")";
}

void flip_triangle(TriMesh& m, int t) { std::swap(m.triangles(t, 1), m.triangles(t, 2)); }

// The directed edge opposite local vertex i runs from vertex (i+1)%3 to (i+2)%3; two triangles
// agree on orientation when they traverse their shared edge from different ends.
bool agree_on_edge(const TriMesh& m, const EdgeTopology::Edge& e) {
  return m.triangles(e.tri[0], (e.local[0] + 1) % 3) != m.triangles(e.tri[1], (e.local[1] + 1) % 3);
}

struct Components {
  std::vector<int> of_triangle;
  int count = 0;
  int flipped = 0;
};

// Breadth-first propagation of orientation over interior edges; `topo` must describe `mesh`
// as it was passed in (flips change local indices but not which triangles are neighbours).
Components orient_components(TriMesh& mesh, const EdgeTopology& topo, const std::string& source) {
  const int T = mesh.num_triangles();
  Components comps;
  comps.of_triangle.assign(size_t(T), -1);
  std::vector<char> flip(size_t(T), 0);
  std::vector<int> members;
  for (int seed = 0; seed < T; ++seed) {
    if (comps.of_triangle[size_t(seed)] >= 0) continue;
    const int c = comps.count++;
    members.clear();
    std::queue<int> queue;
    queue.push(seed);
    comps.of_triangle[size_t(seed)] = c;
    while (!queue.empty()) {
      const int t = queue.front();
      queue.pop();
      members.push_back(t);
      for (int i = 0; i < 3; ++i) {
        const EdgeTopology::Edge& e = topo.edges[size_t(topo.triangle_edges[size_t(t)][size_t(i)])];
        if (e.tri[1] < 0) continue;
        const int nb = e.tri[0] == t ? e.tri[1] : e.tri[0];
        // Neighbour must end up agreeing with t: keep its relative state if they agree now.
        const char want = agree_on_edge(mesh, e) ? flip[size_t(t)] : char(1 - flip[size_t(t)]);
        if (comps.of_triangle[size_t(nb)] < 0) {
          comps.of_triangle[size_t(nb)] = c;
          flip[size_t(nb)] = want;
          queue.push(nb);
        } else if (flip[size_t(nb)] != want) {
          throw InputError(source + ": the surface is non-orientable (like a Moebius strip); no "
                                    "consistent normal exists around " +
                               triangle_text(mesh, nb),
                           "a shell needs a two-sided surface: remodel the part so it is orientable");
        }
      }
    }
    // Keep the orientation most of the component already has: fewer surprises for the user.
    long n_flip = 0;
    for (int t : members) n_flip += flip[size_t(t)];
    const bool invert = 2 * n_flip > long(members.size());
    for (int t : members)
      if (bool(flip[size_t(t)]) != invert) {
        flip_triangle(mesh, t);
        ++comps.flipped;
      }
  }
  return comps;
}

}  // namespace

LengthUnit parse_length_unit(const std::string& s) {
  if (s == "m") return LengthUnit::m;
  if (s == "cm") return LengthUnit::cm;
  if (s == "mm") return LengthUnit::mm;
  throw InputError("--units: unknown length unit '" + s + "'", "use one of m, cm, mm");
}

double metres_per_unit(LengthUnit u) {
  switch (u) {
    case LengthUnit::cm: return 1e-2;
    case LengthUnit::mm: return 1e-3;
    default: return 1.0;
  }
}

int orient_consistently(TriMesh& mesh, const std::string& source) {
  const EdgeTopology topo = build_edge_topology(mesh);
  return orient_components(mesh, topo, source).flipped;
}

MeshReport check_and_prepare_mesh(TriMesh& mesh, const MeshCheckOptions& options) {
  const std::string& src = options.source;
  const int N = mesh.num_vertices(), T = mesh.num_triangles();
  if (T == 0)
    throw InputError(src + ": the mesh has no triangles", "give a surface mesh made of triangles");

  // 1. Coordinates must be finite.
  for (int v = 0; v < N; ++v)
    if (!mesh.vertices.row(v).allFinite())
      throw InputError(src + ": vertex " + std::to_string(v) + " (0-based) has a non-finite coordinate (" +
                           fmt_g(mesh.vertices(v, 0)) + ", " + fmt_g(mesh.vertices(v, 1)) + ", " +
                           fmt_g(mesh.vertices(v, 2)) + ")",
                       "repair or re-export the mesh; NaN/Inf coordinates usually come from a failed export");

  // 2. Indices must be in range.
  for (int t = 0; t < T; ++t)
    for (int i = 0; i < 3; ++i)
      if (mesh.triangles(t, i) < 0 || mesh.triangles(t, i) >= N)
        throw InputError(src + ": " + triangle_text(mesh, t) + " refers to vertex " +
                             std::to_string(mesh.triangles(t, i)) + ", but the mesh has " +
                             std::to_string(N) + " vertices (0-based)",
                         "repair or re-export the mesh");

  // 3. Scale. The diagonal is taken over referenced vertices so that stray points do not decide.
  std::vector<char> referenced(size_t(N), 0);
  for (int t = 0; t < T; ++t)
    for (int i = 0; i < 3; ++i) referenced[size_t(mesh.triangles(t, i))] = 1;
  Eigen::RowVector3d lo = Eigen::RowVector3d::Constant(INFINITY), hi = -lo;
  for (int v = 0; v < N; ++v)
    if (referenced[size_t(v)]) {
      lo = lo.cwiseMin(mesh.vertices.row(v));
      hi = hi.cwiseMax(mesh.vertices.row(v));
    }
  const double raw_diagonal = (hi - lo).norm();
  if (options.units == LengthUnit::unspecified) {
    if (raw_diagonal > 5.0)
      throw InputError(src + ": bounding-box diagonal " + fmt_g(raw_diagonal) +
                           " m is implausible for metres (the limit is 5 m)",
                       "pass --units mm (or cm, m) to say what the file is in");
    if (raw_diagonal < 1e-3)
      throw InputError(src + ": bounding-box diagonal " + fmt_g(raw_diagonal) +
                           " m is implausible for metres (the limit is 1 mm)",
                       "rescale the file, or pass --units m if the object really is that small");
  }
  mesh.vertices *= metres_per_unit(options.units);

  // 4. Drop unreferenced vertices, renumbering the rest in their original order.
  MeshReport report;
  {
    std::vector<int> new_index(size_t(N), -1);
    int kept = 0;
    for (int v = 0; v < N; ++v)
      if (referenced[size_t(v)]) new_index[size_t(v)] = kept++;
    report.unreferenced_vertices_removed = N - kept;
    if (kept < N) {
      RowMatrixX3d compact(kept, 3);
      for (int v = 0; v < N; ++v)
        if (new_index[size_t(v)] >= 0) compact.row(new_index[size_t(v)]) = mesh.vertices.row(v);
      mesh.vertices = std::move(compact);
      for (int t = 0; t < T; ++t)
        for (int i = 0; i < 3; ++i) mesh.triangles(t, i) = new_index[size_t(mesh.triangles(t, i))];
      spdlog::warn("{}: removed {} unreferenced vertices", src, N - kept);
    }
  }
  const double diagonal = bounding_box_diagonal(mesh);

  // 5. Degenerate triangles: a repeated index, or an area below 1e-12 diag^2 (relative, so the
  // test means the same at every scale).
  {
    int count = 0, first = -1;
    const double min_area = 1e-12 * diagonal * diagonal;
    for (int t = 0; t < T; ++t) {
      const int a = mesh.triangles(t, 0), b = mesh.triangles(t, 1), c = mesh.triangles(t, 2);
      const Eigen::Vector3d pa = mesh.vertices.row(a), pb = mesh.vertices.row(b), pc = mesh.vertices.row(c);
      const bool bad = a == b || b == c || a == c || 0.5 * (pb - pa).cross(pc - pa).norm() < min_area;
      if (bad && count++ == 0) first = t;
    }
    if (count)
      throw InputError(src + ": " + std::to_string(count) + " degenerate (zero-area) triangles (first: " +
                           triangle_text(mesh, first) + ")",
                       "remove zero-area triangles and merge close vertices (e.g. MeshLab: Remove Zero "
                       "Area Faces, Merge Close Vertices)");
  }

  // 6. Duplicate triangles: the same vertex set, in either orientation.
  {
    struct Hash {
      size_t operator()(const std::array<int, 3>& k) const {
        return (size_t(k[0]) * 73856093u) ^ (size_t(k[1]) * 19349663u) ^ (size_t(k[2]) * 83492791u);
      }
    };
    std::unordered_set<std::array<int, 3>, Hash> seen;
    seen.reserve(size_t(T));
    int count = 0, first = -1;
    for (int t = 0; t < T; ++t) {
      std::array<int, 3> key{mesh.triangles(t, 0), mesh.triangles(t, 1), mesh.triangles(t, 2)};
      std::sort(key.begin(), key.end());
      if (!seen.insert(key).second && count++ == 0) first = t;
    }
    if (count)
      throw InputError(src + ": " + std::to_string(count) + " duplicate triangles (first: " +
                           triangle_text(mesh, first) + ", a repeat of an earlier one)",
                       "remove duplicate faces (e.g. MeshLab: Remove Duplicate Faces)");
  }

  // 7. Non-manifold edges: count all of them before build_edge_topology would stop at the first.
  {
    std::vector<std::pair<int, int>> keys;
    keys.reserve(3 * size_t(T));
    for (int t = 0; t < T; ++t)
      for (int i = 0; i < 3; ++i) {
        const int u = mesh.triangles(t, i), w = mesh.triangles(t, (i + 1) % 3);
        keys.emplace_back(std::min(u, w), std::max(u, w));
      }
    std::sort(keys.begin(), keys.end());
    int count = 0;
    std::pair<int, int> first{-1, -1};
    for (size_t k = 0; k < keys.size();) {
      size_t end = k;
      while (end < keys.size() && keys[end] == keys[k]) ++end;
      if (end - k > 2 && count++ == 0) first = keys[k];
      k = end;
    }
    if (count)
      throw InputError(src + ": " + std::to_string(count) +
                           " non-manifold edges shared by three or more triangles (first: vertices " +
                           std::to_string(first.first) + "-" + std::to_string(first.second) + ")",
                       "repair the mesh so that every edge borders at most two triangles (e.g. MeshLab: "
                       "Repair non Manifold Edges)");
  }
  const EdgeTopology topo = build_edge_topology(mesh);

  // 8. Non-manifold vertices: the corners (triangle, vertex) around a vertex must form one fan.
  // Corners of two triangles sharing an interior edge are joined at both of its end points;
  // a vertex whose corners fall into more than one group is a pinch point (two cones tip to tip).
  {
    std::vector<int> parent(3 * size_t(T));
    std::iota(parent.begin(), parent.end(), 0);
    auto find = [&](int x) {
      while (parent[size_t(x)] != x) x = parent[size_t(x)] = parent[size_t(parent[size_t(x)])];
      return x;
    };
    auto corner = [&](int t, int v) {
      for (int i = 0; i < 3; ++i)
        if (mesh.triangles(t, i) == v) return 3 * t + i;
      return -1;  // unreachable: v is a vertex of t
    };
    for (const auto& e : topo.edges) {
      if (e.tri[1] < 0) continue;
      for (int v : {e.v0, e.v1}) parent[size_t(find(corner(e.tri[0], v)))] = find(corner(e.tri[1], v));
    }
    const int nv = mesh.num_vertices();
    std::vector<int> root_of_vertex(size_t(nv), -1);
    int count = 0, first = -1;
    std::vector<char> counted(size_t(nv), 0);
    for (int c = 0; c < 3 * T; ++c) {
      const int v = mesh.triangles(c / 3, c % 3), r = find(c);
      if (root_of_vertex[size_t(v)] < 0) {
        root_of_vertex[size_t(v)] = r;
      } else if (root_of_vertex[size_t(v)] != r && !counted[size_t(v)]) {
        counted[size_t(v)] = 1;
        if (count++ == 0) first = v;
      }
    }
    if (count)
      throw InputError(src + ": " + std::to_string(count) +
                           " non-manifold vertices where separate sheets touch at a point (first: vertex " +
                           std::to_string(first) + ")",
                       "split or merge the sheets at those vertices (e.g. MeshLab: Repair non Manifold "
                       "Vertices by splitting)");
  }

  // 9. Orientation: make it consistent (an error only if impossible).
  const Components comps = orient_components(mesh, topo, src);
  if (comps.flipped)
    spdlog::warn("{}: re-oriented {} of {} triangles for a consistent orientation", src, comps.flipped, T);

  // 10. Closedness.
  report.boundary_edges = topo.num_boundary_edges;
  report.closed = topo.num_boundary_edges == 0;
  if (options.require_closed && !report.closed)
    throw InputError(src + ": the mesh is open (" + std::to_string(topo.num_boundary_edges) +
                         " boundary edges) but a closed surface is required",
                     "close the holes (e.g. MeshLab: Close Holes), or model it as an open shell");

  // 11. Closed bodies face outward: each component with negative enclosed volume is turned over.
  // (A closed component nested inside another, like a cavity wall, is also turned outward.)
  if (report.closed) {
    std::vector<double> six_volume(size_t(comps.count), 0.0);
    const Eigen::RowVector3d centre =
        0.5 * (mesh.vertices.colwise().minCoeff() + mesh.vertices.colwise().maxCoeff());
    for (int t = 0; t < T; ++t) {
      const Eigen::Vector3d a = mesh.vertices.row(mesh.triangles(t, 0)) - centre;
      const Eigen::Vector3d b = mesh.vertices.row(mesh.triangles(t, 1)) - centre;
      const Eigen::Vector3d c = mesh.vertices.row(mesh.triangles(t, 2)) - centre;
      six_volume[size_t(comps.of_triangle[size_t(t)])] += a.dot(b.cross(c));
    }
    for (int t = 0; t < T; ++t)
      if (six_volume[size_t(comps.of_triangle[size_t(t)])] < 0) {
        flip_triangle(mesh, t);
        report.orientation_flipped = true;
      }
    if (report.orientation_flipped) spdlog::info("{}: closed surface was oriented inward; turned outward", src);
  }

  report.vertices = mesh.num_vertices();
  report.triangles = T;
  report.components = comps.count;
  report.area = surface_area(mesh);
  report.bbox_diagonal = diagonal;
  return report;
}

}  // namespace shellsound
