#include "meshes/generators.h"

#include <gmsh.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <map>
#include <array>
#include <cmath>
#include <functional>
#include <unordered_map>

#include "common/error.h"
#include "meshes/gmsh_surface.h"
#include "meshes/mesh_checks.h"
#include "meshes/mesh_io.h"

namespace shellsound {
namespace {

void require(bool ok, const std::string& problem, const std::string& fix) {
  if (!ok) throw InputError(problem, fix);
}

void require_positive(double x, const std::string& what, const std::string& name) {
  require(std::isfinite(x) && x > 0, what + ": " + name + " must be positive (got " + std::to_string(x) + ")",
          "give a positive " + name + " in metres");
}

// Target edge length. An equilateral triangle of edge h has area (sqrt(3)/4) h^2, so T triangles
// tile area A when h = sqrt(4 A / (sqrt(3) T)).
double edge_length_for(const MeshSize& size, double area, const std::string& what) {
  require(size.algorithm == 1 || size.algorithm == 2 || size.algorithm == 5 || size.algorithm == 6,
          what + ": gmsh 2D algorithm " + std::to_string(size.algorithm) + " does not make plain triangles",
          "use 6 (Frontal-Delaunay), 5 (Delaunay), 1 (MeshAdapt) or 2 (automatic)");
  double h = 0;
  if (size.edge_length > 0) h = size.edge_length;
  else if (size.triangles > 0) h = std::sqrt(4 * area / (std::sqrt(3.0) * size.triangles));
  require(h > 0 && std::isfinite(h), what + ": no mesh size given", "give an edge length or a triangle count");
  const double expected = area / (std::sqrt(3.0) / 4 * h * h);
  require(expected <= 2e7,
          what + ": edge length " + std::to_string(h) + " m would make about " + std::to_string(long(expected)) +
              " triangles",
          "choose a larger edge length or fewer triangles (at most 2e7)");
  return h;
}

// Builds the CAD model with `build` (OpenCASCADE kernel, synchronized by it), meshes its
// surfaces with edge length h and returns the triangles, consistently oriented with normals
// pointing away from `inside` on average and checked like any input mesh.
TriMesh mesh_with_gmsh(const std::string& what, double h, const MeshSize& size, const Eigen::Vector3d& inside,
                       bool closed, const std::function<void()>& build) {
  GmshSession session("shellsound_" + what);
  TriMesh mesh;
  const int algorithm = size.algorithm;
  try {
    build();
    gmsh::option::setNumber("Mesh.Algorithm", algorithm);
    gmsh::option::setNumber("Mesh.MeshSizeMax", h);
    gmsh::option::setNumber("Mesh.MeshSizeMin", 0.5 * h * std::min(1.0, size.junction_refinement));
    if (size.junction_refinement < 1) {
      // Junctions where two faces meet at a crease (the can's bottom edge) carry a bending
      // boundary layer of width ~ sqrt(R t); grade the size there to h·ratio, growing back to h
      // at a slope of 1/6 (Distance + Threshold fields).
      std::vector<double> junctions;
      gmsh::vectorpair curves;
      gmsh::model::getEntities(curves, 1);
      for (const auto& [dim, tag] : curves) {
        std::vector<int> up, down;
        gmsh::model::getAdjacencies(1, tag, up, down);
        std::sort(up.begin(), up.end());
        if (std::unique(up.begin(), up.end()) - up.begin() >= 2) junctions.push_back(tag);
      }
      if (!junctions.empty()) {
        const double h_min = h * size.junction_refinement;
        const int distance = gmsh::model::mesh::field::add("Distance");
        gmsh::model::mesh::field::setNumbers(distance, "CurvesList", junctions);
        gmsh::model::mesh::field::setNumber(distance, "NumPointsPerCurve", 200);
        const int threshold = gmsh::model::mesh::field::add("Threshold");
        gmsh::model::mesh::field::setNumber(threshold, "InField", distance);
        gmsh::model::mesh::field::setNumber(threshold, "SizeMin", h_min);
        gmsh::model::mesh::field::setNumber(threshold, "SizeMax", h);
        gmsh::model::mesh::field::setNumber(threshold, "DistMin", 2 * h_min);
        gmsh::model::mesh::field::setNumber(threshold, "DistMax", 2 * h_min + 6 * (h - h_min));
        gmsh::model::mesh::field::setAsBackgroundMesh(threshold);
      }
    }
    // The target h already resolves the (smooth, large-radius) shapes; curvature refinement
    // would only make the triangle count miss its target.
    gmsh::option::setNumber("Mesh.MeshSizeFromCurvature", 0);
    gmsh::option::setNumber("Mesh.MeshSizeFromPoints", 0);
    // Curves shorter than a few h (the cymbal's hole) are split finer than h (at least
    // Mesh.MinimumCirclePoints); extending those sizes into the surface, through the strongly
    // anisotropic parametrization near a sphere's pole, would double the triangle count.
    gmsh::option::setNumber("Mesh.MeshSizeExtendFromBoundary", 0);
    gmsh::option::setNumber("Mesh.Smoothing", 5);  // Laplacian passes: min angle 8° -> 12° near the cymbal's hole
    gmsh::model::mesh::generate(2);
    // Periodic surfaces (the sphere's and cylinder's seams) can leave coincident node copies.
    gmsh::model::mesh::removeDuplicateNodes();

    mesh = current_model_triangles(what);
  } catch (const std::string& e) {  // gmsh 4.8 throws its error message as a std::string
    throw NumericalError("gmsh failed to mesh the " + what + ": " + e);
  }

  // Each CAD face comes out with its own parametric orientation; unify them, then choose the
  // global sign from the flux sum  Σ_t (n_t A_t)·(c_t − inside)  (positive = facing away).
  orient_consistently(mesh, "generated " + what);
  double flux = 0;
  for (int t = 0; t < mesh.num_triangles(); ++t) {
    const Eigen::Vector3d a = mesh.vertices.row(mesh.triangles(t, 0));
    const Eigen::Vector3d b = mesh.vertices.row(mesh.triangles(t, 1));
    const Eigen::Vector3d c = mesh.vertices.row(mesh.triangles(t, 2));
    flux += (b - a).cross(c - a).dot((a + b + c) / 3 - inside);
  }
  if (flux < 0) mesh.triangles.col(1).swap(mesh.triangles.col(2));

  MeshCheckOptions check;
  check.require_closed = closed;
  check.units = LengthUnit::m;  // generated in metres: any size the user asked for is meant
  check.source = "generated " + what;
  const MeshReport report = check_and_prepare_mesh(mesh, check);
  if (report.closed != closed)
    throw NumericalError("gmsh made " + std::string(report.closed ? "a closed" : "an open") + " mesh for the " +
                         what + " (" + std::to_string(report.boundary_edges) + " boundary edges)");
  return mesh;
}

// Keeps only the faces of `keep` kinds (gmsh type names such as "Sphere", "Cylinder") of the
// synchronized OpenCASCADE model, dropping volumes and other faces but not the curves they
// share with kept faces, so that the remaining surfaces stay conforming.
void keep_faces(const std::function<bool(int tag, const std::string& type)>& keep) {
  gmsh::model::occ::synchronize();
  gmsh::vectorpair volumes, faces, drop;
  gmsh::model::getEntities(volumes, 3);
  gmsh::model::getEntities(faces, 2);
  for (const auto& f : faces) {
    std::string type;
    gmsh::model::getType(2, f.second, type);
    if (!keep(f.second, type)) drop.push_back(f);
  }
  gmsh::model::occ::remove(volumes, /*recursive=*/false);
  gmsh::model::occ::remove(drop, /*recursive=*/false);
  gmsh::model::occ::synchronize();
}

}  // namespace

namespace {
// Icosahedron: the 12 cyclic permutations of (0, ±1, ±φ) (unnormalized), faces listed
// counter-clockwise seen from outside.
void icosahedron(std::vector<Eigen::Vector3d>& v, std::vector<std::array<int, 3>>& f) {
  const double phi = (1 + std::sqrt(5.0)) / 2;
  v = {{-1, phi, 0}, {1, phi, 0},  {-1, -phi, 0}, {1, -phi, 0}, {0, -1, phi}, {0, 1, phi},
       {0, -1, -phi}, {0, 1, -phi}, {phi, 0, -1}, {phi, 0, 1},  {-phi, 0, -1}, {-phi, 0, 1}};
  f = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11}, {1, 5, 9},  {5, 11, 4},
       {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6},  {3, 6, 8},
       {3, 8, 9},  {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
}

TriMesh scaled_mesh(const std::vector<Eigen::Vector3d>& v, const std::vector<std::array<int, 3>>& f, double radius) {
  TriMesh mesh;
  mesh.vertices.resize(Eigen::Index(v.size()), 3);
  for (size_t k = 0; k < v.size(); ++k) mesh.vertices.row(Eigen::Index(k)) = radius * v[k].normalized().transpose();
  mesh.triangles.resize(Eigen::Index(f.size()), 3);
  for (size_t k = 0; k < f.size(); ++k) mesh.triangles.row(Eigen::Index(k)) << f[k][0], f[k][1], f[k][2];
  return mesh;
}
}  // namespace

TriMesh make_geodesic_sphere(double radius, int frequency) {
  require_positive(radius, "geodesic sphere", "radius");
  require(frequency >= 1 && frequency <= 500,
          "geodesic sphere: frequency must be 1..500 (got " + std::to_string(frequency) + ")",
          "20 k^2 triangles: k = 31 gives 19220");
  std::vector<Eigen::Vector3d> corner, v;
  std::vector<std::array<int, 3>> faces, f;
  icosahedron(corner, faces);
  // Each face's barycentric grid point (k - i - j, i, j)/k; points on shared edges and corners
  // are keyed by their nonzero (corner, weight) pairs, so neighbouring faces share them exactly.
  std::map<std::vector<std::pair<int, int>>, int> index;
  const int k = frequency;
  for (const auto& face : faces) {
    auto point = [&](int i, int j) {
      std::vector<std::pair<int, int>> key;
      const int w[3] = {k - i - j, i, j};
      for (int c = 0; c < 3; ++c)
        if (w[c] > 0) key.emplace_back(face[c], w[c]);
      std::sort(key.begin(), key.end());
      const auto it = index.find(key);
      if (it != index.end()) return it->second;
      Eigen::Vector3d p = Eigen::Vector3d::Zero();
      for (const auto& [c, wc] : key) p += double(wc) / k * corner[size_t(c)];
      v.push_back(p);
      return index[key] = int(v.size()) - 1;
    };
    for (int i = 0; i < k; ++i)
      for (int j = 0; i + j < k; ++j) {
        f.push_back({point(i, j), point(i + 1, j), point(i, j + 1)});
        if (i + j < k - 1) f.push_back({point(i + 1, j), point(i + 1, j + 1), point(i, j + 1)});
      }
  }
  return scaled_mesh(v, f, radius);
}

TriMesh make_icosphere(double radius, int subdivisions) {
  require_positive(radius, "icosphere", "radius");
  require(subdivisions >= 0 && subdivisions <= 9,
          "icosphere: subdivisions must be 0..9 (got " + std::to_string(subdivisions) + ")",
          "use at most 9 (20 * 4^9 = 5.2M triangles)");
  std::vector<Eigen::Vector3d> v;
  std::vector<std::array<int, 3>> f;
  icosahedron(v, f);
  for (auto& p : v) p.normalize();
  for (int s = 0; s < subdivisions; ++s) {
    // Split every triangle in four through its edge midpoints, shared between neighbours.
    std::unordered_map<long long, int> midpoint;
    auto mid = [&](int a, int b) {
      const long long key = (long long)std::min(a, b) << 32 | (long long)std::max(a, b);
      const auto it = midpoint.find(key);
      if (it != midpoint.end()) return it->second;
      v.push_back((v[size_t(a)] + v[size_t(b)]).normalized());
      return midpoint[key] = int(v.size()) - 1;
    };
    std::vector<std::array<int, 3>> next;
    next.reserve(4 * f.size());
    for (const auto& t : f) {
      const int ab = mid(t[0], t[1]), bc = mid(t[1], t[2]), ca = mid(t[2], t[0]);
      next.push_back({t[0], ab, ca});
      next.push_back({t[1], bc, ab});
      next.push_back({t[2], ca, bc});
      next.push_back({ab, bc, ca});
    }
    f.swap(next);
  }
  return scaled_mesh(v, f, radius);
}

TriMesh make_sphere(double radius, const MeshSize& size) {
  require_positive(radius, "sphere", "radius");
  const double h = edge_length_for(size, 4 * M_PI * radius * radius, "sphere");
  return mesh_with_gmsh("sphere", h, size, Eigen::Vector3d::Zero(), true, [&] {
    gmsh::model::occ::addSphere(0, 0, 0, radius);
    keep_faces([](int, const std::string&) { return true; });  // the boundary of the ball
  });
}

TriMesh make_plate(double a, double b, const MeshSize& size) {
  require_positive(a, "plate", "side a");
  require_positive(b, "plate", "side b");
  const double h = edge_length_for(size, a * b, "plate");
  // "Inside" below the plate: normals +z.
  return mesh_with_gmsh("plate", h, size, {0, 0, -(a + b)}, false, [&] {
    gmsh::model::occ::addRectangle(-a / 2, -b / 2, 0, a, b);
    gmsh::model::occ::synchronize();
  });
}

TriMesh make_disc(double radius, const MeshSize& size) {
  require_positive(radius, "disc", "radius");
  const double h = edge_length_for(size, M_PI * radius * radius, "disc");
  return mesh_with_gmsh("disc", h, size, {0, 0, -radius}, false, [&] {
    gmsh::model::occ::addDisk(0, 0, 0, radius, radius);
    gmsh::model::occ::synchronize();
  });
}

TriMesh make_can(double radius, double height, const MeshSize& size) {
  require_positive(radius, "can", "radius");
  require_positive(height, "can", "height");
  const double area = 2 * M_PI * radius * height + M_PI * radius * radius;
  const double h = edge_length_for(size, area, "can");
  // The cylinder's lateral face and bottom disc share the bottom circle, so the mesh is
  // conforming there; the top disc is dropped (open top). Normals face out of the can.
  return mesh_with_gmsh("can", h, size, {0, 0, height / 2}, false, [&] {
    gmsh::model::occ::addCylinder(0, 0, 0, 0, 0, height, radius);
    keep_faces([&](int tag, const std::string& type) {
      if (type != "Plane") return true;
      double x, y, z;
      gmsh::model::occ::getCenterOfMass(2, tag, x, y, z);
      return z < height / 2;  // the bottom
    });
  });
}

TriMesh make_bowl(double rim_radius, double depth, const MeshSize& size) {
  require_positive(rim_radius, "bowl", "rim radius");
  require_positive(depth, "bowl", "depth");
  require(depth <= rim_radius, "bowl: depth " + std::to_string(depth) + " exceeds the rim radius " +
                                   std::to_string(rim_radius) + " (more than a hemisphere)",
          "give a depth of at most the rim radius");
  // Sphere through the rim circle (a, d) and the bottom (0, 0): a^2 + (R - d)^2 = R^2.
  const double R = (rim_radius * rim_radius + depth * depth) / (2 * depth);
  const double h = edge_length_for(size, 2 * M_PI * R * depth, "bowl");  // zone area 2πR·d
  // Latitudes on the sphere centred at (0, 0, R): bottom at -π/2, rim where R sin(lat) = d - R.
  const double rim_latitude = std::asin(std::clamp((depth - R) / R, -1.0, 1.0));
  return mesh_with_gmsh("bowl", h, size, {0, 0, R}, false, [&] {
    gmsh::model::occ::addSphere(0, 0, R, R, -1, -M_PI / 2, rim_latitude);
    keep_faces([](int, const std::string& type) { return type != "Plane"; });
  });
}

TriMesh make_cymbal(double radius, double dome_height, double hole_radius, const MeshSize& size) {
  require_positive(radius, "cymbal", "radius");
  require_positive(dome_height, "cymbal", "dome height");
  require_positive(hole_radius, "cymbal", "hole radius");
  require(dome_height <= radius, "cymbal: dome height exceeds the radius (more than a hemisphere)",
          "give a dome height of at most the radius");
  require(hole_radius < radius, "cymbal: hole radius " + std::to_string(hole_radius) +
                                    " is not smaller than the radius " + std::to_string(radius),
          "give a hole radius smaller than the radius");
  // Rim circle at z = 0, apex (were there no hole) at z = dome_height, on the sphere of radius
  // R = (a^2 + H^2) / (2H) centred at (0, 0, H - R). Its zone between the rim and the hole has
  // area 2πR (z_hole - z_rim) with z_hole - z_rim = sqrt(R^2 - r_hole^2) - (R - H).
  const double R = (radius * radius + dome_height * dome_height) / (2 * dome_height);
  const double zone_height = std::sqrt(R * R - hole_radius * hole_radius) - (R - dome_height);
  const double h = edge_length_for(size, 2 * M_PI * R * zone_height, "cymbal");
  const double rim_latitude = std::asin(std::clamp((R - dome_height) / R, -1.0, 1.0));
  const double hole_latitude = std::acos(hole_radius / R);
  return mesh_with_gmsh("cymbal", h, size, {0, 0, dome_height - R}, false, [&] {
    gmsh::model::occ::addSphere(0, 0, dome_height - R, R, -1, rim_latitude, hole_latitude);
    keep_faces([](int, const std::string& type) { return type != "Plane"; });
  });
}


const std::vector<std::string>& shape_names() {
  static const std::vector<std::string> names = {"sphere", "icosphere", "plate", "disc", "can", "bowl", "cymbal"};
  return names;
}

std::vector<std::string> shape_parameter_names(const std::string& shape) {
  static const std::map<std::string, std::vector<std::string>> params = {
      {"sphere", {"radius"}},
      {"icosphere", {"radius", "subdivisions", "frequency"}},
      {"plate", {"a", "b"}},
      {"disc", {"radius"}},
      {"can", {"radius", "height"}},
      {"bowl", {"rim_radius", "depth"}},
      {"cymbal", {"radius", "dome_height", "hole_radius"}}};
  const auto it = params.find(shape);
  if (it == params.end()) return {};
  std::vector<std::string> names = it->second;
  if (shape != "icosphere") names.insert(names.end(), {"triangles", "edge_length", "junction_refinement"});
  return names;
}

void set_shape_parameter(ShapeSpec& spec, const std::string& name, double value) {
  const std::vector<std::string> allowed = shape_parameter_names(spec.shape);
  if (allowed.empty())
    throw InputError("unknown shape '" + spec.shape + "'", "use sphere, icosphere, plate, disc, can, bowl or cymbal");
  if (std::find(allowed.begin(), allowed.end(), name) == allowed.end()) {
    std::string list;
    for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
    throw InputError(spec.shape + " takes no parameter '" + name + "'", "use " + list);
  }
  if (!std::isfinite(value)) throw InputError(name + " is not finite", "give a finite number");
  const bool count = name == "triangles" || name == "subdivisions" || name == "frequency";
  if (count && value != std::floor(value)) throw InputError(name + " must be a whole number", "give an integer");
  if (name == "junction_refinement" ? !(value > 0 && value <= 1) : (name == "frequency" ? value < 0 : !(value > 0)))
    throw InputError(name + " = " + std::to_string(value) + " is out of range",
                     name == "junction_refinement" ? "give a fraction in (0, 1]" : "give a positive value (metres for lengths)");
  if (name == "radius") spec.radius = value;
  else if (name == "height") spec.height = value;
  else if (name == "a") spec.a = value;
  else if (name == "b") spec.b = value;
  else if (name == "depth") spec.depth = value;
  else if (name == "rim_radius") spec.rim_radius = value;
  else if (name == "dome_height") spec.dome_height = value;
  else if (name == "hole_radius") spec.hole_radius = value;
  else if (name == "subdivisions") spec.subdivisions = int(value);
  else if (name == "frequency") spec.frequency = int(value);
  else if (name == "triangles") spec.size.triangles = int(value);
  else if (name == "edge_length") spec.size.edge_length = value;
  else if (name == "junction_refinement") spec.size.junction_refinement = value;
}

TriMesh make_shape(const ShapeSpec& a) {
  MeshSize size = a.size;
  if (a.shape != "icosphere" && size.edge_length <= 0 && size.triangles <= 0) size.triangles = 20000;
  if (a.shape == "icosphere")
    return a.frequency > 0 ? make_geodesic_sphere(a.radius, a.frequency) : make_icosphere(a.radius, a.subdivisions);
  if (a.shape == "sphere") return make_sphere(a.radius, size);
  if (a.shape == "plate") return make_plate(a.a, a.b, size);
  if (a.shape == "disc") return make_disc(a.radius, size);
  if (a.shape == "can") return make_can(a.radius, a.height, size);
  if (a.shape == "bowl") return make_bowl(a.rim_radius, a.depth, size);
  if (a.shape == "cymbal") return make_cymbal(a.radius, a.dome_height, a.hole_radius, size);
  throw InputError("unknown shape '" + a.shape + "'", "use sphere, icosphere, plate, disc, can, bowl or cymbal");
}

}  // namespace shellsound
