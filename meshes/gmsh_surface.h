#pragma once
// Handing shellsound's triangle meshes to gmsh (for tetrahedralization and the acoustic air
// meshes): gmsh must be initialized and a model open.
#include <string>
#include <vector>

#include "meshes/tri_mesh.h"

namespace shellsound {

// Adds the triangles `triangles` (indices into mesh.triangles) as one discrete surface of the
// current gmsh model, each node tagged with its vertex index + 1, and returns the surface's tag.
int add_discrete_surface(const TriMesh& mesh, const std::vector<int>& triangles);

// The triangles of the current gmsh model (all surfaces) as a TriMesh: only nodes of triangles
// become vertices. Orientation as gmsh made it (per surface). Throws NumericalError naming
// `what` when there are none.
TriMesh current_model_triangles(const std::string& what);

// A new triangulation of the same surface with edges of about h: gmsh classifies the triangles
// into patches split where faces meet at more than 40° (creases stay edges; free edges stay
// free), reparametrizes each and remeshes it. Every new vertex lies on the input surface. The
// result is consistently oriented, each component the way the input's nearest triangles face.
// For the acoustic domain, whose faces need only resolve the sound and the modes' normal
// velocity, not the structure's finest elements. Throws NumericalError when gmsh fails.
// free_edge_ratio < 1 grades the size towards the free edges, down to h·free_edge_ratio there
// and back to h over 2h (a thin shell's free edge carries the acoustic field's r^-1/2 singularity).
TriMesh remesh_surface(const TriMesh& mesh, double h, double free_edge_ratio = 1.0);

}  // namespace shellsound
