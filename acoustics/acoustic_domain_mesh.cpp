#include "acoustics/acoustic_domain_mesh.h"

#include <gmsh.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <sstream>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <utility>

#include "common/error.h"
#include "common/format.h"
#include "common/log.h"
#include "meshes/gmsh_surface.h"
#include "meshes/mesh_io.h"

namespace shellsound::acoustics {
namespace {

constexpr double kPi = 3.141592653589793238462643383279502884;

// Size growth away from the object: the Threshold field goes from h_near to h_far over a
// distance (h_far - h_near) / kGrading, i.e. neighbouring elements differ by about a third.
constexpr double kGrading = 1.0 / 3.0;

// gmsh's 3D Delaunay refinement stops when every circumradius is below the local size, which
// leaves the mean tetrahedron edge about 1.3 times the size asked for (measured with gmsh 4.8.4:
// 1.28-1.33 in uniform regions). The field asks for h / kDelaunayEdgeRatio so that the mean edge,
// and with it the points per wavelength, is what the spec says.
constexpr double kDelaunayEdgeRatio = 1.3;

// Tetrahedra per unit of ∫ dV / h³ (h the mean edge length). A regular tetrahedron of edge h fills
// h³ / (6√2), i.e. 8.49 per h³; gmsh 4.8's Delaunay meshes here made 10.1-11.8 (spheres in
// spheres, graded and uniform, 4k-340k tetrahedra).
constexpr double kTetsPerCubicEdge = 11.0;

constexpr double kMaxTets = 5e7;

// What validation learns about the object and the sizes it implies.
struct Plan {
  double bounding_radius = 0;  // about spec.center
  double object_volume = 0;    // |enclosed volume|
  double object_area = 0;
  double mean_edge = 0;
  double h_far = 0, h_near = 0, h_pml = 0, h_min = 0;
  double grading_distance = 0;  // DistMax of the Threshold field
  // Connected components of the object: their triangles and whether they are outward oriented.
  std::vector<std::vector<int>> component_triangles;
  std::vector<bool> component_outward;
  std::vector<bool> vertex_used;
};

void require(bool ok, const std::string& problem, const std::string& fix) {
  if (!ok) throw InputError(problem, fix);
}

Plan validate(const TriMesh& object, const AcousticDomainSpec& spec, double surface_edge = 0) {
  const std::string who = "acoustic domain mesh: ";
  auto positive = [&](double x, const std::string& name, const std::string& fix) {
    require(std::isfinite(x) && x > 0, who + name + " must be positive (got " + short_number(x) + ")", fix);
  };
  positive(spec.wavelength, "wavelength", "give the wavelength c / f of the mode in metres (> 0)");
  positive(spec.points_per_wavelength, "points_per_wavelength",
           "give the target nodes per wavelength (e.g. 10 for P2 elements)");
  require(spec.element_order == 1 || spec.element_order == 2,
          who + "element_order must be 1 or 2 (got " + std::to_string(spec.element_order) + ")",
          "use 1 for linear or 2 for quadratic elements");
  positive(spec.surface_size_factor, "surface_size_factor", "use 1 (same size as far away) or less to refine near the object");
  require(std::isfinite(spec.min_size) && spec.min_size >= 0, who + "min_size must be >= 0 (got " + short_number(spec.min_size) + ")",
          "give 0 for the default (half the object's mean edge) or a positive floor in metres");
  require(spec.pml_layers >= 0 && spec.pml_layers <= 1000,
          who + "pml_layers must be 0..1000 (got " + std::to_string(spec.pml_layers) + ")",
          "give 0 to size the PML like the air, or the number of element layers wanted across it");
  require(spec.center.allFinite(), who + "the centre of the spheres is not finite", "give a finite centre");
  positive(spec.pml_inner_radius, "pml_inner_radius", "give the radius R_pml where the PML starts, in metres");
  positive(spec.outer_radius, "outer_radius", "give the outer radius R_ext of the PML, in metres");

  // The object: a closed, manifold, consistently oriented surface.
  require(object.num_triangles() > 0 && object.num_vertices() > 0, who + "the object surface has no triangles",
          "give the object's closed surface mesh");
  require(object.vertices.allFinite(), who + "the object has non-finite vertex coordinates", "repair the mesh");
  require(object.triangles.minCoeff() >= 0 && object.triangles.maxCoeff() < object.num_vertices(),
          who + "the object's triangles index vertices out of range", "repair the mesh (0-based indices)");
  const EdgeTopology topo = build_edge_topology(object);  // throws InputError when non-manifold
  if (spec.open_screen)
    require(topo.num_boundary_edges > 0, who + "open_screen was asked for a closed surface",
            "mesh the air around a closed surface without open_screen");
  require(spec.open_screen || topo.num_boundary_edges == 0,
          who + "the object surface is open (" + std::to_string(topo.num_boundary_edges) +
              " boundary edges); the generic path meshes the air around a closed surface",
          "close the surface (a solid's or closed shell's outer surface), or mesh an open thin shell as a "
          "two-sided screen (AcousticDomainSpec::open_screen, what `shellsound transfer` does for open shells)");
  for (const auto& e : topo.edges) {
    if (e.tri[1] < 0) continue;  // a free edge of an open screen
    // Both triangles of a closed, consistently oriented surface traverse a shared edge in
    // opposite directions.
    auto forward = [&](int t, int local) {
      const int u = object.triangles(t, (local + 1) % 3);
      return u == e.v0;
    };
    require(forward(e.tri[0], e.local[0]) != forward(e.tri[1], e.local[1]),
            who + "the object surface is not consistently oriented (at the edge between vertices " +
                std::to_string(e.v0) + " and " + std::to_string(e.v1) + ")",
            "orient the triangles consistently (check_and_prepare_mesh does it)");
  }

  Plan plan;
  plan.vertex_used.assign(size_t(object.num_vertices()), false);
  for (int t = 0; t < object.num_triangles(); ++t)
    for (int i = 0; i < 3; ++i) plan.vertex_used[size_t(object.triangles(t, i))] = true;
  for (int v = 0; v < object.num_vertices(); ++v)
    if (plan.vertex_used[size_t(v)])
      plan.bounding_radius =
          std::max(plan.bounding_radius, (object.vertices.row(v).transpose() - spec.center).norm());
  plan.mean_edge = mean_edge_length(object, topo);
  plan.object_area = surface_area(object);

  // Connected components, each with its orientation (the sign of its enclosed volume).
  int n_components = 0;
  const std::vector<int> component = triangle_components(object, &n_components);
  plan.component_triangles.assign(size_t(n_components), {});
  std::vector<double> component_volume(size_t(n_components), 0.0);
  for (int t = 0; t < object.num_triangles(); ++t) {
    const int c = component[size_t(t)];
    plan.component_triangles[size_t(c)].push_back(t);
    const Eigen::Vector3d a = object.vertices.row(object.triangles(t, 0));
    const Eigen::Vector3d b = object.vertices.row(object.triangles(t, 1));
    const Eigen::Vector3d d = object.vertices.row(object.triangles(t, 2));
    component_volume[size_t(c)] += a.dot(b.cross(d)) / 6;
  }
  for (double v : component_volume) {
    plan.component_outward.push_back(spec.open_screen || v > 0);  // a screen has no inside
    plan.object_volume += spec.open_screen ? 0.0 : std::abs(v);
  }

  const double R_pml = spec.pml_inner_radius, R_ext = spec.outer_radius;
  require(R_pml > plan.bounding_radius,
          who + "sample/PML radii inside the bounding sphere: R_pml = " + short_number(R_pml) +
              " m does not exceed the object's bounding radius " + short_number(plan.bounding_radius) +
              " m about the centre (" + short_number(spec.center.x()) + ", " + short_number(spec.center.y()) + ", " +
              short_number(spec.center.z()) + ")",
          "choose pml_inner_radius above " + short_number(plan.bounding_radius) +
              " m (a quarter wavelength more is a good start), or centre the spheres on the object");
  require(R_ext > R_pml, who + "outer_radius R_ext = " + short_number(R_ext) + " m is not larger than R_pml = " + short_number(R_pml) + " m",
          "choose outer_radius > pml_inner_radius (a PML about λ/4..λ/2 thick, docs/theory.md §3.4)");

  // Sizes (formulas for h in the header).
  plan.h_far = spec.wavelength * spec.element_order / spec.points_per_wavelength;
  const double thickness = R_ext - R_pml;
  require(spec.pml_layers > 0 || thickness >= plan.h_far,
          who + "the PML (R_ext - R_pml = " + short_number(thickness) + " m) is thinner than one element (h = " +
              short_number(plan.h_far) + " m)",
          "make outer_radius at least " + short_number(R_pml + plan.h_far) +
              " m, raise points_per_wavelength, or set pml_layers to resolve the PML explicitly");
  plan.h_pml = spec.pml_layers > 0 ? std::min(plan.h_far, thickness / spec.pml_layers) : plan.h_far;
  // Near the object: the requested fraction of h_far, but never coarser than the object's own
  // triangles (they are kept, and tetrahedra much larger than the faces they stand on are slivers).
  if (surface_edge > 0) plan.mean_edge = surface_edge;
  plan.h_min = spec.min_size > 0 ? spec.min_size : plan.mean_edge / 2;
  plan.h_near = std::max(std::min(spec.surface_size_factor * plan.h_far, plan.mean_edge), plan.h_min);
  plan.h_near = std::min(plan.h_near, plan.h_far);
  plan.h_min = std::min(plan.h_min, std::min(plan.h_near, plan.h_pml));
  plan.grading_distance = (plan.h_far - plan.h_near) / kGrading;
  return plan;
}

// ∫ dV / h³ over the air and the PML, for the a-priori count. The air at distance s from the
// object is taken from Steiner's formula for parallel bodies, dV = (A + 2 M s + 4π s²) ds, with
// the integrated mean curvature M of the sphere of the same area (M = sqrt(4π A)); beyond the
// graded layer h = h_far.
double cubic_size_integral(const Plan& plan, const AcousticDomainSpec& spec) {
  const double R_pml = spec.pml_inner_radius, R_ext = spec.outer_radius;
  const double air = 4.0 / 3.0 * kPi * R_pml * R_pml * R_pml - plan.object_volume;
  const double pml = 4.0 / 3.0 * kPi * (R_ext * R_ext * R_ext - R_pml * R_pml * R_pml);
  const double A = plan.object_area, M = std::sqrt(4 * kPi * A);
  double s = 0, volume = 0, integral = 0;
  while (volume < air && s < plan.grading_distance) {
    const double h = plan.h_near + kGrading * s;
    const double ds = std::min(0.05 * h, plan.grading_distance - s);
    const double dV = std::min((A + 2 * M * (s + ds / 2) + 4 * kPi * (s + ds / 2) * (s + ds / 2)) * ds, air - volume);
    const double hm = plan.h_near + kGrading * (s + ds / 2);
    integral += dV / (hm * hm * hm);
    volume += dV;
    s += ds;
  }
  integral += std::max(air - volume, 0.0) / std::pow(plan.h_far, 3);
  integral += pml / std::pow(plan.h_pml, 3);
  return integral;
}


// A sphere of radius R about c in gmsh's built-in kernel: six poles, twelve quarter circles and
// eight octant patches that lie on the sphere exactly. Returns the surface tags.
std::vector<int> add_geo_sphere(const Eigen::Vector3d& c, double R) {
  namespace geo = gmsh::model::geo;
  const int centre = geo::addPoint(c.x(), c.y(), c.z());
  const int p[6] = {geo::addPoint(c.x() + R, c.y(), c.z()), geo::addPoint(c.x(), c.y() + R, c.z()),
                    geo::addPoint(c.x() - R, c.y(), c.z()), geo::addPoint(c.x(), c.y() - R, c.z()),
                    geo::addPoint(c.x(), c.y(), c.z() + R), geo::addPoint(c.x(), c.y(), c.z() - R)};
  int equator[4], north[4], south[4];
  for (int i = 0; i < 4; ++i) equator[i] = geo::addCircleArc(p[i], centre, p[(i + 1) % 4]);
  for (int i = 0; i < 4; ++i) north[i] = geo::addCircleArc(p[i], centre, p[4]);
  for (int i = 0; i < 4; ++i) south[i] = geo::addCircleArc(p[i], centre, p[5]);
  std::vector<int> surfaces;
  for (int i = 0; i < 4; ++i) {
    const int j = (i + 1) % 4;
    surfaces.push_back(geo::addSurfaceFilling({geo::addCurveLoop({equator[i], north[j], -north[i]})}, -1, centre));
    surfaces.push_back(geo::addSurfaceFilling({geo::addCurveLoop({-equator[i], south[i], -south[j]})}, -1, centre));
  }
  return surfaces;
}

using FaceKey = std::array<int, 3>;
struct FaceKeyHash {
  size_t operator()(const FaceKey& k) const {
    return (size_t(k[0]) * 73856093u) ^ (size_t(k[1]) * 19349663u) ^ (size_t(k[2]) * 83492791u);
  }
};
FaceKey sorted_key(int a, int b, int c) {
  FaceKey k{a, b, c};
  std::sort(k.begin(), k.end());
  return k;
}

// Exact coordinates as a hash key (the object's nodes come back from gmsh unchanged).
using CoordKey = std::array<double, 3>;
struct CoordKeyHash {
  size_t operator()(const CoordKey& k) const {
    const std::hash<double> h;
    return h(k[0]) ^ (h(k[1]) * 31) ^ (h(k[2]) * 1000003);
  }
};
CoordKey coord_key(const Eigen::Vector3d& x) { return {x.x(), x.y(), x.z()}; }

// The screen's cut. Every tetrahedron stands on the object's triangles from one side: the side
// its fourth vertex is on, against the triangle's normal (b − a) × (d − a). Around each object
// vertex off the free edges, the tetrahedra fall into two groups joined through faces that are
// not object triangles (a union-find over them); the − group gets a copy of the vertex. On the
// free edges the fluid goes round the edge and the vertex stays one. Throws NumericalError when
// the groups are not two, or an object triangle has all three vertices on the free edges (it
// would stay an inner face: split it first).
void split_screen(const TriMesh& object, TetDomainMesh& out) {
  const EdgeTopology topo = build_edge_topology(object);
  std::vector<char> on_free_edge(size_t(object.num_vertices()), 0);
  for (const auto& e : topo.edges)
    if (e.tri[1] < 0) on_free_edge[size_t(e.v0)] = on_free_edge[size_t(e.v1)] = 1;
  // Object triangle of each face key; the tetrahedra on its + side.
  std::unordered_map<FaceKey, int, FaceKeyHash> object_face;
  for (int f = 0; f < object.num_triangles(); ++f) {
    const int a = object.triangles(f, 0), b = object.triangles(f, 1), d = object.triangles(f, 2);
    if (on_free_edge[size_t(a)] && on_free_edge[size_t(b)] && on_free_edge[size_t(d)])
      throw NumericalError("open screen: triangle " + std::to_string(f) +
                           " has all three vertices on the free edge, so the cut cannot separate its two sides");
    object_face[sorted_key(out.object_vertex[size_t(a)], out.object_vertex[size_t(b)], out.object_vertex[size_t(d)])] = f;
  }
  const Eigen::Index n_tets = out.tetrahedra.rows();
  // Tetrahedra around each cut vertex (mesh index), and the vertex's object index.
  std::unordered_map<int, int> object_of_mesh_vertex;
  for (int v = 0; v < object.num_vertices(); ++v)
    if (out.object_vertex[size_t(v)] >= 0 && !on_free_edge[size_t(v)]) object_of_mesh_vertex[out.object_vertex[size_t(v)]] = v;
  std::unordered_map<int, std::vector<int>> tets_at;
  for (Eigen::Index t = 0; t < n_tets; ++t)
    for (int i = 0; i < 4; ++i)
      if (object_of_mesh_vertex.count(out.tetrahedra(t, i))) tets_at[out.tetrahedra(t, i)].push_back(int(t));
  out.object_vertex_minus = out.object_vertex;
  std::vector<double> xyz(out.vertices.data(), out.vertices.data() + out.vertices.size());
  struct Replacement {
    int tet, corner, vertex;
  };
  std::vector<Replacement> replacements;  // applied after all vertices are analysed on the original indices
  for (auto& [vertex, tets] : tets_at) {
    const int v_object = object_of_mesh_vertex.at(vertex);
    // Union-find over this vertex's tetrahedra through their shared faces at the vertex that are
    // not object triangles; the object triangles at the vertex tell each tetrahedron's side.
    std::vector<int> parent(tets.size()), side(tets.size(), 0);  // side: +1, −1, 0 (not on the cut)
    for (size_t i = 0; i < tets.size(); ++i) parent[i] = int(i);
    auto find = [&](int i) {
      while (parent[size_t(i)] != i) i = parent[size_t(i)] = parent[size_t(parent[size_t(i)])];
      return i;
    };
    std::unordered_map<FaceKey, int, FaceKeyHash> first_with_face;
    for (size_t i = 0; i < tets.size(); ++i) {
      const int t = tets[i];
      for (int skip = 0; skip < 4; ++skip) {
        if (out.tetrahedra(t, skip) == vertex) continue;  // faces at the vertex only
        int v[3], k = 0;
        for (int j = 0; j < 4; ++j)
          if (j != skip) v[k++] = out.tetrahedra(t, j);
        const FaceKey key = sorted_key(v[0], v[1], v[2]);
        const auto cut = object_face.find(key);
        if (cut != object_face.end()) {
          const int f = cut->second;
          const Eigen::Vector3d xa = object.vertices.row(object.triangles(f, 0));
          const Eigen::Vector3d xb = object.vertices.row(object.triangles(f, 1));
          const Eigen::Vector3d xd = object.vertices.row(object.triangles(f, 2));
          const Eigen::Vector3d apex = out.vertices.row(out.tetrahedra(t, skip));
          side[i] = (xb - xa).cross(xd - xa).dot(apex - xa) > 0 ? 1 : -1;
          continue;
        }
        const auto [it, inserted] = first_with_face.emplace(key, int(i));
        if (!inserted) parent[size_t(find(int(i)))] = find(it->second);
      }
    }
    std::unordered_map<int, int> root_side;  // root -> +1 / −1
    bool consistent = true;
    for (size_t i = 0; i < tets.size(); ++i) {
      if (!side[i]) continue;
      const auto [it, inserted] = root_side.emplace(find(int(i)), side[i]);
      if (!inserted && it->second != side[i]) consistent = false;
    }
    std::unordered_set<int> roots;
    for (size_t i = 0; i < tets.size(); ++i) roots.insert(find(int(i)));
    if (!consistent || roots.size() != 2 || root_side.size() != 2)
      throw NumericalError("open screen: the tetrahedra around object vertex " + std::to_string(v_object) +
                           " are not cut in two by the surface (" + std::to_string(roots.size()) + " groups)");
    const int copy = int(xyz.size() / 3);
    for (int k = 0; k < 3; ++k) xyz.push_back(out.vertices(vertex, k));
    for (size_t i = 0; i < tets.size(); ++i)
      if (root_side.at(find(int(i))) < 0)
        for (int j = 0; j < 4; ++j)
          if (out.tetrahedra(tets[i], j) == vertex) replacements.push_back({tets[i], j, copy});
    out.object_vertex_minus[size_t(v_object)] = copy;
  }
  for (const Replacement& r : replacements) out.tetrahedra(r.tet, r.corner) = r.vertex;
  out.vertices = Eigen::Map<const RowMatrixX3d>(xyz.data(), Eigen::Index(xyz.size() / 3), 3);
}

}  // namespace

long long estimate_tet_count(const TriMesh& object, const AcousticDomainSpec& spec, double surface_edge) {
  const Plan plan = validate(object, spec, surface_edge);
  return (long long)std::llround(kTetsPerCubicEdge * cubic_size_integral(plan, spec));
}

long long estimate_p2_unknowns(const TetDomainMesh& mesh) {
  std::unordered_set<long long> edges;
  edges.reserve(size_t(mesh.tetrahedra.rows()) * 2);
  const long long n = mesh.vertices.rows();
  for (Eigen::Index t = 0; t < mesh.tetrahedra.rows(); ++t)
    for (int i = 0; i < 4; ++i)
      for (int j = i + 1; j < 4; ++j) {
        const long long a = mesh.tetrahedra(t, i), b = mesh.tetrahedra(t, j);
        edges.insert(std::min(a, b) * n + std::max(a, b));
      }
  return n + (long long)edges.size();
}

TetDomainMesh make_acoustic_domain(const TriMesh& object, const AcousticDomainSpec& spec) {
  const Plan plan = validate(object, spec);
  const double expected = kTetsPerCubicEdge * cubic_size_integral(plan, spec);
  require(expected <= kMaxTets,
          "acoustic domain mesh: about " + short_number(expected) + " tetrahedra expected (h = " + short_number(plan.h_far) +
              " m in a sphere of radius " + short_number(spec.outer_radius) + " m), more than " + short_number(kMaxTets),
          "check the units (metres) and the frequency, lower points_per_wavelength, or move the PML closer");
  const double R_pml = spec.pml_inner_radius, R_ext = spec.outer_radius;
  const int n_components = int(plan.component_triangles.size());
  spdlog::debug("acoustic domain mesh: {} object triangles in {} component(s), h_far {:.4g} m, h_near {:.4g} m, "
                "h_pml {:.4g} m, R_pml {:.4g} m, R_ext {:.4g} m, ~{:.0f} tets expected",
                object.num_triangles(), n_components, plan.h_far, plan.h_near, plan.h_pml, R_pml, R_ext, expected);

  const double start = wall_seconds();
  TetDomainMesh out;
  out.h_far = plan.h_far;
  out.h_near = plan.h_near;
  out.h_pml = plan.h_pml;

  std::vector<std::size_t> node_tags;
  std::vector<double> node_coords;
  std::vector<std::size_t> air_tets, pml_tets, outer_triangles;
  std::vector<int> object_surfaces;
  std::unordered_map<std::size_t, int> object_vertex_of_tag;  // gmsh node tag -> input vertex
  {
    GmshSession session("shellsound_acoustic_domain");
    GmshOptionGuard options;
    try {
      const bool debug = spdlog::should_log(spdlog::level::debug);
      options.set("General.Terminal", debug ? 1 : 0);
      options.set("General.Verbosity", debug ? 4 : 1);

      // The two spheres (built-in kernel), synchronized first so that the discrete object
      // surfaces below get tags that do not clash with them.
      const std::vector<int> pml_sphere = add_geo_sphere(spec.center, R_pml);
      const std::vector<int> outer_sphere = add_geo_sphere(spec.center, R_ext);
      gmsh::model::geo::synchronize();

      // The object: one discrete surface per connected component, holding the input triangles
      // as they are. Node tag = input vertex index + 1. A discrete surface without a
      // parametrization is never remeshed, so these triangles become the volume's faces.
      for (int c = 0; c < n_components; ++c) {
        object_surfaces.push_back(add_discrete_surface(object, plan.component_triangles[size_t(c)]));
      }

      // Two volumes sharing the R_pml sphere's faces: the air (holes: the object's components)
      // and the PML shell.
      namespace geo = gmsh::model::geo;
      std::vector<int> air_loops{geo::addSurfaceLoop(pml_sphere)};
      if (!spec.open_screen)
        for (int s : object_surfaces) air_loops.push_back(geo::addSurfaceLoop({s}));
      const int air = geo::addVolume(air_loops);
      const int pml = geo::addVolume({geo::addSurfaceLoop(outer_sphere), air_loops[0]});
      geo::synchronize();
      // A screen lies inside the air: its triangles are embedded, so that the tetrahedra stand on
      // them from both sides.
      if (spec.open_screen) gmsh::model::mesh::embed(2, object_surfaces, 3, air);

      // Size field: h_near on the object growing linearly to h_far (Distance + Threshold),
      // h_pml in the PML (Ball), the minimum of the two. Sizes are scaled so that the mean
      // edge gmsh makes matches them (kDelaunayEdgeRatio).
      namespace field = gmsh::model::mesh::field;
      const double scale = 1 / kDelaunayEdgeRatio;
      const int distance = field::add("Distance");
      field::setNumbers(distance, "SurfacesList", std::vector<double>(object_surfaces.begin(), object_surfaces.end()));
      const int threshold = field::add("Threshold");
      field::setNumber(threshold, "InField", distance);
      field::setNumber(threshold, "SizeMin", scale * plan.h_near);
      field::setNumber(threshold, "SizeMax", scale * plan.h_far);
      field::setNumber(threshold, "DistMin", 0);
      field::setNumber(threshold, "DistMax", std::max(plan.grading_distance, 1e-12 * R_ext));
      int background = threshold;
      if (plan.h_pml < plan.h_far) {
        const int ball = field::add("Ball");
        field::setNumber(ball, "Radius", R_pml * (1 - 1e-9));
        field::setNumber(ball, "XCenter", spec.center.x());
        field::setNumber(ball, "YCenter", spec.center.y());
        field::setNumber(ball, "ZCenter", spec.center.z());
        field::setNumber(ball, "VIn", scale * plan.h_far);
        field::setNumber(ball, "VOut", scale * plan.h_pml);
        background = field::add("Min");
        field::setNumbers(background, "FieldsList", {double(threshold), double(ball)});
      }
      field::setAsBackgroundMesh(background);

      options.set("Mesh.MeshSizeExtendFromBoundary", 0);
      options.set("Mesh.MeshSizeFromPoints", 0);
      options.set("Mesh.MeshSizeFromCurvature", 0);
      options.set("Mesh.MeshSizeMin", scale * plan.h_min);
      options.set("Mesh.MeshSizeMax", scale * plan.h_far);
      options.set("Mesh.Algorithm", 6);    // Frontal-Delaunay on the spheres
      options.set("Mesh.Algorithm3D", 1);  // Delaunay (gmsh's 3D frontal needs Netgen, absent from Debian's build)
      options.set("Mesh.Optimize", 1);
      options.set("Mesh.ElementOrder", 1);
      gmsh::model::mesh::generate(3);

      // Read back. gmsh renumbers nodes while meshing, so the object's nodes are matched to the
      // input vertices by their (bit-identical) coordinates. The object's surfaces must hold
      // exactly the input triangles: 3D boundary recovery may not split them.
      for (int c = 0; c < n_components; ++c) {
        std::unordered_map<CoordKey, int, CoordKeyHash> vertex_at;
        for (int t : plan.component_triangles[size_t(c)])
          for (int i = 0; i < 3; ++i) vertex_at.emplace(coord_key(object.vertices.row(object.triangles(t, i)).transpose()), object.triangles(t, i));
        std::vector<std::size_t> tags;
        std::vector<double> xyz, param;
        gmsh::model::mesh::getNodes(tags, xyz, param, 2, object_surfaces[size_t(c)], /*includeBoundary=*/true, false);
        for (size_t k = 0; k < tags.size(); ++k) {
          const auto it = vertex_at.find(coord_key(Eigen::Vector3d(xyz[3 * k], xyz[3 * k + 1], xyz[3 * k + 2])));
          if (it == vertex_at.end())
            throw NumericalError("gmsh inserted a node at (" + short_number(xyz[3 * k]) + ", " + short_number(xyz[3 * k + 1]) + ", " +
                                 short_number(xyz[3 * k + 2]) + ") into the object's surface while tetrahedralizing; the object "
                                 "mesh may self-intersect or have nearly touching parts");
          object_vertex_of_tag[tags[k]] = it->second;
        }
        std::vector<std::size_t> tri_tags, tri_nodes;
        gmsh::model::mesh::getElementsByType(2, tri_tags, tri_nodes, object_surfaces[size_t(c)]);
        std::vector<FaceKey> got, want;
        auto input_vertex = [&](std::size_t tag) {
          const auto it = object_vertex_of_tag.find(tag);
          return it == object_vertex_of_tag.end() ? -1 : it->second;
        };
        for (size_t k = 0; k + 2 < tri_nodes.size(); k += 3)
          got.push_back(sorted_key(input_vertex(tri_nodes[k]), input_vertex(tri_nodes[k + 1]), input_vertex(tri_nodes[k + 2])));
        for (int t : plan.component_triangles[size_t(c)])
          want.push_back(sorted_key(object.triangles(t, 0), object.triangles(t, 1), object.triangles(t, 2)));
        std::sort(got.begin(), got.end());
        std::sort(want.begin(), want.end());
        if (got != want)
          throw NumericalError("gmsh changed the object's surface triangles while tetrahedralizing (" +
                               std::to_string(want.size()) + " given, " + std::to_string(got.size()) +
                               " after meshing); the object mesh may self-intersect or have nearly touching parts");
      }
      // (gmsh 4.8 wants empty output vectors here: it checks the size of a non-empty one.)
      auto element_nodes = [](int type, int entity) {
        std::vector<std::size_t> tags, nodes;
        gmsh::model::mesh::getElementsByType(type, tags, nodes, entity);
        return nodes;
      };
      air_tets = element_nodes(4, air);
      pml_tets = element_nodes(4, pml);
      for (int s : outer_sphere) {
        const std::vector<std::size_t> nodes = element_nodes(2, s);
        outer_triangles.insert(outer_triangles.end(), nodes.begin(), nodes.end());
      }
      std::vector<double> param;
      gmsh::model::mesh::getNodes(node_tags, node_coords, param, -1, -1, /*includeBoundary=*/true,
                                  /*returnParametricCoord=*/false);
    } catch (const InputError&) {
      throw;
    } catch (const NumericalError&) {
      throw;
    } catch (const std::string& e) {  // gmsh 4.8 throws its error message as a std::string
      throw NumericalError("gmsh failed to tetrahedralize the air around the object: " + e);
    } catch (const std::exception& e) {
      throw NumericalError(std::string("gmsh failed to tetrahedralize the air around the object: ") + e.what());
    }
  }
  if (air_tets.empty() || pml_tets.empty())
    throw NumericalError("gmsh made no tetrahedra for the " + std::string(air_tets.empty() ? "air" : "PML") +
                         " region of the acoustic domain");

  // Vertices: the object's used vertices first, in input order, then the others in the order
  // the tetrahedra reach them.
  std::unordered_map<std::size_t, size_t> slot_of_tag;
  slot_of_tag.reserve(node_tags.size());
  for (size_t k = 0; k < node_tags.size(); ++k) slot_of_tag[node_tags[k]] = k;
  std::unordered_map<std::size_t, int> index_of_tag;
  index_of_tag.reserve(node_tags.size());
  std::vector<double> xyz;
  out.object_vertex.assign(size_t(object.num_vertices()), -1);
  for (int v = 0; v < object.num_vertices(); ++v) {
    if (!plan.vertex_used[size_t(v)]) continue;
    out.object_vertex[size_t(v)] = int(xyz.size() / 3);
    for (int k = 0; k < 3; ++k) xyz.push_back(object.vertices(v, k));  // bit-identical to the input
  }
  for (const auto& [tag, v] : object_vertex_of_tag) index_of_tag[tag] = out.object_vertex[size_t(v)];
  auto index = [&](std::size_t tag) {
    const auto it = index_of_tag.find(tag);
    if (it != index_of_tag.end()) return it->second;
    const size_t slot = slot_of_tag.at(tag);
    const int id = int(xyz.size() / 3);
    xyz.insert(xyz.end(), node_coords.begin() + long(3 * slot), node_coords.begin() + long(3 * slot + 3));
    index_of_tag.emplace(tag, id);
    return id;
  };

  const Eigen::Index n_tets = Eigen::Index((air_tets.size() + pml_tets.size()) / 4);
  out.tetrahedra.resize(n_tets, 4);
  out.tet_region.resize(size_t(n_tets));
  Eigen::Index t = 0;
  for (int region = 0; region < 2; ++region) {
    const auto& nodes = region == 0 ? air_tets : pml_tets;
    for (size_t k = 0; k + 3 < nodes.size(); k += 4, ++t) {
      for (int i = 0; i < 4; ++i) out.tetrahedra(t, i) = index(nodes[k + size_t(i)]);
      out.tet_region[size_t(t)] = region;
    }
  }
  const size_t tet_vertices = xyz.size() / 3;
  std::vector<int> outer(outer_triangles.size());
  for (size_t k = 0; k < outer.size(); ++k) outer[k] = index(outer_triangles[k]);
  if (xyz.size() / 3 != tet_vertices)
    throw NumericalError("acoustic domain mesh: nodes of the outer sphere are in no tetrahedron");
  out.vertices = Eigen::Map<const RowMatrixX3d>(xyz.data(), Eigen::Index(xyz.size() / 3), 3);

  // Positive orientation: det[x1-x0, x2-x0, x3-x0] > 0.
  for (t = 0; t < n_tets; ++t) {
    const Eigen::Vector3d x0 = out.vertices.row(out.tetrahedra(t, 0));
    const double det = (out.vertices.row(out.tetrahedra(t, 1)).transpose() - x0)
                           .dot((out.vertices.row(out.tetrahedra(t, 2)).transpose() - x0)
                                    .cross(out.vertices.row(out.tetrahedra(t, 3)).transpose() - x0));
    if (det < 0) std::swap(out.tetrahedra(t, 2), out.tetrahedra(t, 3));
    else if (!(det > 0)) throw NumericalError("gmsh made a flat tetrahedron (" + std::to_string(t) + ") in the acoustic domain");
  }

  if (spec.open_screen) split_screen(object, out);

  // Boundary faces, normals out of the air: the object's triangles reversed (when the object is
  // outward oriented; a screen's + side), a screen's − side as given, the outer sphere's pointing
  // away from the centre.
  const Eigen::Index n_object = object.num_triangles() * (spec.open_screen ? 2 : 1);
  const Eigen::Index n_outer = Eigen::Index(outer_triangles.size() / 3);
  out.boundary_triangles.resize(n_object + n_outer, 3);
  out.boundary_tag.assign(size_t(n_object), 1);
  out.boundary_tag.resize(size_t(n_object + n_outer), 2);
  for (size_t c = 0; c < plan.component_triangles.size(); ++c)
    for (int f : plan.component_triangles[c]) {
      const int a = out.object_vertex[size_t(object.triangles(f, 0))];
      const int b = out.object_vertex[size_t(object.triangles(f, 1))];
      const int d = out.object_vertex[size_t(object.triangles(f, 2))];
      if (plan.component_outward[c]) out.boundary_triangles.row(f) << a, d, b;
      else out.boundary_triangles.row(f) << a, b, d;
      if (spec.open_screen)
        out.boundary_triangles.row(object.num_triangles() + f) << out.object_vertex_minus[size_t(object.triangles(f, 0))],
            out.object_vertex_minus[size_t(object.triangles(f, 1))], out.object_vertex_minus[size_t(object.triangles(f, 2))];
    }
  for (Eigen::Index f = 0; f < n_outer; ++f) {
    int a = outer[size_t(3 * f)], b = outer[size_t(3 * f + 1)], d = outer[size_t(3 * f + 2)];
    const Eigen::Vector3d xa = out.vertices.row(a), xb = out.vertices.row(b), xd = out.vertices.row(d);
    if ((xb - xa).cross(xd - xa).dot((xa + xb + xd) / 3 - spec.center) < 0) std::swap(b, d);
    out.boundary_triangles.row(n_object + f) << a, b, d;
  }

  // Conformity: every boundary face is the face of exactly one tetrahedron.
  std::unordered_map<FaceKey, int, FaceKeyHash> boundary_count;
  for (Eigen::Index f = 0; f < out.boundary_triangles.rows(); ++f)
    boundary_count[sorted_key(out.boundary_triangles(f, 0), out.boundary_triangles(f, 1), out.boundary_triangles(f, 2))] = 0;
  for (t = 0; t < n_tets; ++t)
    for (int skip = 0; skip < 4; ++skip) {
      int v[3], k = 0;
      for (int i = 0; i < 4; ++i)
        if (i != skip) v[k++] = out.tetrahedra(t, i);
      const auto it = boundary_count.find(sorted_key(v[0], v[1], v[2]));
      if (it != boundary_count.end()) ++it->second;
    }
  for (const auto& [key, count] : boundary_count)
    if (count != 1)
      throw NumericalError("acoustic domain mesh: boundary face (" + std::to_string(key[0]) + ", " +
                           std::to_string(key[1]) + ", " + std::to_string(key[2]) + ") belongs to " +
                           std::to_string(count) + " tetrahedra instead of one");

  out.mesh_seconds = wall_seconds() - start;
  spdlog::debug("acoustic domain mesh: {} tetrahedra ({} air, {} PML), {} vertices, {:.2f} s", n_tets,
                air_tets.size() / 4, pml_tets.size() / 4, out.vertices.rows(), out.mesh_seconds);
  return out;
}

}  // namespace shellsound::acoustics
