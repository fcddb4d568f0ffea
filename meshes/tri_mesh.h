#pragma once
// A surface triangle mesh in metres, and the edge topology the shell energies need.
#include <Eigen/Core>
#include <array>
#include <vector>

namespace shellsound {

using RowMatrixX3d = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;
using RowMatrixX3i = Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor>;

struct TriMesh {
  RowMatrixX3d vertices;   // [N,3], metres
  RowMatrixX3i triangles;  // [T,3], 0-based, consistently oriented (outward for closed bodies)
  int num_vertices() const { return int(vertices.rows()); }
  int num_triangles() const { return int(triangles.rows()); }
};

// Undirected edges with their one or two adjacent triangles.
struct EdgeTopology {
  struct Edge {
    int v0, v1;          // v0 < v1
    int tri[2];          // adjacent triangles; tri[1] = -1 on a boundary edge
    int local[2];        // in tri[k], the local index (0..2) of the vertex opposite this edge
  };
  std::vector<Edge> edges;
  // For triangle t and local vertex i, the edge opposite vertex i (joining vertices i+1, i+2).
  std::vector<std::array<int, 3>> triangle_edges;
  int num_boundary_edges = 0;
};

// Builds the edge topology. Assumes a manifold mesh (check_mesh first): throws InputError
// naming the first edge shared by three or more triangles otherwise.
EdgeTopology build_edge_topology(const TriMesh& mesh);
// Mean length of the mesh's edges, each counted once (topo = build_edge_topology(mesh)); 0 for none.
double mean_edge_length(const TriMesh& mesh, const EdgeTopology& topo);

double surface_area(const TriMesh& mesh);
// Signed volume enclosed by a closed mesh (positive when outward oriented).
double signed_volume(const TriMesh& mesh);
double bounding_box_diagonal(const TriMesh& mesh);

// The connected component of each triangle (through shared vertices), numbered in the order of
// their first triangles; *count receives how many there are.
std::vector<int> triangle_components(const TriMesh& mesh, int* count);

// The sphere about the centre of the referenced vertices' bounding box that holds them all: the
// transfer's expansion centre and the sphere outside which its FFAT maps hold (docs/theory.md §2.2).
struct BoundingSphere {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  double radius = 0;
};
BoundingSphere bounding_sphere(const TriMesh& mesh);

// The referenced vertex nearest x (the first of equally near ones); -1 for a mesh without triangles.
int nearest_vertex(const TriMesh& mesh, const Eigen::Vector3d& x);

}  // namespace shellsound
