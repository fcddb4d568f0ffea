// Thin-shell modes against exact solutions (docs/theory.md §4): free spherical shells on an
// icosphere and on an unstructured gmsh mesh, thin to thick; free square and circular plates on
// unstructured meshes; rigid-mode count, backward errors, M-orthonormality, sqrt(E/ρ) scaling.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "meshes/generators.h"
#include "modal/shell_modes.h"
#include "validation/convergence.h"
#include "validation/shell_validation.h"
#include "validation/shell_references.h"

namespace shellsound {
namespace {

Material steel(double thickness, double nu = 0.29) {
  Material m = load_material("steel");
  m.poisson_ratio = nu;
  m.thickness = thickness;
  return m;
}

ModalModel solve(const TriMesh& mesh, const Material& mat, bool closed, EigenSolveOptions so) {
  ShellModesOptions opt;
  opt.solve = so;
  opt.solve.progress = false;
  return compute_shell_modes(mesh, mat, closed, opt);
}

struct SphereCase {
  const char* name;
  bool icosahedral;           // geodesic icosphere (20 k² triangles) or a gmsh frontal mesh
  int size;                   // k, or the gmsh triangle target
  double thickness_over_radius;
  MassModel mass;
  MembraneModel membrane = MembraneModel::cst;
};

class FreeSphericalShell : public ::testing::TestWithParam<SphereCase> {};

TEST_P(FreeSphericalShell, MatchesHayekTorsionalAndBreathingModes) {
  const double R = 0.1;
  const SphereCase c = GetParam();
  MeshSize size;
  size.triangles = c.size;
  const TriMesh mesh = c.icosahedral ? make_geodesic_sphere(R, c.size) : make_sphere(R, size);
  ASSERT_LE(mesh.num_triangles(), 20000);
  const SphereCheck s = check_free_sphere(mesh, R, steel(c.thickness_over_radius * R), c.mass, c.membrane);
  EXPECT_EQ(s.rigid_modes_removed, 6);
  EXPECT_LE(s.max_residual, 1e-12);
  EXPECT_LE(s.max_orthonormality_error, 1e-10);
  // n = 2..8: 2n+1 consecutive modes with >= 0.99 of their radial displacement in degree n,
  // each within 2 % of Hayek's lower branch, spread <= 1 %.
  for (const MultipletCheck& m : s.lower_branch) {
    ASSERT_EQ(int(m.members.size()), 2 * m.degree + 1) << "degree " << m.degree << ", exact " << m.exact_hz << " Hz";
    EXPECT_EQ(m.members.back() - m.members.front(), 2 * m.degree) << "degree " << m.degree << " is not consecutive";
    EXPECT_LE(m.max_relative_error, 0.02) << "degree " << m.degree;
    EXPECT_LE(m.spread, 0.01) << "degree " << m.degree;
  }
  // The torsional n = 2 multiplet within 2 %, each exact shape captured by the band's modes.
  ASSERT_EQ(s.torsional_hz.size(), 5u);
  for (int k = 0; k < 5; ++k) {
    EXPECT_GE(s.torsional_captured[k], 0.95) << "torsional field " << k;
    EXPECT_NEAR(s.torsional_hz[k] / s.torsional_exact_hz, 1.0, 0.02) << "torsional field " << k;
  }
  // The breathing shape lies in the modes of its band, at its frequency within 1 % (by subspace:
  // on very thin shells it hybridizes with the hundreds of high-order modes around it); where
  // a single mode carries it (>= 0.95 of its M-norm), that mode is within 1 % too.
  EXPECT_GE(s.breathing_captured, 0.95);
  EXPECT_NEAR(s.breathing_subspace_hz / s.breathing_exact_hz, 1.0, 0.01);
  EXPECT_LE(s.breathing_hz.size(), 1u);
  for (double f : s.breathing_hz) EXPECT_NEAR(f / s.breathing_exact_hz, 1.0, 0.01);
}

auto case_name = [](const auto& info) { return std::string(info.param.name); };

// h/R = 0.01: the 5120-triangle icosphere (k = 16) and a 10k-triangle gmsh mesh.
INSTANTIATE_TEST_SUITE_P(Meshes, FreeSphericalShell,
                         ::testing::Values(SphereCase{"icosphere", true, 16, 0.01, MassModel::lumped},
                                           SphereCase{"gmsh", false, 10000, 0.01, MassModel::lumped}),
                         case_name);

// h/R = 0.05: bending-dominated multiplets need the finer meshes (k = 31: 19,220 triangles).
INSTANTIATE_TEST_SUITE_P(Thick, FreeSphericalShell,
                         ::testing::Values(SphereCase{"icosphere", true, 31, 0.05, MassModel::lumped},
                                           SphereCase{"gmsh", false, 19000, 0.05, MassModel::lumped}),
                         case_name);

// h/R = 1e-4 with the consistent mass: with the lumped one (the default), under-resolved
// mesh-scale membrane modes fall near 7.14 kHz, below n = 4 (7.42 kHz), whatever the refinement.
// On the irregular gmsh mesh the constant-strain triangle's hoop strain (through the facets'
// tilt) mixes mesh-scale radial wrinkles into degrees 7-9 (0.4 % apart): n = 8 had 1 of 17 modes
// at 0.99 purity. The curved membrane (a quadratic patch through the rest curvature) makes all
// of them pure (docs/validation.md, "Very thin spherical shell"); on the geodesic sphere either membrane passes.
INSTANTIATE_TEST_SUITE_P(Thin, FreeSphericalShell,
                         ::testing::Values(SphereCase{"icosphere", true, 31, 1e-4, MassModel::consistent},
                                           SphereCase{"gmsh_curved", false, 19000, 1e-4, MassModel::consistent,
                                                      MembraneModel::curved}),
                         case_name);

TEST(FreePlate, SquarePlateFirstFiveElasticModes) {
  const PlateCheck p = check_square_plate(6000);
  EXPECT_LE(p.max_relative_error, 0.02);
}

TEST(FreePlate, CircularPlateModes) {
  const PlateCheck p = check_circular_plate(6000);
  EXPECT_LE(p.max_relative_error, 0.02);
}

TEST(ShellModes, FrequenciesScaleWithSqrtEOverRho) {
  const TriMesh mesh = make_icosphere(0.1, 2);
  Material mat = steel(1e-3);
  EigenSolveOptions so;
  so.num_modes = 8;
  const ModalModel base = solve(mesh, mat, true, so);
  mat.youngs_modulus *= 9;
  mat.density *= 2.25;  // sqrt(E/ρ) doubles
  const ModalModel scaled = solve(mesh, mat, true, so);
  for (int i = 0; i < 8; ++i) EXPECT_NEAR(scaled.frequency_hz(i) / base.frequency_hz(i), 2.0, 1e-8);
}

// The very-thin warning: curved shells whose thickness × curvature is at most 1.2e-3 with the
// CST or the lumped mass (the settings the spheres at h/R = 1e-3 and 1e-4 fail with), not the
// validated thin settings, not a 1 mm sphere, not a thin flat plate, not the default can.
TEST(ShellModes, WarnsAboutVeryThinCurvedShellsOnly) {
  const TriMesh sphere = make_icosphere(0.1, 3);
  const EdgeTopology topology = build_edge_topology(sphere);
  auto warning_for = [](const TriMesh& mesh, const EdgeTopology& topo, double thickness, const ShellModesOptions& o) {
    return very_thin_shell_warning(mesh, topo, steel(thickness), o);
  };
  ShellModesOptions defaults, thin_settings, curved_lumped;
  thin_settings.membrane = curved_lumped.membrane = MembraneModel::curved;
  thin_settings.mass = MassModel::consistent;
  const std::string warning = warning_for(sphere, topology, 1e-5, defaults);
  EXPECT_NE(warning.find("--membrane curved --mass consistent"), std::string::npos) << warning;
  EXPECT_NE(warning_for(sphere, topology, 1e-4, defaults), "");
  EXPECT_NE(warning_for(sphere, topology, 1e-5, curved_lumped), "");
  EXPECT_EQ(warning_for(sphere, topology, 1e-5, thin_settings), "");
  EXPECT_EQ(warning_for(sphere, topology, 1e-3, defaults), "");
  MeshSize size;
  size.triangles = 2000;
  const TriMesh plate = make_plate(0.2, 0.2, size), can = make_can(0.08, 0.2, size);
  EXPECT_EQ(warning_for(plate, build_edge_topology(plate), 1e-5, defaults), "");
  EXPECT_EQ(warning_for(can, build_edge_topology(can), 5e-4, defaults), "");
}

TEST(ShellModes, DisconnectedBodyHasSixRigidModesPerPiece) {
  TriMesh a = make_icosphere(0.05, 2), b = make_icosphere(0.05, 2);
  TriMesh both;
  both.vertices.resize(a.num_vertices() * 2, 3);
  both.triangles.resize(a.num_triangles() * 2, 3);
  both.vertices << a.vertices, (b.vertices.rowwise() + Eigen::RowVector3d(0.2, 0, 0));
  both.triangles << a.triangles, (b.triangles.array() + a.num_vertices()).matrix();
  EigenSolveOptions so;
  so.num_modes = 4;
  so.expected_rigid_modes = 12;
  const ModalModel model = solve(both, steel(1e-3), true, so);
  EXPECT_EQ(model.rigid_modes_removed, 12);
}

}  // namespace
}  // namespace shellsound

namespace shellsound {
namespace {
TEST(ShellModes, CircularPlateConvergesAtSecondOrder) {
  // Against the exact Kirchhoff frequencies, over two halvings of the edge length: the summed
  // relative error of the first five modes falls as h² (CST membrane + Morley-type bending).
  std::vector<double> errors;
  for (int triangles : {1000, 4000, 16000}) {
    const PlateCheck p = check_circular_plate(triangles);
    double e = 0;
    for (size_t i = 0; i < p.exact_hz.size(); ++i) e += std::abs(p.computed_hz[i] / p.exact_hz[i] - 1);
    errors.push_back(e);
  }
  for (int k = 0; k < 2; ++k) {
    const double order = std::log2(errors[k] / errors[k + 1]);  // h halves with 4x the triangles
    EXPECT_GT(order, 1.6) << "refinement " << k;
    EXPECT_LT(order, 2.6) << "refinement " << k;
  }
}

TEST(ShellModes, DefaultCanConvergenceTable) {
  // The default can over two halvings of the edge length (a coarse `shellsound validate
  // convergence`): every mode's change shrinks with refinement. The observed orders are
  // reported, not asserted: modes that bend the welded bottom edge converge at first order
  // (the discrete crease is a joint of stiffness ~ D/h), the others at 1.5-1.8 here.
  const ConvergenceStudy s = run_can_convergence({0.016, 0.008, 0.004}, 10);
  ASSERT_EQ(s.mode_order.size(), 10u);
  for (int i = 0; i < 10; ++i) {
    const double d1 = std::abs(s.levels[1].frequencies_hz[i] - s.levels[0].frequencies_hz[i]);
    const double d2 = std::abs(s.levels[2].frequencies_hz[i] - s.levels[1].frequencies_hz[i]);
    EXPECT_LT(d2, 0.7 * d1) << "mode " << i;
    EXPECT_GT(s.mode_order[i], 0.5) << "mode " << i;
  }
}
}  // namespace
}  // namespace shellsound
