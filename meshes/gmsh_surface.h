#pragma once
// Handing shellsound's triangle meshes to gmsh (for tetrahedralization and the acoustic air
// meshes): gmsh must be initialized and a model open.
#include <vector>

#include "meshes/tri_mesh.h"

namespace shellsound {

// Adds the triangles `triangles` (indices into mesh.triangles) as one discrete surface of the
// current gmsh model, each node tagged with its vertex index + 1, and returns the surface's tag.
int add_discrete_surface(const TriMesh& mesh, const std::vector<int>& triangles);

}  // namespace shellsound
