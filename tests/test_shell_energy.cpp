// The shell energy: exact gradient and Hessian (against finite differences), frame invariance,
// and the bending patch test that separates a convergent model from the hinge energy.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>

#include "meshes/generators.h"
#include "modal/shell_energy.h"
#include "validation/shell_references.h"

namespace shellsound {
namespace {

Material steel_1mm() {
  Material m;
  m.name = "steel";
  m.youngs_modulus = 2e11;
  m.poisson_ratio = 0.3;
  m.density = 7850;
  m.thickness = 1e-3;
  return m;
}

// A perturbed n x n grid on [0, L]², each cell split along a random diagonal; optionally bent
// onto a cylinder of radius R (z = R - sqrt(R² - x²)) to have rest curvature.
TriMesh perturbed_grid(int n, double L, double jitter, double bend_radius, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  TriMesh m;
  m.vertices.resize((n + 1) * (n + 1), 3);
  const double h = L / n;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      const bool interior = i > 0 && j > 0 && i < n && j < n;
      double x = i * h + (interior ? jitter * h * u(rng) : 0);
      double y = j * h + (interior ? jitter * h * u(rng) : 0);
      double z = bend_radius > 0 ? bend_radius - std::sqrt(bend_radius * bend_radius - (x - L / 2) * (x - L / 2)) : 0;
      m.vertices.row(j * (n + 1) + i) << x, y, z;
    }
  m.triangles.resize(2 * n * n, 3);
  int t = 0;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int a = j * (n + 1) + i, b = a + 1, c = a + n + 1, d = c + 1;
      if (rng() % 2) {
        m.triangles.row(t++) << a, b, d;
        m.triangles.row(t++) << a, d, c;
      } else {
        m.triangles.row(t++) << a, b, c;
        m.triangles.row(t++) << b, d, c;
      }
    }
  return m;
}

Eigen::VectorXd random_state(const ShellEnergy& W, double scale_u, double scale_phi, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g;
  Eigen::VectorXd q(W.num_dofs());
  for (int i = 0; i < q.size(); ++i) q[i] = (i < 3 * W.num_vertices() ? scale_u : scale_phi) * g(rng);
  return q;
}

struct EnergyModels {
  BendingModel bending;
  MembraneModel membrane;
};
class ShellEnergyDerivatives : public ::testing::TestWithParam<EnergyModels> {};

TEST_P(ShellEnergyDerivatives, GradientAndHessianMatchFiniteDifferences) {
  const TriMesh mesh = perturbed_grid(4, 0.05, 0.25, 0.08, 7);
  const ShellEnergy W(mesh, steel_1mm(), GetParam().bending, GetParam().membrane);
  const Eigen::VectorXd q = random_state(W, 1e-3, 0.05, 3);  // deflections ~ h: nonlinear regime
  const Eigen::VectorXd g = W.gradient(q);
  const Eigen::MatrixXd H = Eigen::MatrixXd(W.hessian(q));
  const double eps = 1e-7;
  double grad_err = 0, hess_err = 0;
  for (int i = 0; i < W.num_dofs(); ++i) {
    Eigen::VectorXd qp = q, qm = q;
    const double step = eps * (i < 3 * W.num_vertices() ? 1.0 : 100.0);
    qp[i] += step;
    qm[i] -= step;
    grad_err = std::max(grad_err, std::abs((W.energy(qp) - W.energy(qm)) / (2 * step) - g[i]));
    const Eigen::VectorXd dg = (W.gradient(qp) - W.gradient(qm)) / (2 * step);
    hess_err = std::max(hess_err, (dg - H.col(i)).cwiseAbs().maxCoeff());
  }
  EXPECT_LT(grad_err, 1e-6 * g.cwiseAbs().maxCoeff());
  EXPECT_LT(hess_err, 1e-5 * H.cwiseAbs().maxCoeff());
  EXPECT_LT((H - H.transpose()).cwiseAbs().maxCoeff(), 1e-12 * H.cwiseAbs().maxCoeff());
}

TEST_P(ShellEnergyDerivatives, FrameInvariant) {
  const TriMesh mesh = perturbed_grid(4, 0.05, 0.25, 0.08, 11);
  const ShellEnergy W(mesh, steel_1mm(), GetParam().bending, GetParam().membrane);
  // A finite rotation (30 degrees about a skew axis) plus a translation costs no energy...
  const Eigen::Matrix3d R = Eigen::AngleAxisd(0.5236, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  Eigen::VectorXd q = Eigen::VectorXd::Zero(W.num_dofs());
  for (int v = 0; v < mesh.num_vertices(); ++v) {
    const Eigen::Vector3d x = mesh.vertices.row(v).transpose();
    q.segment<3>(3 * v) = R * x - x + Eigen::Vector3d(0.1, -0.2, 0.3);
  }
  const Eigen::VectorXd q_def = random_state(W, 1e-3, 0.0, 5);
  EXPECT_LT(W.energy(q), 1e-12 * W.energy(q_def));  // ...while a deformation of the same size does.
  // ...and the rest stiffness annihilates the infinitesimal rigid motions.
  const Eigen::SparseMatrix<double> K = W.rest_stiffness();
  const Eigen::MatrixXd KR = K * W.rigid_motions();
  EXPECT_LT(KR.cwiseAbs().maxCoeff(), 1e-9 * Eigen::MatrixXd(K).cwiseAbs().maxCoeff());
}

INSTANTIATE_TEST_SUITE_P(Models, ShellEnergyDerivatives,
                         ::testing::Values(EnergyModels{BendingModel::midedge, MembraneModel::cst},
                                           EnergyModels{BendingModel::hinge, MembraneModel::cst},
                                           EnergyModels{BendingModel::midedge, MembraneModel::smoothed},
                                           EnergyModels{BendingModel::midedge, MembraneModel::curved}),
                         [](const auto& info) {
                           return to_string(info.param.bending) + "_" + to_string(info.param.membrane);
                         });

// Linearized energy ½ qᵀ K q of w = ½ κ_xx x² + κ_xy x y + ½ κ_yy y² on a flat unstructured patch
// against the Kirchhoff plate energy D/2 ∫ [(1-ν) tr(H²) + ν (tr H)²] dA. For the mid-edge model
// the edge angles are set to the exact normal slopes at the edge midpoints (the Morley element's
// degrees of freedom): φ_e = -(∇w(m_e) - ḡ_e)·(t_e × ẑ), ḡ_e the mean of the adjacent faces' P1
// gradients that the reference director already carries. Every quadratic is then exact (patch
// test); the hinge energy has no such freedom and is not.
double quadratic_bending_ratio(BendingModel model, double kxx, double kxy, double kyy) {
  const double L = 0.1;
  const TriMesh mesh = perturbed_grid(8, L, 0.3, 0, 21);
  const Material mat = steel_1mm();
  const ShellEnergy W(mesh, mat, model);
  const Eigen::SparseMatrix<double> K = W.rest_stiffness();
  const int nu = 3 * mesh.num_vertices();
  auto w = [&](double x, double y) { return 0.5 * kxx * x * x + kxy * x * y + 0.5 * kyy * y * y; };
  auto grad_w = [&](double x, double y) { return Eigen::Vector2d(kxx * x + kxy * y, kxy * x + kyy * y); };
  Eigen::VectorXd q = Eigen::VectorXd::Zero(W.num_dofs());
  for (int v = 0; v < mesh.num_vertices(); ++v) q[3 * v + 2] = w(mesh.vertices(v, 0), mesh.vertices(v, 1));
  if (model == BendingModel::midedge) {
    auto face_gradient = [&](int t) {  // gradient of the P1 interpolant of w on triangle t
      Eigen::Matrix2d A;
      Eigen::Vector2d rhs;
      const Eigen::Vector2d p0 = mesh.vertices.row(mesh.triangles(t, 0)).head<2>().transpose();
      for (int k = 1; k < 3; ++k) {
        const Eigen::Vector2d pk = mesh.vertices.row(mesh.triangles(t, k)).head<2>().transpose();
        A.row(k - 1) = (pk - p0).transpose();
        rhs[k - 1] = w(pk.x(), pk.y()) - w(p0.x(), p0.y());
      }
      return Eigen::Vector2d(A.inverse() * rhs);
    };
    const auto& edges = W.topology().edges;
    for (size_t e = 0; e < edges.size(); ++e) {
      const Eigen::Vector2d a = mesh.vertices.row(edges[e].v0).head<2>().transpose();
      const Eigen::Vector2d b = mesh.vertices.row(edges[e].v1).head<2>().transpose();
      const Eigen::Vector2d t = (b - a).normalized();
      const Eigen::Vector2d t_cross_z(t.y(), -t.x());
      const Eigen::Vector2d mid = 0.5 * (a + b);
      Eigen::Vector2d g_ref = face_gradient(edges[e].tri[0]);
      if (edges[e].tri[1] >= 0) g_ref = 0.5 * (g_ref + face_gradient(edges[e].tri[1]));
      q[nu + int(e)] = -(grad_w(mid.x(), mid.y()) - g_ref).dot(t_cross_z);
    }
  }
  const double discrete = 0.5 * q.dot(K * q);
  const double D = mat.youngs_modulus * std::pow(mat.thickness, 3) / (12 * (1 - 0.09));
  const double trH = kxx + kyy, trH2 = kxx * kxx + 2 * kxy * kxy + kyy * kyy;
  const double exact = 0.5 * D * ((1 - 0.3) * trH2 + 0.3 * trH * trH) * L * L;
  return discrete / exact;
}

TEST(ShellBending, MidedgePassesThePatchTestOnUnstructuredMeshes) {
  EXPECT_NEAR(quadratic_bending_ratio(BendingModel::midedge, 1.0, 0.0, 0.0), 1.0, 1e-6);  // cylindrical
  EXPECT_NEAR(quadratic_bending_ratio(BendingModel::midedge, 1.0, 0.0, 1.0), 1.0, 1e-6);  // spherical
  EXPECT_NEAR(quadratic_bending_ratio(BendingModel::midedge, 0.0, 1.0, 0.0), 1.0, 1e-6);  // twist
  EXPECT_NEAR(quadratic_bending_ratio(BendingModel::midedge, 0.3, -0.7, 1.1), 1.0, 1e-6);
}

TEST(ShellBending, HingeEnergyIsTooStiffOnCylindricalBending) {
  // docs/theory.md §5.2: about 3x; assert it is far from 1 so the default can never silently be it.
  EXPECT_GT(quadratic_bending_ratio(BendingModel::hinge, 1.0, 0.0, 0.0), 1.5);
}

// StVK energy of a uniform Green strain E over area A: A · Eh/(2(1-ν²)) · [(1-ν) tr(E²) + ν (tr E)²].
double uniform_strain_energy(const Material& mat, double area, const Eigen::Matrix2d& E) {
  const double nu = mat.poisson_ratio;
  return area * mat.thickness * mat.youngs_modulus / (2 * (1 - nu * nu)) *
         ((1 - nu) * (E * E).trace() + nu * E.trace() * E.trace());
}

class ShellMembrane : public ::testing::TestWithParam<MembraneModel> {};

// The membrane patch test: a uniform in-plane deformation gradient F (stretch and shear) of an
// irregular flat mesh gets the exact energy of E = ½(FᵀF - I), with either membrane (the smoothed
// strain is a mean of equal strains there).
TEST_P(ShellMembrane, UniformStrainEnergyIsExactOnAnIrregularMesh) {
  const TriMesh mesh = perturbed_grid(5, 0.1, 0.3, 0, 4);
  const Material mat = steel_1mm();
  const ShellEnergy W(mesh, mat, BendingModel::midedge, GetParam());
  Eigen::Matrix2d G;
  G << 1e-3, 4e-4, -7e-4, 2e-3;
  const Eigen::Matrix2d F = Eigen::Matrix2d::Identity() + G;
  Eigen::VectorXd q = Eigen::VectorXd::Zero(W.num_dofs());
  for (int v = 0; v < mesh.num_vertices(); ++v)
    q.segment<2>(3 * v) = G * Eigen::Vector2d(mesh.vertices(v, 0), mesh.vertices(v, 1));
  const double exact = uniform_strain_energy(mat, 0.01, 0.5 * (F.transpose() * F - Eigen::Matrix2d::Identity()));
  EXPECT_NEAR(W.membrane_energy(q) / exact, 1.0, 1e-10);
  EXPECT_LT(std::abs(W.bending_energy(q)), 1e-12 * exact);
}

// On a curved irregular mesh, scaling by λ about any point strains every facet by
// E = ½(λ² - 1) I: the smoothed membrane's unfolding of the neighbours keeps that exact.
TEST_P(ShellMembrane, UniformScalingOfACurvedMeshIsExact) {
  const TriMesh mesh = perturbed_grid(5, 0.05, 0.3, 0.06, 9);
  const Material mat = steel_1mm();
  const ShellEnergy W(mesh, mat, BendingModel::midedge, GetParam());
  const double lambda = 1.002;
  Eigen::VectorXd q = Eigen::VectorXd::Zero(W.num_dofs());
  for (int v = 0; v < mesh.num_vertices(); ++v) q.segment<3>(3 * v) = (lambda - 1) * mesh.vertices.row(v).transpose();
  const double e = 0.5 * (lambda * lambda - 1);
  const double exact = uniform_strain_energy(mat, surface_area(mesh), e * Eigen::Matrix2d::Identity());
  EXPECT_NEAR(W.membrane_energy(q) / exact, 1.0, 1e-10);
}

INSTANTIATE_TEST_SUITE_P(Models, ShellMembrane,
                         ::testing::Values(MembraneModel::cst, MembraneModel::smoothed, MembraneModel::curved),
                         [](const auto& info) { return to_string(info.param); });

// Where the strain varies the smoothed membrane is softer than the constant-strain triangle: ψ is
// convex in E, so by Jensen's inequality ψ(Ē_e) is at most the mean of its triangles' ψ, with
// equality only for equal strains; the second bound catches a smoothing that loses the strain.
TEST(ShellMembrane, SmoothedIsSofterThanTheConstantStrainTriangleUnderVaryingStrain) {
  const TriMesh mesh = perturbed_grid(6, 0.1, 0.3, 0, 5);
  const Material mat = steel_1mm();
  const ShellEnergy cst(mesh, mat, BendingModel::midedge, MembraneModel::cst);
  const ShellEnergy smoothed(mesh, mat, BendingModel::midedge, MembraneModel::smoothed);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(cst.num_dofs());
  for (int v = 0; v < mesh.num_vertices(); ++v) {
    const double x = mesh.vertices(v, 0), y = mesh.vertices(v, 1);
    q[3 * v] = 1e-2 * x * y;  // u_x = c x y: E_xx = c y varies across the patch
  }
  const double w_cst = cst.membrane_energy(q), w_smoothed = smoothed.membrane_energy(q);
  EXPECT_LT(w_smoothed, w_cst);
  EXPECT_GT(w_smoothed, 0.5 * w_cst);
}

// On flat parts the curved membrane is the constant-strain triangle exactly, in any state: the
// rest sagittas vanish (all vertex normals are parallel), so the patch is the flat facet.
TEST(ShellMembrane, CurvedIsTheConstantStrainTriangleOnFlatParts) {
  const TriMesh mesh = perturbed_grid(5, 0.1, 0.3, 0, 6);
  const ShellEnergy cst(mesh, steel_1mm(), BendingModel::midedge, MembraneModel::cst);
  const ShellEnergy curved(mesh, steel_1mm(), BendingModel::midedge, MembraneModel::curved);
  const Eigen::VectorXd q = random_state(cst, 2e-3, 0.05, 8);
  EXPECT_NEAR(curved.membrane_energy(q) / cst.membrane_energy(q), 1.0, 1e-13);
}

// A crease stays a fold: two flat halves joined at 90° (above kCreaseAngle) have
// split vertex normals at the fold line, so no edge node is lifted and the curved membrane is
// the constant-strain triangle there too. (With the normals averaged across the fold, the edges
// leaving it would carry sagittas of about a tenth of their length.)
TEST(ShellMembrane, CurvedKeepsACreaseAFold) {
  const double L = 0.1;
  TriMesh mesh = perturbed_grid(6, L, 0, 0, 12);
  for (int v = 0; v < mesh.num_vertices(); ++v) {
    const double x = mesh.vertices(v, 0);
    mesh.vertices(v, 0) = std::min(x, L / 2);
    mesh.vertices(v, 2) = std::max(0.0, x - L / 2);
  }
  const ShellEnergy cst(mesh, steel_1mm(), BendingModel::midedge, MembraneModel::cst);
  const ShellEnergy curved(mesh, steel_1mm(), BendingModel::midedge, MembraneModel::curved);
  const Eigen::VectorXd q = random_state(cst, 2e-3, 0.05, 13);
  EXPECT_NEAR(curved.membrane_energy(q) / cst.membrane_energy(q), 1.0, 1e-13);
}

// The radial membrane force of a smooth radial field w = ε P_2(cos θ) on a free sphere: the
// linear membrane strain of a purely radial displacement is (w/R) I, so the radial force on
// vertex v is 2Eh/((1-ν)R²) ∫φ_v w dA ≈ 2Eh/((1-ν)R²) w_v A_v (A_v: a third of its triangles'
// areas), with no derivatives of w. On an irregular gmsh mesh the constant-strain triangle
// measures the hoop strain through the facets' tilt, with an error of first order in h|∇w|
// that varies from vertex to vertex: the mesh-scale forcing that mixed wrinkles into the thin
// sphere's modes. The curved patch's error is ten times smaller and falls with the mesh size.
double radial_force_error(const TriMesh& mesh, double R, MembraneModel model) {
  Material mat = steel_1mm();
  mat.thickness = 1e-5;  // bending ~ (h/ℓ)² ~ 1e-5 of the membrane's force: negligible
  const int nv = mesh.num_vertices();
  const Eigen::VectorXd vertex_area = vertex_areas(mesh);
  const ShellEnergy W(mesh, mat, BendingModel::midedge, model);
  Eigen::VectorXd u = Eigen::VectorXd::Zero(W.num_dofs()), w(nv);
  for (int v = 0; v < nv; ++v) {
    const Eigen::Vector3d x = mesh.vertices.row(v).transpose() / R;
    w[v] = 1e-6 * 0.5 * (3 * x.z() * x.z() - 1);
    u.segment<3>(3 * v) = w[v] * x;
  }
  const Eigen::VectorXd f = W.rest_stiffness() * u;
  const double c = 2 * mat.youngs_modulus * mat.thickness / ((1 - mat.poisson_ratio) * R * R);
  double err2 = 0, ref2 = 0;
  for (int v = 0; v < nv; ++v) {
    const Eigen::Vector3d x = mesh.vertices.row(v).transpose() / R;
    const double expected = c * w[v] * vertex_area[v];
    err2 += std::pow(f.segment<3>(3 * v).dot(x) - expected, 2);
    ref2 += expected * expected;
  }
  return std::sqrt(err2 / ref2);
}

// Measured (rms over the vertices, relative): gmsh spheres of 1000 / 4000 / 16000 triangles,
// constant-strain triangle 7.6e-2 / 6.1e-2 / 5.0e-2 (barely converging), curved patch 1.9e-2 /
// 6.5e-3 / 2.0e-3.
TEST(ShellMembrane, CurvedMembraneForceOfASmoothRadialFieldOnAnIrregularSphereIsSmooth) {
  const double R = 0.1;
  MeshSize coarse, fine;
  coarse.triangles = 1000;
  fine.triangles = 4000;
  const TriMesh coarse_mesh = make_sphere(R, coarse), fine_mesh = make_sphere(R, fine);
  const double curved_coarse = radial_force_error(coarse_mesh, R, MembraneModel::curved);
  const double curved_fine = radial_force_error(fine_mesh, R, MembraneModel::curved);
  const double cst_fine = radial_force_error(fine_mesh, R, MembraneModel::cst);
  EXPECT_LT(curved_fine, 1e-2);
  EXPECT_GT(curved_coarse / curved_fine, 2.0);  // of higher than first order (h halves)
  EXPECT_GT(cst_fine, 4 * curved_fine);
}

}  // namespace
}  // namespace shellsound
