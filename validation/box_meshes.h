#pragma once
// Meshes of the box [0, L] × [−b/2, b/2] × [−h/2, h/2], the validation bar: its surface (for the
// tetrahedralizer) and a structured tetrahedral mesh (a uniform family for convergence rates).
#include "meshes/tetrahedralize.h"
#include "meshes/tri_mesh.h"

namespace shellsound {

// A box surface [0, L] × [−b/2, b/2] × [−h/2, h/2], structured triangles of edge ≈ `spacing`
// (alternating diagonals), outward.
TriMesh make_box_surface(double L, double b, double h, double spacing);

// A structured tetrahedral mesh of the same box: n cells through h (cubes of edge h/n, the box's
// sides multiples of it), each cube cut into the 6 Kuhn tetrahedra along its main diagonal
// (conforming), so that n = 1, 2, 3, ... is a uniform family for convergence rates.
TetMesh make_box_tet_mesh(double L, double b, double h, int n);

}  // namespace shellsound
