// acoustics/acoustic_domain_mesh: the generic tetrahedral air mesh around a closed object, with a
// conforming PML interface sphere. Volumes, regions, orientation, the object's triangles kept
// exactly, the outer sphere, refinement with frequency, a non-spherical object, and the errors.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <set>
#include <string>

#include "acoustics/acoustic_domain_mesh.h"
#include "common/error.h"
#include "meshes/generators.h"
#include "meshes/tri_mesh.h"

using namespace shellsound;
using namespace shellsound::acoustics;

namespace {

const double kPi = 3.141592653589793238462643383279502884;

AcousticDomainSpec sphere_spec(double wavelength = 0.2) {
  AcousticDomainSpec spec;
  spec.center = Eigen::Vector3d::Zero();
  spec.pml_inner_radius = 0.2;
  spec.outer_radius = 0.25;
  spec.wavelength = wavelength;
  spec.points_per_wavelength = 10;
  spec.element_order = 2;  // h = 0.2 * 2 / 10 = 0.04
  return spec;
}

double tet_volume(const TetDomainMesh& m, Eigen::Index t) {
  const Eigen::Vector3d x0 = m.vertices.row(m.tetrahedra(t, 0));
  const Eigen::Vector3d a = m.vertices.row(m.tetrahedra(t, 1)).transpose() - x0;
  const Eigen::Vector3d b = m.vertices.row(m.tetrahedra(t, 2)).transpose() - x0;
  const Eigen::Vector3d c = m.vertices.row(m.tetrahedra(t, 3)).transpose() - x0;
  return a.dot(b.cross(c)) / 6;
}

// A closed box [0,a]x[0,b]x[0,c] with n divisions along each side, outward oriented.
TriMesh make_closed_box(double a, double b, double c, int n) {
  TriMesh m;
  std::vector<Eigen::Vector3d> v;
  std::vector<std::array<int, 3>> f;
  std::map<std::array<long, 3>, int> index;
  auto vertex = [&](const Eigen::Vector3d& p) {
    const std::array<long, 3> key{std::lround(p.x() * 1e9), std::lround(p.y() * 1e9), std::lround(p.z() * 1e9)};
    const auto it = index.find(key);
    if (it != index.end()) return it->second;
    v.push_back(p);
    return index[key] = int(v.size()) - 1;
  };
  const Eigen::Vector3d size(a, b, c);
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side < 2; ++side) {
      const int u = (axis + 1) % 3, w = (axis + 2) % 3;
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
          auto point = [&](int di, int dj) {
            Eigen::Vector3d p;
            p[axis] = side * size[axis];
            p[u] = size[u] * (i + di) / n;
            p[w] = size[w] * (j + dj) / n;
            return vertex(p);
          };
          const int p00 = point(0, 0), p10 = point(1, 0), p11 = point(1, 1), p01 = point(0, 1);
          // (u, w, axis) is right-handed: counter-clockwise in (u, w) faces +axis.
          if (side == 1) {
            f.push_back({p00, p10, p11});
            f.push_back({p00, p11, p01});
          } else {
            f.push_back({p00, p11, p10});
            f.push_back({p00, p01, p11});
          }
        }
    }
  m.vertices.resize(Eigen::Index(v.size()), 3);
  for (size_t k = 0; k < v.size(); ++k) m.vertices.row(Eigen::Index(k)) = v[k].transpose();
  m.triangles.resize(Eigen::Index(f.size()), 3);
  for (size_t k = 0; k < f.size(); ++k) m.triangles.row(Eigen::Index(k)) << f[k][0], f[k][1], f[k][2];
  return m;
}

// Expects InputError whose fix is non-empty and whose message contains `what`.
template <typename F>
void expect_input_error(F&& f, const std::string& what) {
  try {
    f();
    ADD_FAILURE() << "no InputError for: " << what;
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(what), std::string::npos) << e.what();
    EXPECT_FALSE(e.fix().empty()) << e.what();
  }
}

// One mesh shared by the sphere tests (meshing is the slow part).
const TriMesh& sphere_object() {
  static const TriMesh m = make_icosphere(0.1, 3);  // 1280 triangles, edge ~ 0.012
  return m;
}
const TetDomainMesh& sphere_domain() {
  static const TetDomainMesh m = make_acoustic_domain(sphere_object(), sphere_spec());
  return m;
}

}  // namespace

TEST(AcousticDomainMesh, VolumesAndRegionsOfTheSphereCase) {
  const TetDomainMesh& m = sphere_domain();
  ASSERT_GT(m.tetrahedra.rows(), 0);
  ASSERT_EQ(m.tet_region.size(), size_t(m.tetrahedra.rows()));
  double total = 0, pml = 0, min_volume = 1e300;
  for (Eigen::Index t = 0; t < m.tetrahedra.rows(); ++t) {
    const double v = tet_volume(m, t);
    min_volume = std::min(min_volume, v);
    total += v;
    if (m.tet_region[size_t(t)] == 1) pml += v;
    else EXPECT_EQ(m.tet_region[size_t(t)], 0);
  }
  EXPECT_GT(min_volume, 0) << "every tetrahedron positively oriented";
  const double R_pml = 0.2, R_ext = 0.25;
  const double exact_total = 4.0 / 3.0 * kPi * R_ext * R_ext * R_ext - signed_volume(sphere_object());
  const double exact_pml = 4.0 / 3.0 * kPi * (R_ext * R_ext * R_ext - R_pml * R_pml * R_pml);
  EXPECT_NEAR(total / exact_total, 1, 0.02);
  EXPECT_NEAR(pml / exact_pml, 1, 0.03);
  // Regions split at R_pml: every tet's centroid on its side (within one element).
  for (Eigen::Index t = 0; t < m.tetrahedra.rows(); ++t) {
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (int i = 0; i < 4; ++i) c += m.vertices.row(m.tetrahedra(t, i)).transpose() / 4;
    if (m.tet_region[size_t(t)] == 1) EXPECT_GT(c.norm(), R_pml - 1e-3);
    else EXPECT_LT(c.norm(), R_pml + 1e-3);
  }
  const long long unknowns = estimate_p2_unknowns(m);
  EXPECT_GT(unknowns, m.vertices.rows() + m.tetrahedra.rows());
  EXPECT_LT(unknowns, 2 * m.tetrahedra.rows() + m.vertices.rows());
  std::printf("sphere a=0.1, R_pml 0.2, R_ext 0.25, lambda 0.2: %ld tets, %ld vertices, %lld P2 unknowns, %.2f s\n",
              long(m.tetrahedra.rows()), long(m.vertices.rows()), unknowns, m.mesh_seconds);
}

TEST(AcousticDomainMesh, ObjectTrianglesAreKeptExactly) {
  const TriMesh& object = sphere_object();
  const TetDomainMesh& m = sphere_domain();
  ASSERT_EQ(m.boundary_tag.size(), size_t(m.boundary_triangles.rows()));
  const long n_object = std::count(m.boundary_tag.begin(), m.boundary_tag.end(), 1);
  EXPECT_EQ(n_object, object.num_triangles());
  ASSERT_EQ(m.object_vertex.size(), size_t(object.num_vertices()));
  for (int v = 0; v < object.num_vertices(); ++v) {
    ASSERT_EQ(m.object_vertex[size_t(v)], v);  // no unused vertices: the identity
    EXPECT_EQ(m.vertices.row(v), object.vertices.row(v));  // bit-identical
  }
  std::set<std::array<int, 3>> input;
  for (int t = 0; t < object.num_triangles(); ++t) {
    std::array<int, 3> k{object.triangles(t, 0), object.triangles(t, 1), object.triangles(t, 2)};
    std::sort(k.begin(), k.end());
    input.insert(k);
  }
  for (Eigen::Index f = 0; f < m.boundary_triangles.rows(); ++f) {
    if (m.boundary_tag[size_t(f)] != 1) continue;
    std::array<int, 3> k{m.boundary_triangles(f, 0), m.boundary_triangles(f, 1), m.boundary_triangles(f, 2)};
    std::sort(k.begin(), k.end());
    EXPECT_EQ(input.count(k), 1u);
    // Normal into the object (towards the centre), i.e. out of the air.
    const Eigen::Vector3d a = m.vertices.row(m.boundary_triangles(f, 0));
    const Eigen::Vector3d b = m.vertices.row(m.boundary_triangles(f, 1));
    const Eigen::Vector3d c = m.vertices.row(m.boundary_triangles(f, 2));
    EXPECT_LT((b - a).cross(c - a).dot(a + b + c), 0);
  }
}

TEST(AcousticDomainMesh, OuterBoundaryLiesOnTheOuterSphere) {
  const TetDomainMesh& m = sphere_domain();
  double area = 0;
  long n_outer = 0;
  for (Eigen::Index f = 0; f < m.boundary_triangles.rows(); ++f) {
    if (m.boundary_tag[size_t(f)] != 2) continue;
    ++n_outer;
    for (int i = 0; i < 3; ++i)
      EXPECT_NEAR(m.vertices.row(m.boundary_triangles(f, i)).norm() / 0.25, 1, 1e-3);
    const Eigen::Vector3d a = m.vertices.row(m.boundary_triangles(f, 0));
    const Eigen::Vector3d b = m.vertices.row(m.boundary_triangles(f, 1));
    const Eigen::Vector3d c = m.vertices.row(m.boundary_triangles(f, 2));
    const Eigen::Vector3d n = (b - a).cross(c - a);
    EXPECT_GT(n.dot(a + b + c), 0) << "outward";
    area += n.norm() / 2;
  }
  EXPECT_GT(n_outer, 100);
  EXPECT_NEAR(area / (4 * kPi * 0.25 * 0.25), 1, 0.02);
}

TEST(AcousticDomainMesh, HalvingTheWavelengthGivesAboutEightTimesTheTets) {
  // A coarse object (80 triangles, edge 0.06) so that the far size, not the object's triangles,
  // decides the count.
  const TriMesh object = make_icosphere(0.1, 1);
  AcousticDomainSpec spec = sphere_spec(0.4);
  spec.pml_inner_radius = 0.25;
  spec.outer_radius = 0.35;
  const TetDomainMesh coarse = make_acoustic_domain(object, spec);
  const long long estimate_coarse = estimate_tet_count(object, spec);
  spec.wavelength = 0.2;
  const TetDomainMesh fine = make_acoustic_domain(object, spec);
  const long long estimate_fine = estimate_tet_count(object, spec);
  const double ratio = double(fine.tetrahedra.rows()) / double(coarse.tetrahedra.rows());
  std::printf("lambda 0.4: %ld tets (estimate %lld, %.2f s); lambda 0.2: %ld tets (estimate %lld, %.2f s); ratio %.2f\n",
              long(coarse.tetrahedra.rows()), estimate_coarse, coarse.mesh_seconds, long(fine.tetrahedra.rows()),
              estimate_fine, fine.mesh_seconds, ratio);
  EXPECT_GT(ratio, 4);
  EXPECT_LT(ratio, 14);
  for (const auto& [mesh, estimate] : {std::make_pair(&coarse, estimate_coarse), std::make_pair(&fine, estimate_fine)}) {
    const double e = double(estimate) / double(mesh->tetrahedra.rows());
    EXPECT_GT(e, 0.7);
    EXPECT_LT(e, 1.4);
  }
}

TEST(AcousticDomainMesh, ClosedBoxOffCentreWithPmlLayers) {
  TriMesh box = make_closed_box(0.12, 0.08, 0.05, 6);
  box.vertices.rowwise() += Eigen::RowVector3d(0.01, -0.02, 0.03);
  ASSERT_GT(signed_volume(box), 0);
  AcousticDomainSpec spec;
  spec.center = Eigen::Vector3d(0.07, 0.02, 0.055);  // the box's centre
  spec.pml_inner_radius = 0.15;
  spec.outer_radius = 0.2;
  spec.wavelength = 0.25;
  spec.points_per_wavelength = 10;  // h = 0.05: one element across the PML...
  spec.pml_layers = 3;              // ...but three asked for
  spec.surface_size_factor = 0.5;
  const TetDomainMesh m = make_acoustic_domain(box, spec);
  EXPECT_NEAR(m.h_pml, 0.05 / 3, 1e-12);
  double total = 0, pml = 0;
  for (Eigen::Index t = 0; t < m.tetrahedra.rows(); ++t) {
    const double v = tet_volume(m, t);
    ASSERT_GT(v, 0);
    total += v;
    if (m.tet_region[size_t(t)] == 1) pml += v;
  }
  const double box_volume = 0.12 * 0.08 * 0.05;
  EXPECT_NEAR(signed_volume(box), box_volume, 1e-12);
  EXPECT_NEAR(total / (4.0 / 3.0 * kPi * std::pow(0.2, 3) - box_volume), 1, 0.02);
  EXPECT_NEAR(pml / (4.0 / 3.0 * kPi * (std::pow(0.2, 3) - std::pow(0.15, 3))), 1, 0.03);
  EXPECT_EQ(std::count(m.boundary_tag.begin(), m.boundary_tag.end(), 1), box.num_triangles());
  // At least three layers across the PML: its radial edges are at most about a third of it.
  double pml_edge = 0;
  long n_edges = 0;
  for (Eigen::Index t = 0; t < m.tetrahedra.rows(); ++t) {
    if (m.tet_region[size_t(t)] != 1) continue;
    for (int i = 0; i < 4; ++i)
      for (int j = i + 1; j < 4; ++j) {
        pml_edge += (m.vertices.row(m.tetrahedra(t, i)) - m.vertices.row(m.tetrahedra(t, j))).norm();
        ++n_edges;
      }
  }
  EXPECT_LT(pml_edge / double(n_edges), 0.05 / 3 * 1.25);
  std::printf("box off centre, 3 PML layers: %ld tets, %.2f s\n", long(m.tetrahedra.rows()), m.mesh_seconds);
}

TEST(AcousticDomainMesh, TwoBodiesOneGivenInward) {
  // Two separate closed bodies, the second with its triangles inward: both become holes of the
  // air, and both get boundary normals pointing into the body.
  const TriMesh a = make_icosphere(0.05, 1);
  TriMesh both;
  both.vertices.resize(2 * a.num_vertices(), 3);
  both.triangles.resize(2 * a.num_triangles(), 3);
  both.vertices.topRows(a.num_vertices()) = a.vertices.rowwise() + Eigen::RowVector3d(-0.08, 0, 0);
  both.vertices.bottomRows(a.num_vertices()) = a.vertices.rowwise() + Eigen::RowVector3d(0.08, 0, 0);
  both.triangles.topRows(a.num_triangles()) = a.triangles;
  for (int t = 0; t < a.num_triangles(); ++t)
    both.triangles.row(a.num_triangles() + t) << a.triangles(t, 0) + a.num_vertices(), a.triangles(t, 2) + a.num_vertices(),
        a.triangles(t, 1) + a.num_vertices();
  AcousticDomainSpec spec = sphere_spec();
  const TetDomainMesh m = make_acoustic_domain(both, spec);
  double total = 0;
  for (Eigen::Index t = 0; t < m.tetrahedra.rows(); ++t) total += tet_volume(m, t);
  const double bodies = 2 * signed_volume(a);
  EXPECT_NEAR(total / (4.0 / 3.0 * kPi * std::pow(0.25, 3) - bodies), 1, 0.02);
  ASSERT_EQ(std::count(m.boundary_tag.begin(), m.boundary_tag.end(), 1), both.num_triangles());
  for (int f = 0; f < both.num_triangles(); ++f) {
    const Eigen::Vector3d x = m.vertices.row(m.boundary_triangles(f, 0));
    const Eigen::Vector3d y = m.vertices.row(m.boundary_triangles(f, 1));
    const Eigen::Vector3d z = m.vertices.row(m.boundary_triangles(f, 2));
    const Eigen::Vector3d body_centre(f < a.num_triangles() ? -0.08 : 0.08, 0, 0);
    EXPECT_LT((y - x).cross(z - x).dot((x + y + z) / 3 - body_centre), 0) << "triangle " << f;
  }
}

// An open surface as a two-sided screen: every vertex off the free edge is split in two, each
// object triangle becomes two boundary faces (one per side, normals out of the air: −n on the +
// side, +n on the − side) that belong to one tetrahedron each, on their own sides; the free edge
// stays shared. Asked of a closed surface it is refused.
TEST(AcousticDomainMesh, OpenScreenSplitsTheVerticesOffTheFreeEdge) {
  MeshSize size;
  size.triangles = 400;
  const TriMesh disk = make_disc(0.1, size);
  AcousticDomainSpec spec = sphere_spec();
  spec.open_screen = true;
  const TetDomainMesh mesh = make_acoustic_domain(disk, spec);
  const EdgeTopology topo = build_edge_topology(disk);
  std::set<int> free_edge;
  for (const auto& e : topo.edges)
    if (e.tri[1] < 0) free_edge.insert(e.v0), free_edge.insert(e.v1);
  int split = 0;
  for (int v = 0; v < disk.num_vertices(); ++v) {
    const int plus = mesh.object_vertex[size_t(v)], minus = mesh.object_vertex_minus[size_t(v)];
    ASSERT_GE(plus, 0);
    if (free_edge.count(v)) {
      EXPECT_EQ(minus, plus) << "free-edge vertex " << v;
    } else {
      EXPECT_NE(minus, plus) << "vertex " << v;
      EXPECT_EQ(mesh.vertices.row(minus), mesh.vertices.row(plus));
      ++split;
    }
  }
  EXPECT_EQ(split, disk.num_vertices() - int(free_edge.size()));
  const int T = disk.num_triangles();
  ASSERT_GE(int(mesh.boundary_triangles.rows()), 2 * T);
  // Each side's face: its tetrahedron's fourth vertex lies on the side the face's normal points away from.
  std::map<std::array<int, 3>, int> tet_of_face;
  for (int t = 0; t < mesh.tetrahedra.rows(); ++t)
    for (int skip = 0; skip < 4; ++skip) {
      std::array<int, 3> k;
      int j = 0;
      for (int i = 0; i < 4; ++i)
        if (i != skip) k[size_t(j++)] = mesh.tetrahedra(t, i);
      std::sort(k.begin(), k.end());
      tet_of_face[k] = tet_of_face.count(k) ? -1 : t;
    }
  for (int f = 0; f < 2 * T; ++f) {
    EXPECT_EQ(mesh.boundary_tag[size_t(f)], 1);
    std::array<int, 3> k = {mesh.boundary_triangles(f, 0), mesh.boundary_triangles(f, 1), mesh.boundary_triangles(f, 2)};
    const Eigen::Vector3d a = mesh.vertices.row(k[0]), b = mesh.vertices.row(k[1]), d = mesh.vertices.row(k[2]);
    const Eigen::Vector3d n_out = (b - a).cross(d - a);
    EXPECT_NEAR(std::abs(n_out.normalized().z()), 1.0, 1e-12);  // the disk lies in z = 0
    std::sort(k.begin(), k.end());
    ASSERT_TRUE(tet_of_face.count(k)) << "face " << f;
    const int t = tet_of_face.at(k);
    ASSERT_GE(t, 0) << "face " << f << " belongs to two tetrahedra";
    Eigen::Vector3d apex = Eigen::Vector3d::Zero();
    for (int i = 0; i < 4; ++i) apex += mesh.vertices.row(mesh.tetrahedra(t, i)).transpose() / 4;
    EXPECT_LT(n_out.dot(apex - a), 0) << "face " << f << ": its normal must point out of its tetrahedron";
    // The + side (f < T) faces down (−n, the disk's triangles face +z), the − side up.
    EXPECT_EQ(n_out.z() < 0, f < T) << "face " << f;
  }
  expect_input_error([&] { make_acoustic_domain(sphere_object(), spec); }, "closed surface");
}

TEST(AcousticDomainMesh, ErrorsNameTheFix) {
  const TriMesh& object = sphere_object();
  expect_input_error([&] {
    AcousticDomainSpec s = sphere_spec();
    s.pml_inner_radius = 0.09;
    make_acoustic_domain(object, s);
  }, "inside the bounding sphere");
  expect_input_error([&] {
    AcousticDomainSpec s = sphere_spec();
    s.center = Eigen::Vector3d(0.15, 0, 0);  // the object reaches 0.25 from this centre
    estimate_tet_count(object, s);
  }, "inside the bounding sphere");
  expect_input_error([&] {
    AcousticDomainSpec s = sphere_spec();
    s.outer_radius = 0.2;
    make_acoustic_domain(object, s);
  }, "not larger than R_pml");
  expect_input_error([&] {
    AcousticDomainSpec s = sphere_spec();
    s.outer_radius = 0.22;  // 0.02 < h = 0.04
    make_acoustic_domain(object, s);
  }, "thinner than one element");
  expect_input_error([&] {
    AcousticDomainSpec s = sphere_spec();
    s.wavelength = 0;
    make_acoustic_domain(object, s);
  }, "wavelength must be positive");
  expect_input_error([&] {
    AcousticDomainSpec s = sphere_spec();
    s.wavelength = -0.1;
    estimate_tet_count(object, s);
  }, "wavelength must be positive");
  expect_input_error([&] {
    MeshSize size;
    size.edge_length = 0.03;
    make_acoustic_domain(make_can(0.08, 0.2, size), sphere_spec());  // open top
  }, "open");
  expect_input_error([&] {
    AcousticDomainSpec s = sphere_spec();
    s.element_order = 3;
    make_acoustic_domain(object, s);
  }, "element_order");
  expect_input_error([&] {
    AcousticDomainSpec s = sphere_spec();
    s.wavelength = 1e-4;  // a job far too large to mesh
    make_acoustic_domain(object, s);
  }, "tetrahedra expected");
  // The messages name the numbers.
  try {
    AcousticDomainSpec s = sphere_spec();
    s.outer_radius = 0.22;
    make_acoustic_domain(object, s);
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("0.02"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("0.04"), std::string::npos) << e.what();
    EXPECT_NE(e.fix().find("0.24"), std::string::npos) << e.fix();
  }
}
