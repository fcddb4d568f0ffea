#pragma once
// The generic acoustic domain mesh: tetrahedra filling the air between ANY closed object surface
// (or around an open one, a two-sided screen) and a sphere of radius R_ext, with a conforming
// spherical interface at R_pml, so that the Helmholtz + PML solver (docs/theory.md §3) sees
// the physical air (r < R_pml) and the PML shell (R_pml < r < R_ext) as two clean regions.
//
// The object's triangles are kept exactly as given (they become the domain's boundary faces one
// to one, so the Neumann data ρ ω² (φ·n) of the modal model maps onto them without
// interpolation); gmsh (4.8, built-in kernel, 3D Delaunay) meshes the two spheres and the volume.
// Element size: h_far = wavelength · element_order / points_per_wavelength in the air, graded
// from the object's size with a Distance + Threshold field; the PML uses h_far, or finer where
// `pml_layers` asks for more layers.
#include <Eigen/Core>
#include <vector>

#include "meshes/tri_mesh.h"

namespace shellsound::acoustics {

struct AcousticDomainSpec {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  // centre of the spheres
  double pml_inner_radius = 0;  // R_pml: where the PML starts; must exceed the object's bounding radius about center
  double outer_radius = 0;      // R_ext > R_pml
  double wavelength = 0;        // of the mode being solved (c / f)
  double points_per_wavelength = 0;   // target nodes per wavelength for the element order used (P2: elements = ppw/2)
  int element_order = 2;              // 1 or 2: only used to convert points to element size h = wavelength * order / ppw
  double surface_size_factor = 1.0;   // element size on the object relative to the far size; <1 refines near the object
  double min_size = 0;                // optional floor (0 = object's own mean edge length / 2)
  int pml_layers = 0;                 // 0: size from h; else at least this many element layers across the PML
  // An open object (a thin shell with free edges) as a two-sided screen: its triangles embedded
  // in the air, the air's vertices on them duplicated but along the free edges, so that each
  // triangle becomes two boundary faces (one per side) and the pressure may jump across it.
  bool open_screen = false;
};

struct TetDomainMesh {
  Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor> vertices;    // metres
  Eigen::Matrix<int, Eigen::Dynamic, 4, Eigen::RowMajor> tetrahedra;     // positively oriented (det>0), 0-based
  std::vector<int> tet_region;  // 0: physical air (r < R_pml), 1: PML
  // Faces on the object and on R_ext, all with normals pointing out of the air domain.
  Eigen::Matrix<int, Eigen::Dynamic, 3, Eigen::RowMajor> boundary_triangles;
  std::vector<int> boundary_tag;  // 1: object surface (normal points into the object, i.e. out of the air), 2: outer sphere R_ext
  // For every vertex of the input object, its index in `vertices` (-1 for a vertex no triangle
  // uses). The object's used vertices come first, in input order, with bit-identical
  // coordinates; so for an object without unused vertices this is the identity. The object's
  // boundary triangle k (boundary_tag == 1, the first object.num_triangles() rows) is input
  // triangle k with two vertices swapped.
  std::vector<int> object_vertex;
  // Open screens: the object's boundary triangle k is its + side (the side its normal points
  // to); row object.num_triangles() + k is its − side, on the duplicated vertices
  // (object_vertex_minus[v], = object_vertex[v] on the free edges).
  std::vector<int> object_vertex_minus;
  double h_far = 0, h_near = 0, h_pml = 0;  // the sizes the field asked for (m)
  double mesh_seconds = 0;
};

// Builds the mesh. Throws InputError for an inconsistent spec (non-positive wavelength or sizes,
// R_pml inside the object's bounding sphere, R_ext <= R_pml, a PML thinner than one element, a
// job estimated above 5e7 tetrahedra) or an object surface that is empty, non-manifold or open
// (unless spec.open_screen, for which it must be open and consistently oriented). Throws
// NumericalError when gmsh fails to tetrahedralize or had to change the object's triangles.
TetDomainMesh make_acoustic_domain(const TriMesh& object, const AcousticDomainSpec& spec);

// Unknowns of a P2 (Lagrange) field on the mesh: vertices + edges.
long long estimate_p2_unknowns(const TetDomainMesh& mesh);

// A cheap a-priori estimate of the tetrahedron count (from the volumes, the object's area and the
// size field; within about ±30 % of what make_acoustic_domain makes), so that a caller can refuse a
// job before meshing. Validates the spec like make_acoustic_domain. For Delaunay meshes the P2
// unknown count is about 1.4 times the tetrahedron count.
// surface_edge > 0 stands for the object's mean edge: the count for the object remeshed at that
// size (a screen's acoustic surface) without remeshing it.
long long estimate_tet_count(const TriMesh& object, const AcousticDomainSpec& spec, double surface_edge = 0);

}  // namespace shellsound::acoustics
