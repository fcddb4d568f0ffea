// Solid modal analysis on tetrahedra (issue 6): references, meshing, the free bar (Timoshenko,
// axial, torsion), locking of linear tetrahedra, the free solid sphere (Lamb's T2, S2), a fast
// convergence check, the CLI end to end and its refusals of bad input.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>

#include "meshes/generators.h"
#include "meshes/mesh_io.h"
#include "meshes/tetrahedralize.h"
#include "modal/modal_model.h"
#include "modal/solid_modes.h"
#include "cli/artifact_info.h"
#include "validation/solid_validation.h"

namespace fs = std::filesystem;
using namespace shellsound;

namespace {

// The default bar (L/h = 30, two elements through h) with P2 and P1, computed once.
const SolidCheck& bar_p2() {
  static const SolidCheck c = check_free_bar(BarSpec{});
  return c;
}
// The locking pair: the structured surface grid kept, two cells through h, P1 and P2.
SolidCheck locking_bar(int degree) {
  BarSpec s;
  s.fe_degree = degree;
  s.keep_surface_grid = true;
  s.modes = 4;
  s.axial_modes = s.torsion_modes = 0;
  s.bending_modes = 1;
  return check_free_bar(s);
}

fs::path temp_dir() {
  const fs::path d = fs::temp_directory_path() / ("shellsound_solid_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

int run(const std::string& args, std::string* err) {
  const std::string e = (temp_dir() / "stderr.txt").string();
  const int status = std::system((std::string(SHELLSOUND_BINARY) + " " + args + " >/dev/null 2>" + e).c_str());
  std::ifstream in(e);
  err->assign(std::istreambuf_iterator<char>(in), {});
  return status;
}

}  // namespace

TEST(SolidReferences, TimoshenkoTendsToEulerBernoulliAndLiesBelowIt) {
  const Material al = load_material("aluminium");
  // Slender (L/h = 200): shear and rotary inertia corrections are O((β_n h)²) ≲ 1e-3.
  const auto t = timoshenko_free_free_hz(al, 1.0, 0.01, 0.005, 3), e = euler_bernoulli_free_free_hz(al, 1.0, 0.005, 3);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(t[size_t(i)] / e[size_t(i)], 1.0, 1e-3) << "mode " << i;
  // L/h = 30: below Euler–Bernoulli, more so for higher modes.
  const auto t30 = timoshenko_free_free_hz(al, 0.3, 0.02, 0.01, 3), e30 = euler_bernoulli_free_free_hz(al, 0.3, 0.01, 3);
  EXPECT_LT(t30[0], e30[0]);
  EXPECT_LT(t30[2] / e30[2], t30[0] / e30[0]);
  EXPECT_GT(t30[0] / e30[0], 0.99);
}

TEST(SolidReferences, SaintVenantAndLambConstants) {
  EXPECT_NEAR(saint_venant_beta(2.0), 0.229, 1e-3);       // docs/theory.md §4.5
  EXPECT_NEAR(saint_venant_beta(1e3), 1.0 / 3, 1e-3);     // thin strip
  EXPECT_NEAR(sphere_t2_omega_a_over_cs(), 2.5011, 1e-4);  // docs/theory.md §4.5
  EXPECT_NEAR(sphere_s2_omega_a_over_cs(0.29), 2.6450, 1e-9);
  EXPECT_THROW(sphere_s2_omega_a_over_cs(0.4), std::invalid_argument);
}

TEST(Tetrahedralize, KeepsTheSurfaceFillsTheVolumeAndRefinesThinWalls) {
  // A 0.3 x 0.02 x 0.01 box given with 2 cm triangles: the 1 cm wall asks for 5 mm edges.
  const TriMesh box = make_box_surface(0.3, 0.02, 0.01, 0.02);
  TetMeshOptions o;
  o.max_edge_length = 0.02;
  const TetMesh t = tetrahedralize(box, o);
  EXPECT_NEAR(t.min_wall_thickness, 0.01, 1e-9);
  EXPECT_GT(t.surface_edges_split, 0);
  EXPECT_EQ(t.num_volumes, 1);
  double volume = 0;
  for (Eigen::Index e = 0; e < t.tetrahedra.rows(); ++e) {
    const Eigen::Vector3d x0 = t.vertices.row(t.tetrahedra(e, 0));
    const double det = (t.vertices.row(t.tetrahedra(e, 1)).transpose() - x0)
                           .dot((t.vertices.row(t.tetrahedra(e, 2)).transpose() - x0)
                                    .cross(t.vertices.row(t.tetrahedra(e, 3)).transpose() - x0));
    ASSERT_GT(det, 0) << "tetrahedron " << e;
    volume += det / 6;
  }
  EXPECT_NEAR(volume, 0.3 * 0.02 * 0.01, 1e-12);
  const TriMesh s = t.surface();
  EXPECT_NEAR(signed_volume(s), volume, 1e-12);  // outward and closed
  double longest = 0;
  const EdgeTopology topo = build_edge_topology(s);
  EXPECT_EQ(topo.num_boundary_edges, 0);
  for (const auto& e : topo.edges) longest = std::max(longest, (s.vertices.row(e.v0) - s.vertices.row(e.v1)).norm());
  EXPECT_LE(longest, 0.005 + 1e-12);
  // Every surface triangle is a face of a tetrahedron.
  std::set<std::array<long long, 3>> faces;
  for (Eigen::Index e = 0; e < t.tetrahedra.rows(); ++e)
    for (int skip = 0; skip < 4; ++skip) {
      std::array<long long, 3> f;
      int k = 0;
      for (int i = 0; i < 4; ++i)
        if (i != skip) f[size_t(k++)] = t.tetrahedra(e, i);
      std::sort(f.begin(), f.end());
      faces.insert(f);
    }
  for (int i = 0; i < s.num_triangles(); ++i) {
    std::array<long long, 3> f{s.triangles(i, 0), s.triangles(i, 1), s.triangles(i, 2)};
    std::sort(f.begin(), f.end());
    EXPECT_TRUE(faces.count(f)) << "surface triangle " << i;
  }
}

namespace {
TriMesh overlapping_boxes() {  // closed and manifold, but the two boxes cross each other
  const TriMesh a = make_box_surface(0.1, 0.02, 0.01, 0.005);
  TriMesh b = a;
  b.vertices.rowwise() += Eigen::RowVector3d(0.05, 0.005, 0.003);
  TriMesh both;
  both.vertices.resize(a.vertices.rows() + b.vertices.rows(), 3);
  both.vertices << a.vertices, b.vertices;
  both.triangles.resize(a.triangles.rows() + b.triangles.rows(), 3);
  both.triangles << a.triangles, (b.triangles.array() + a.num_vertices()).matrix();
  return both;
}
}  // namespace

TEST(Tetrahedralize, BisectionMeetsNonUniformTargetsAndFindsSelfIntersections) {
  TriMesh m = overlapping_boxes();
  const int input_vertices = m.num_vertices();
  std::vector<double> target(size_t(input_vertices), 0.004);
  for (int v = 0; v < input_vertices; v += 7) target[size_t(v)] = 0.0015;
  const std::vector<double> given = target;
  refine_surface_to_targets(m, target, 200000);
  const EdgeTopology topo = build_edge_topology(m);
  EXPECT_EQ(topo.num_boundary_edges, 0);
  for (const auto& e : topo.edges)
    ASSERT_LE((m.vertices.row(e.v0) - m.vertices.row(e.v1)).norm(),
              std::min(target[size_t(e.v0)], target[size_t(e.v1)]) * (1 + 1e-12));
  EXPECT_LT(m.num_vertices(), 20000);  // bounded: no needles
  EXPECT_GE(find_self_intersection(overlapping_boxes()).first, 0);
  EXPECT_EQ(find_self_intersection(make_box_surface(0.1, 0.02, 0.01, 0.005)).first, -1);
}

namespace {
TriMesh from_lists(const std::vector<Eigen::RowVector3d>& V, const std::vector<Eigen::RowVector3i>& T) {
  TriMesh m;
  m.vertices.resize(Eigen::Index(V.size()), 3);
  for (size_t i = 0; i < V.size(); ++i) m.vertices.row(Eigen::Index(i)) = V[i];
  m.triangles.resize(Eigen::Index(T.size()), 3);
  for (size_t i = 0; i < T.size(); ++i) m.triangles.row(Eigen::Index(i)) = T[i];
  return m;
}
}  // namespace

// The cases edge-against-triangle tests cannot see: coplanar overlaps, folds through a shared
// vertex (coplanar and not), a face folded flat over its neighbour; and no false alarm on
// coplanar fans and touching-free neighbours (box, sphere, can, a flat-faced box).
TEST(Tetrahedralize, FindsCoplanarOverlapsAndFoldsWithoutFalseAlarms) {
  using V = Eigen::RowVector3d;
  using I = Eigen::RowVector3i;
  // Two coplanar triangles, disjoint vertices, overlapping (a star of David), and apart.
  EXPECT_GE(find_self_intersection(from_lists({V(0, 0, 0), V(1, 0, 0), V(0.5, 1, 0), V(0, 0.6, 0), V(1, 0.6, 0), V(0.5, -0.4, 0)},
                                              {I(0, 1, 2), I(3, 4, 5)})).first, 0);
  EXPECT_EQ(find_self_intersection(from_lists({V(0, 0, 0), V(1, 0, 0), V(0.5, 1, 0), V(2, 0, 0), V(3, 0, 0), V(2.5, 1, 0)},
                                              {I(0, 1, 2), I(3, 4, 5)})).first, -1);
  // One coplanar triangle inside another (no edge crosses).
  EXPECT_GE(find_self_intersection(from_lists({V(0, 0, 0), V(3, 0, 0), V(0, 3, 0), V(0.5, 0.5, 0), V(1, 0.5, 0), V(0.5, 1, 0)},
                                              {I(0, 1, 2), I(3, 4, 5)})).first, 0);
  // Sharing vertex 0, coplanar: overlapping sectors, and sectors side by side.
  EXPECT_GE(find_self_intersection(from_lists({V(0, 0, 0), V(1, 0, 0), V(0, 1, 0), V(1, 0.3, 0), V(0.3, 1, 0)},
                                              {I(0, 1, 2), I(0, 3, 4)})).first, 0);
  EXPECT_EQ(find_self_intersection(from_lists({V(0, 0, 0), V(1, 0, 0), V(1, 1, 0), V(0, 1, 0), V(-1, 1, 0)},
                                              {I(0, 1, 2), I(0, 3, 4)})).first, -1);
  // Sharing vertex 0, not coplanar: one pierces the other beyond the vertex, and one that does not.
  EXPECT_GE(find_self_intersection(from_lists({V(0, 0, 0), V(1, -0.5, 0), V(1, 0.5, 0), V(1, 0, -0.5), V(1, 0, 0.5)},
                                              {I(0, 1, 2), I(0, 3, 4)})).first, 0);
  EXPECT_EQ(find_self_intersection(from_lists({V(0, 0, 0), V(1, -0.5, 0), V(1, 0.5, 0), V(-1, 0, -0.5), V(-1, 0, 0.5)},
                                              {I(0, 1, 2), I(0, 3, 4)})).first, -1);
  // Sharing an edge: folded flat onto each other, and flat side by side.
  EXPECT_GE(find_self_intersection(from_lists({V(0, 0, 0), V(1, 0, 0), V(0.5, 1, 0), V(0.3, 0.8, 0)},
                                              {I(0, 1, 2), I(1, 0, 3)})).first, 0);
  EXPECT_EQ(find_self_intersection(from_lists({V(0, 0, 0), V(1, 0, 0), V(0.5, 1, 0), V(0.5, -1, 0)},
                                              {I(0, 1, 2), I(1, 0, 3)})).first, -1);
  // Closed surfaces with flat faces and curved ones: no false alarm.
  EXPECT_EQ(find_self_intersection(make_box_surface(0.1, 0.02, 0.01, 0.005)).first, -1);
  MeshSize size;
  size.triangles = 4000;
  EXPECT_EQ(find_self_intersection(make_sphere(0.1, size)).first, -1);
  EXPECT_EQ(find_self_intersection(make_icosphere(0.1, 4)).first, -1);
  EXPECT_EQ(find_self_intersection(make_can(0.08, 0.2, size)).first, -1);
  // Two boxes crossing each other are still caught.
  EXPECT_GE(find_self_intersection(overlapping_boxes()).first, 0);
}

TEST(FreeBar, QuadraticBendingWithinOnePointFivePercentOfTimoshenko) {
  const SolidCheck& c = bar_p2();
  EXPECT_EQ(c.rigid_modes_removed, 6);
  EXPECT_LT(c.max_residual, 1e-8);
  EXPECT_NEAR(c.mass_error, 0, 1e-9);
  for (int n = 1; n <= 3; ++n) {
    const ModeMatch* m = c.find("bending", n);
    ASSERT_TRUE(m && m->mode >= 0) << "bending mode " << n << " not identified";
    EXPECT_LT(std::abs(m->error), 0.015) << "bending " << n << ": " << m->computed_hz << " Hz vs " << m->reference_hz;
  }
}

TEST(FreeBar, AxialAndTorsionWithinThreePercent) {
  const SolidCheck& c = bar_p2();
  for (const auto& [family, n] : std::vector<std::pair<std::string, int>>{{"axial", 1}, {"torsion", 1}, {"torsion", 2}}) {
    const ModeMatch* m = c.find(family, n);
    ASSERT_TRUE(m && m->mode >= 0) << family << " " << n << " not identified";
    EXPECT_LT(std::abs(m->error), 0.03) << family << " " << n << ": " << m->computed_hz << " Hz vs " << m->reference_hz;
  }
}

TEST(FreeBar, LinearTetrahedraLockQuadraticDoNot) {
  // Two elements through the thickness: P1 ≥ 20 % stiff in bending, P2 within 1 % (of
  // Timoshenko here; of the converged P2 value in `validate solids`).
  const SolidCheck c1 = locking_bar(1), c2 = locking_bar(2);
  EXPECT_EQ(c1.tetrahedra, c2.tetrahedra);  // the same mesh
  const ModeMatch* p1 = c1.find("bending", 1);
  const ModeMatch* p2 = c2.find("bending", 1);
  ASSERT_TRUE(p1 && p1->mode >= 0 && p2 && p2->mode >= 0);
  EXPECT_GE(p1->error, 0.20) << p1->computed_hz << " Hz vs " << p1->reference_hz;
  EXPECT_LT(std::abs(p2->error), 0.01) << p2->computed_hz << " Hz vs " << p2->reference_hz;
}

TEST(FreeSolidSphere, T2AndS2MultipletsWithinTwoPercent) {
  const SolidCheck c = check_free_sphere_solid(SphereSpec{});
  EXPECT_EQ(c.rigid_modes_removed, 6);
  for (const std::string family : {"T2", "S2"})
    for (int k = 1; k <= 5; ++k) {
      const ModeMatch* m = c.find(family, k);
      ASSERT_TRUE(m && m->mode >= 0) << family << " member " << k << " not identified";
      EXPECT_LT(std::abs(m->error), 0.02) << family << " " << k << ": " << m->computed_hz << " Hz vs " << m->reference_hz;
    }
}

TEST(FreeBar, QuadraticEigenvalueConvergesAtAboutFourthOrder) {
  // Structured Kuhn meshes of a short bar with 2, 3 and 4 cells through h = 1 cm (a uniform
  // family): the observed order of the first bending eigenvalue from successive differences.
  // P2 eigenvalues converge as O(h^{2p}) = O(h⁴). (`validate solids` adds n = 1 and 6, and the
  // gmsh-filled meshes.)
  BarSpec s;
  s.length = 0.1;
  s.modes = 2;
  const auto rows = bar_bending_convergence_structured(s, {2, 3, 4});
  ASSERT_EQ(rows.size(), 3u);
  for (const auto& r : rows) ASSERT_GT(r.eigenvalue, 0);
  const double d0 = rows[0].eigenvalue - rows[1].eigenvalue, d1 = rows[1].eigenvalue - rows[2].eigenvalue;
  ASSERT_GT(d0, 0);  // conforming elements converge from above
  ASSERT_GT(d1, 0);
  const double p = observed_order(rows[0].spacing, rows[1].spacing, rows[2].spacing, d0, d1);
  EXPECT_NEAR(p, 4.0, 0.5) << "observed order " << p;
}

TEST(SolidReferences, ObservedOrderRecoversAKnownPower) {
  auto lambda = [](double s) { return 1 + 0.3 * std::pow(s, 4); };
  const double s0 = 1, s1 = 0.5, s2 = 1.0 / 3;
  EXPECT_NEAR(observed_order(s0, s1, s2, lambda(s0) - lambda(s1), lambda(s1) - lambda(s2)), 4.0, 1e-6);
}

TEST(SolidCli, WritesASolidModelThatReadsBackAndDescribes) {
  const std::string mesh = (temp_dir() / "bar.obj").string(), out = (temp_dir() / "bar.modes.h5").string();
  write_mesh(make_box_surface(0.1, 0.02, 0.01, 0.005), mesh);
  std::string err;
  ASSERT_EQ(run("modes " + mesh + " --solid --material aluminium --modes 4 -o " + out, &err), 0) << err;
  const ModalModel m = read_modal_model(out);
  EXPECT_EQ(m.kind, "solid");
  EXPECT_TRUE(m.closed);
  EXPECT_EQ(m.fe_degree, 2);
  EXPECT_EQ(m.num_modes(), 4);
  EXPECT_EQ(m.rigid_modes_removed, 6);
  EXPECT_GT(m.tetrahedra.rows(), 0);
  EXPECT_GT(signed_volume(m.mesh), 0);  // surface outward
  const std::string info = describe_artifact(out);
  EXPECT_NE(info.find("tetrahedr"), std::string::npos) << info;
  EXPECT_NE(info.find("FE degree 2"), std::string::npos) << info;
}

TEST(SolidCli, RefusesAnOpenSurface) {
  TriMesh box = make_box_surface(0.1, 0.02, 0.01, 0.005);
  box.triangles.conservativeResize(box.triangles.rows() - 2, 3);  // a hole
  const std::string mesh = (temp_dir() / "open.obj").string(), out = (temp_dir() / "open.modes.h5").string();
  write_mesh(box, mesh);
  std::string err;
  EXPECT_NE(run("modes " + mesh + " --solid -o " + out, &err), 0);
  EXPECT_NE(err.find("open"), std::string::npos) << err;
  EXPECT_NE(err.find("fix"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(out));
}

TEST(SolidCli, RefusesASelfIntersectingSurface) {
  const TriMesh both = overlapping_boxes();
  const std::string mesh = (temp_dir() / "overlap.obj").string(), out = (temp_dir() / "overlap.modes.h5").string();
  write_mesh(both, mesh);
  std::string err;
  EXPECT_NE(run("modes " + mesh + " --solid -o " + out, &err), 0);
  EXPECT_NE(err.find("self-intersect"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(out));
}
