#pragma once
// Checks a surface mesh before it becomes a shell model, with errors that name the problem and
// the fix: NaN/Inf coordinates, out-of-range indices, degenerate (zero-area) triangles, duplicate
// triangles, non-manifold edges and vertices, inconsistent orientation, open where a closed body
// is required, and scale (docs/theory.md §0, units: a bounding-box diagonal above 5 m or below 1 mm is refused
// unless the units are given).
#include <string>

#include "meshes/tri_mesh.h"

namespace shellsound {

enum class LengthUnit { unspecified, m, cm, mm };
LengthUnit parse_length_unit(const std::string& s);  // "m", "cm", "mm"; throws InputError otherwise
double metres_per_unit(LengthUnit u);                 // unspecified counts as metres

struct MeshCheckOptions {
  bool require_closed = false;
  LengthUnit units = LengthUnit::unspecified;  // unspecified: refuse implausible scales
  std::string source = "mesh";                 // file name used in messages
};

struct MeshReport {
  int vertices = 0, triangles = 0, boundary_edges = 0, components = 0;
  bool closed = false;
  int unreferenced_vertices_removed = 0;
  bool orientation_flipped = false;  // a closed mesh given inward is turned outward
  double area = 0, bbox_diagonal = 0;
};

// Scales the mesh to metres, removes unreferenced vertices, orients closed meshes outward, and
// throws InputError for every problem listed above.
MeshReport check_and_prepare_mesh(TriMesh& mesh, const MeshCheckOptions& options);

// Flips triangles so that the two triangles of every interior edge traverse it in opposite
// directions (breadth-first over each connected component, keeping the orientation of the
// component's majority). Needs at most two triangles per edge. Returns the number of triangles
// flipped; throws InputError naming `source` if a component is non-orientable (a Moebius strip).
int orient_consistently(TriMesh& mesh, const std::string& source = "mesh");

}  // namespace shellsound
