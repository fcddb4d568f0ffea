#pragma once
// Open thin shells radiate from both faces (docs/theory.md §0). The generic path meshes the air around a
// closed surface, so an open shell is replaced by a thickened surrogate: its mid-surface offset by
// ±t/2 along the vertex normals, the two faces stitched along the free edges by a rim strip.
// Each surrogate vertex carries the displacement of the mid-surface vertex it came from, so the
// Neumann data ρω²(φ·n) sees +φ·n on one face and −φ·n on the other: both faces radiate. The
// surrogate's error is measured by halving t (see transfer.h).
#include <vector>

#include "meshes/tri_mesh.h"

namespace shellsound::acoustics {

struct ThickenedShell {
  TriMesh surface;                 // closed, outward oriented
  std::vector<int> source_vertex;  // surrogate vertex -> mid-surface vertex
  // Per surrogate triangle: mid-surface triangle area / this triangle's area (faces), 0 (rim).
  // Multiplying the Neumann data by it makes each face carry exactly the mid-surface's flux
  // ∮φ·n dS with opposite signs, so the surrogate has no net volume velocity — the thin shell
  // has none — whereas unweighted, the outer face (area × (1 + t κ/2)) outweighs the inner one and
  // an O(t) monopole appears, which dominates at low ka. The rim (the shell's edge, of thickness
  // h ≪ t) radiates nothing.
  std::vector<double> flux_scale;
};

// `mid` must be consistently oriented and manifold (check_and_prepare_mesh); throws InputError for
// a non-positive thickness or a closed mesh (nothing to thicken).
ThickenedShell thicken_open_shell(const TriMesh& mid, double thickness);

}  // namespace shellsound::acoustics
