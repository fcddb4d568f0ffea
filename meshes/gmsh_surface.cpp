#include "meshes/gmsh_surface.h"

#include <gmsh.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <numeric>
#include <unordered_map>

#include "common/error.h"
#include "meshes/mesh_checks.h"
#include "meshes/mesh_io.h"

namespace shellsound {

int add_discrete_surface(const TriMesh& mesh, const std::vector<int>& triangles) {
  const int tag = gmsh::model::addDiscreteEntity(2);
  std::vector<int> verts;
  std::vector<std::size_t> tri_nodes;
  for (int t : triangles)
    for (int i = 0; i < 3; ++i) {
      verts.push_back(mesh.triangles(t, i));
      tri_nodes.push_back(std::size_t(mesh.triangles(t, i)) + 1);
    }
  std::sort(verts.begin(), verts.end());
  verts.erase(std::unique(verts.begin(), verts.end()), verts.end());
  std::vector<std::size_t> tags;
  std::vector<double> xyz;
  for (int v : verts) {
    tags.push_back(std::size_t(v) + 1);
    for (int k = 0; k < 3; ++k) xyz.push_back(mesh.vertices(v, k));
  }
  gmsh::model::mesh::addNodes(2, tag, tags, xyz);
  gmsh::model::mesh::addElementsByType(tag, 2, {}, tri_nodes);
  return tag;
}

TriMesh current_model_triangles(const std::string& what) {
  std::vector<std::size_t> node_tags;
  std::vector<double> coord, param;
  gmsh::model::mesh::getNodes(node_tags, coord, param, -1, -1, /*includeBoundary=*/true,
                              /*returnParametricCoord=*/false);
  std::unordered_map<std::size_t, size_t> slot_of_tag;
  for (size_t k = 0; k < node_tags.size(); ++k) slot_of_tag[node_tags[k]] = k;

  std::vector<int> types;
  std::vector<std::vector<std::size_t>> elem_tags, elem_nodes;
  gmsh::model::mesh::getElements(types, elem_tags, elem_nodes, 2, -1);
  // Only nodes of triangles become vertices (points and curve nodes all lie on some triangle,
  // but the mesh must not depend on that).
  std::vector<int> index_of_slot(node_tags.size(), -1);
  std::vector<double> xyz;
  std::vector<int> tri;
  for (size_t k = 0; k < types.size(); ++k) {
    if (types[k] != 2) continue;  // 3-node triangles; nothing else is asked for
    for (std::size_t tag : elem_nodes[k]) {
      const size_t slot = slot_of_tag.at(tag);
      if (index_of_slot[slot] < 0) {
        index_of_slot[slot] = int(xyz.size() / 3);
        xyz.insert(xyz.end(), coord.begin() + long(3 * slot), coord.begin() + long(3 * slot + 3));
      }
      tri.push_back(index_of_slot[slot]);
    }
  }
  if (tri.empty()) throw NumericalError("gmsh made no triangles for the " + what);
  TriMesh mesh;
  mesh.vertices = Eigen::Map<const RowMatrixX3d>(xyz.data(), Eigen::Index(xyz.size() / 3), 3);
  mesh.triangles = Eigen::Map<const RowMatrixX3i>(tri.data(), Eigen::Index(tri.size() / 3), 3);
  return mesh;
}

TriMesh remesh_surface(const TriMesh& mesh, double h, double free_edge_ratio) {
  if (!(h > 0) || !std::isfinite(h)) throw InputError("remesh_surface: the edge length must be positive", "give h > 0 (m)");
  TriMesh out;
  {
    GmshSession session("shellsound_remesh");
    try {
      gmsh::option::setNumber("General.Terminal", 0);
      std::vector<int> all(size_t(mesh.num_triangles()));
      std::iota(all.begin(), all.end(), 0);
      add_discrete_surface(mesh, all);
      const double kPi = 3.14159265358979323846;
      // includeBoundary: free edges become curves; forceParametrizablePatches: patches are cut
      // until each has a parametrization (a cylinder's wall into pieces).
      gmsh::model::mesh::classifySurfaces(40 * kPi / 180, /*boundary=*/true, /*forReparametrization=*/true,
                                          /*curveAngle=*/kPi);
      gmsh::model::mesh::createGeometry();
      const double h_edge = h * std::min(1.0, free_edge_ratio);
      gmsh::option::setNumber("Mesh.MeshSizeMax", h);
      gmsh::option::setNumber("Mesh.MeshSizeMin", 0.5 * h_edge);
      if (h_edge < h) {
        // Free edges: the curves with a single adjacent surface.
        gmsh::vectorpair curves;
        gmsh::model::getEntities(curves, 1);
        std::vector<double> free_curves;
        for (const auto& [dim, tag] : curves) {
          std::vector<int> up, down;
          gmsh::model::getAdjacencies(1, tag, up, down);
          if (up.size() == 1) free_curves.push_back(tag);
        }
        if (!free_curves.empty()) {
          namespace field = gmsh::model::mesh::field;
          const int distance = field::add("Distance");
          field::setNumbers(distance, "CurvesList", free_curves);
          field::setNumber(distance, "NumPointsPerCurve", 400);
          const int threshold = field::add("Threshold");
          field::setNumber(threshold, "InField", distance);
          field::setNumber(threshold, "SizeMin", h_edge);
          field::setNumber(threshold, "SizeMax", h);
          field::setNumber(threshold, "DistMin", 0.5 * h_edge);
          field::setNumber(threshold, "DistMax", 2 * h);
          field::setAsBackgroundMesh(threshold);
        }
      }
      gmsh::option::setNumber("Mesh.MeshSizeFromCurvature", 0);
      gmsh::option::setNumber("Mesh.MeshSizeFromPoints", 0);
      gmsh::option::setNumber("Mesh.MeshSizeExtendFromBoundary", 0);
      gmsh::option::setNumber("Mesh.Algorithm", 6);
      gmsh::model::mesh::generate(2);
      gmsh::model::mesh::removeDuplicateNodes();
      out = current_model_triangles("remeshed surface");
    } catch (const std::string& e) {  // gmsh 4.8 throws its error message as a std::string
      throw NumericalError("gmsh failed to remesh the surface at h = " + std::to_string(h) + " m: " + e);
    }
  }
  orient_consistently(out, "remeshed surface");
  // Each component faces the way the input does: the input triangle nearest to its first
  // triangle's centroid votes (by the sign of the normals' dot product).
  int n_components = 0;
  const std::vector<int> component = triangle_components(out, &n_components);
  std::vector<char> decided(size_t(n_components), 0);
  auto centroid_normal = [](const TriMesh& m, int t, Eigen::Vector3d& c) {
    const Eigen::Vector3d a = m.vertices.row(m.triangles(t, 0)), b = m.vertices.row(m.triangles(t, 1)),
                          d = m.vertices.row(m.triangles(t, 2));
    c = (a + b + d) / 3;
    return Eigen::Vector3d((b - a).cross(d - a));
  };
  std::vector<char> flip(size_t(n_components), 0);
  for (int t = 0; t < out.num_triangles(); ++t) {
    const int comp = component[size_t(t)];
    if (decided[size_t(comp)]) continue;
    decided[size_t(comp)] = 1;
    Eigen::Vector3d c;
    const Eigen::Vector3d n = centroid_normal(out, t, c);
    int nearest = 0;
    double best = HUGE_VAL;
    for (int s = 0; s < mesh.num_triangles(); ++s) {
      Eigen::Vector3d cs;
      centroid_normal(mesh, s, cs);
      if ((cs - c).squaredNorm() < best) best = (cs - c).squaredNorm(), nearest = s;
    }
    Eigen::Vector3d cs;
    flip[size_t(comp)] = centroid_normal(mesh, nearest, cs).dot(n) < 0;
  }
  for (int t = 0; t < out.num_triangles(); ++t)
    if (flip[size_t(component[size_t(t)])]) std::swap(out.triangles(t, 1), out.triangles(t, 2));
  return out;
}

}  // namespace shellsound
