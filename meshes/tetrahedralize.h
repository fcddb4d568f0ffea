#pragma once
// Volume meshing of a closed surface for solid modal analysis (gmsh's 3D Delaunay).
//
// The surface is first refined by longest-edge bisection until every edge is below the local
// target size h(x) = min(max_edge_length, t(x) / min_elements_through_thickness), with t(x) the
// wall thickness measured by casting a ray inward from each vertex along each incident face
// normal; gmsh then fills the volume, its interior sizes extended from the surface edges, and the
// refined surface triangles become the faces of the tetrahedra unchanged (checked). Nested
// components are cavities: a component inside an odd number of others bounds a hole and its
// triangles are flipped so that every surface triangle points out of the material.
#include <Eigen/Core>
#include <string>
#include <utility>
#include <vector>

#include "meshes/tri_mesh.h"

namespace shellsound {

using RowMatrixX4l = Eigen::Matrix<long long, Eigen::Dynamic, 4, Eigen::RowMajor>;

struct TetMeshOptions {
  double max_edge_length = 0;            // m; 0: the input surface's mean edge length
  int min_elements_through_thickness = 2;
  long long max_tetrahedra = 5000000;    // refuse (InputError) sizes that would make more
  std::string source = "surface";        // the file name used in messages
};

struct TetMesh {
  // Surface vertices first (rows 0..num_surface_vertices-1, those of `surface_triangles`), then
  // the interior nodes gmsh inserted.
  RowMatrixX3d vertices;
  RowMatrixX4l tetrahedra;        // positively oriented (det[x1-x0, x2-x0, x3-x0] > 0)
  RowMatrixX3i surface_triangles; // outward from the material, consistently oriented
  int num_surface_vertices = 0;
  int num_volumes = 0;            // connected pieces of material (6 rigid modes each)
  // Measured on the way (reported by the CLI and the validation study).
  double min_wall_thickness = 0;  // smallest ray-cast thickness at any input vertex (m)
  double max_edge_length = 0;     // the size used
  int input_triangles = 0, surface_edges_split = 0;
  double mean_tet_edge = 0;       // over the tetrahedra's edges (each counted per tetrahedron)
  double seconds = 0;

  TriMesh surface() const;  // the surface triangles over the surface vertices
};

// `surface` must be closed, manifold and consistently oriented with every component outward
// (check_and_prepare_mesh with require_closed does this). Throws InputError, naming
// options.source, for an open surface, for a surface that self-intersects or has touching parts
// (gmsh's boundary recovery fails or alters it), and for sizes that would exceed max_tetrahedra.
TetMesh tetrahedralize(const TriMesh& surface, const TetMeshOptions& options = {});

// The bisection step alone: every edge shorter than target(v0, v1) = min(target[v0], target[v1]).
// New vertices take the smaller target of the edge's ends. Returns the number of edges split.
int refine_surface_to_targets(TriMesh& mesh, std::vector<double>& vertex_target, long long max_vertices);

// The first pair of triangles that cross or touch away from shared vertices ({-1, -1}: none).
// A sweep over the triangles' boxes; for each pair: edge-against-triangle tests, or, for coplanar
// pairs, 2-D edge crossings and containment; a pair sharing one vertex meets beyond it when a
// direction from the vertex enters both (their sectors overlap in a common plane, or the planes'
// common line lies in both); a pair sharing an edge only when folded flat onto each other.
std::pair<int, int> find_self_intersection(const TriMesh& mesh);

// Wall thickness at each vertex: the shortest inward ray distance to the rest of the surface,
// over the normals of the vertex's incident triangles (outward orientation assumed).
std::vector<double> ray_wall_thickness(const TriMesh& mesh);

}  // namespace shellsound
