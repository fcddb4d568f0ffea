#include "meshes/gmsh_surface.h"

#include <gmsh.h>

#include <algorithm>
#include <cstddef>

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

}  // namespace shellsound
