#include "validation/box_meshes.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <vector>

namespace shellsound {

TriMesh make_box_surface(double L, double b, double h, double spacing) {
  const int n[3] = {std::max(1, int(std::lround(L / spacing))), std::max(1, int(std::lround(b / spacing))),
                    std::max(1, int(std::lround(h / spacing)))};
  const double lo[3] = {0, -b / 2, -h / 2}, size[3] = {L, b, h};
  std::map<std::array<int, 3>, int> index;
  std::vector<Eigen::Vector3d> X;
  auto vertex = [&](const std::array<int, 3>& l) {
    auto it = index.find(l);
    if (it != index.end()) return it->second;
    Eigen::Vector3d x;
    for (int k = 0; k < 3; ++k) x[k] = lo[k] + size[k] * l[size_t(k)] / n[k];
    X.push_back(x);
    return index[l] = int(X.size()) - 1;
  };
  std::vector<std::array<int, 3>> tris;
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side < 2; ++side) {
      const int a = (axis + 1) % 3, c = (axis + 2) % 3;  // (a, c, axis) is right-handed
      for (int i = 0; i < n[a]; ++i)
        for (int j = 0; j < n[c]; ++j) {
          std::array<int, 4> q;
          for (int k = 0; k < 4; ++k) {
            std::array<int, 3> l;
            l[size_t(axis)] = side * n[axis];
            l[size_t(a)] = i + ((k == 1 || k == 2) ? 1 : 0);
            l[size_t(c)] = j + (k >= 2 ? 1 : 0);
            q[size_t(k)] = vertex(l);
          }
          // q = (00, 10, 11, 01) counter-clockwise about +axis; flip on the low side.
          std::array<std::array<int, 3>, 2> t = ((i + j) % 2 == 0)
                                                    ? std::array<std::array<int, 3>, 2>{{{q[0], q[1], q[2]}, {q[0], q[2], q[3]}}}
                                                    : std::array<std::array<int, 3>, 2>{{{q[0], q[1], q[3]}, {q[1], q[2], q[3]}}};
          for (auto& tri : t) {
            if (side == 0) std::swap(tri[1], tri[2]);
            tris.push_back(tri);
          }
        }
    }
  TriMesh m;
  m.vertices.resize(Eigen::Index(X.size()), 3);
  for (size_t v = 0; v < X.size(); ++v) m.vertices.row(Eigen::Index(v)) = X[v].transpose();
  m.triangles.resize(Eigen::Index(tris.size()), 3);
  for (size_t t = 0; t < tris.size(); ++t)
    for (int i = 0; i < 3; ++i) m.triangles(Eigen::Index(t), i) = tris[t][size_t(i)];
  return m;
}

TetMesh make_box_tet_mesh(double L, double b, double h, int n) {
  const double s = h / n;
  const int nx = std::max(1, int(std::lround(L / s))), ny = std::max(1, int(std::lround(b / s))), nz = n;
  auto id = [&](int i, int j, int k) { return (long long)((k * (ny + 1) + j) * (nx + 1) + i); };
  const long long nv = (long long)(nx + 1) * (ny + 1) * (nz + 1);
  RowMatrixX3d X(nv, 3);
  for (int k = 0; k <= nz; ++k)
    for (int j = 0; j <= ny; ++j)
      for (int i = 0; i <= nx; ++i) X.row(id(i, j, k)) << L * i / nx, -b / 2 + b * j / ny, -h / 2 + h * k / nz;
  std::vector<std::array<long long, 4>> tets;
  const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i)
        for (const auto& p : perms) {
          // The path 000 → e_a → e_a + e_b → 111 through the cube (Kuhn / Freudenthal).
          int c[3] = {0, 0, 0};
          std::array<long long, 4> t;
          t[0] = id(i, j, k);
          for (int step = 0; step < 3; ++step) {
            c[p[step]] = 1;
            t[size_t(step + 1)] = id(i + c[0], j + c[1], k + c[2]);
          }
          const Eigen::Vector3d x0 = X.row(t[0]);
          const double det = (X.row(t[1]).transpose() - x0).dot((X.row(t[2]).transpose() - x0).cross(X.row(t[3]).transpose() - x0));
          if (det < 0) std::swap(t[2], t[3]);
          tets.push_back(t);
        }
  // Boundary faces (in one tetrahedron only), outward: ((b − a) × (c − a)) · (a − d) > 0.
  std::map<std::array<long long, 3>, std::pair<int, std::array<long long, 4>>> faces;
  for (const auto& t : tets)
    for (int skip = 0; skip < 4; ++skip) {
      std::array<long long, 3> f;
      int q = 0;
      for (int i = 0; i < 4; ++i)
        if (i != skip) f[size_t(q++)] = t[size_t(i)];
      std::array<long long, 3> key = f;
      std::sort(key.begin(), key.end());
      auto& e = faces[key];
      ++e.first;
      e.second = {f[0], f[1], f[2], t[size_t(skip)]};
    }
  std::vector<std::array<long long, 3>> surface;
  for (const auto& [key, e] : faces)
    if (e.first == 1) {
      std::array<long long, 3> f{e.second[0], e.second[1], e.second[2]};
      const Eigen::Vector3d a = X.row(f[0]), bb = X.row(f[1]), c = X.row(f[2]), d = X.row(e.second[3]);
      if ((bb - a).cross(c - a).dot(a - d) < 0) std::swap(f[1], f[2]);
      surface.push_back(f);
    }
  // Surface vertices first.
  std::vector<long long> new_index(size_t(nv), -1);
  long long next = 0;
  for (const auto& f : surface)
    for (long long v : f)
      if (new_index[size_t(v)] < 0) new_index[size_t(v)] = next++;
  TetMesh m;
  m.num_surface_vertices = int(next);
  for (long long v = 0; v < nv; ++v)
    if (new_index[size_t(v)] < 0) new_index[size_t(v)] = next++;
  m.vertices.resize(nv, 3);
  for (long long v = 0; v < nv; ++v) m.vertices.row(new_index[size_t(v)]) = X.row(v);
  m.tetrahedra.resize(Eigen::Index(tets.size()), 4);
  for (size_t t = 0; t < tets.size(); ++t)
    for (int i = 0; i < 4; ++i) m.tetrahedra(Eigen::Index(t), i) = new_index[size_t(tets[t][size_t(i)])];
  m.surface_triangles.resize(Eigen::Index(surface.size()), 3);
  for (size_t t = 0; t < surface.size(); ++t)
    for (int i = 0; i < 3; ++i) m.surface_triangles(Eigen::Index(t), i) = int(new_index[size_t(surface[t][size_t(i)])]);
  m.num_volumes = 1;
  m.min_wall_thickness = h;
  m.max_edge_length = s;
  return m;
}

}  // namespace shellsound
