#pragma once
// Shape generators. All but the icosphere go through the gmsh C++ API and mesh with the
// Frontal-Delaunay algorithm (unstructured) by default. Sizes in metres. Each generator takes a
// target edge length, or a target triangle count from which the edge length is derived
// (h = sqrt(4 A / (sqrt(3) T)) for surface area A).
#include <map>
#include <string>
#include <vector>

#include "meshes/tri_mesh.h"

namespace shellsound {

struct MeshSize {
  double edge_length = 0;  // > 0: use it
  int triangles = 0;       // > 0 and edge_length == 0: derive the edge length from it
  int algorithm = 6;       // gmsh Mesh.Algorithm: 6 Frontal-Delaunay, 5 Delaunay, 1 MeshAdapt
  // < 1: edge length at creases where two faces meet (the can's bottom edge), as a fraction of
  // the edge length, graded back to it away from the crease. The triangle-count target ignores it.
  double junction_refinement = 1.0;
};

TriMesh make_icosphere(double radius, int subdivisions);              // 20 * 4^s triangles
// Class-I geodesic sphere: each icosahedron face split into k² triangles, projected; 20 k².
TriMesh make_geodesic_sphere(double radius, int frequency);
TriMesh make_sphere(double radius, const MeshSize& size);             // closed
TriMesh make_plate(double a, double b, const MeshSize& size);         // a (x) by b (y), z = 0
TriMesh make_disc(double radius, const MeshSize& size);               // z = 0
// Open top, closed bottom at z = 0, axis along z (the default object of docs/theory.md §0: 0.08, 0.2).
TriMesh make_can(double radius, double height, const MeshSize& size);
// A spherical-cap bowl, open at the top: rim radius a, depth d (0 < d <= a gives at most a
// hemisphere), on the sphere of radius R = (a^2 + d^2) / (2 d); the bottom touches z = 0.
TriMesh make_bowl(double rim_radius, double depth, const MeshSize& size);
// A shallow spherical dome of outer radius `radius`, dome height `dome_height`, with a centre
// hole of radius `hole_radius`.
TriMesh make_cymbal(double radius, double dome_height, double hole_radius, const MeshSize& size);


// A generator by name with its parameters, as `shellsound mesh` and scene files give them.
// Parameters not given keep these defaults (metres); "triangles" or "edge_length" set the size
// (neither: 20000 triangles), "subdivisions" / "frequency" the icosphere.
struct ShapeSpec {
  std::string shape;  // sphere icosphere plate disc can bowl cymbal
  double radius = 0.1, height = 0.2, a = 0.3, b = 0.3, depth = 0.05, rim_radius = 0.1, dome_height = 0.02,
         hole_radius = 0.006;
  int subdivisions = 4, frequency = 0;
  MeshSize size;
};
const std::vector<std::string>& shape_names();
// The parameter names `shape` takes (including the size keys); empty for an unknown shape.
std::vector<std::string> shape_parameter_names(const std::string& shape);
// Sets a named parameter; throws InputError for a name the shape does not take or a bad value.
void set_shape_parameter(ShapeSpec& spec, const std::string& name, double value);
TriMesh make_shape(const ShapeSpec& spec);

}  // namespace shellsound
