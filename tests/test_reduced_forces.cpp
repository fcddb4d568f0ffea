// Reduced nonlinear remainder (synthesis/nonlinear/reduced_forces.h): the hand-differentiated element
// kernel against ShellEnergy's forward-mode energy and gradient; force = ∇V by finite
// differences; second-order vanishing at q = 0 (slope 2 of |force| and 3 of V in log-log);
// the exact remainder equals the cubature remainder with the rule {all elements, weight 1}.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <utility>
#include <random>

#include "common/error.h"
#include "meshes/generators.h"
#include "modal/shell_energy.h"
#include "modal/shell_modes.h"
#include "synthesis/nonlinear/element_batches.h"
#include "synthesis/nonlinear/element_kernel.h"
#include "synthesis/nonlinear/reduced_forces.h"
#include "tests/small_can_modes.h"

namespace shellsound {
namespace {

// A small can (open top, crease at the bottom, boundary edges at the rim) and 12 modes.
const ModalModel& small_can() {
  static const ModalModel model = testing_helpers::small_can_modes(600, 12);
  return model;
}

// A pose whose peak vertex deflection is `peak` (m).
Eigen::VectorXd pose(const ReducedBasis& b, int num_vertices, double peak, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal;
  Eigen::VectorXd q(b.dimension());
  for (int i = 0; i < q.size(); ++i) q[i] = normal(rng) * std::sqrt(b.eigenvalues[0] / b.eigenvalues[i]);
  const Eigen::VectorXd u = b.U.topRows(3 * num_vertices) * q;
  double m = 0;
  for (int v = 0; v < num_vertices; ++v) m = std::max(m, u.segment<3>(3 * v).norm());
  return q * (peak / m);
}

// The AVX-512 kernel (eight elements per call) computes what the scalar one does, lane by lane,
// in the Taylor branch of its sincos (half-angles ≤ 1/2) and in the libm one.
TEST(ReducedForces, PackedKernelMatchesScalar) {
  __builtin_cpu_init();
  if (!__builtin_cpu_supports("avx512f") || !__builtin_cpu_supports("avx512vl"))
    GTEST_SKIP() << "no AVX-512 on this CPU: the packed kernel is not used";
  const ModalModel& model = small_can();
  const ShellRemainderKernel kernel(model);
  std::vector<int> interior;
  for (int e = 0; e < kernel.num_elements(); ++e) {
    const ShellElementRest& r = kernel.rest(e);
    if (r.has_flap[0] && r.has_flap[1] && r.has_flap[2]) interior.push_back(e);
  }
  ASSERT_GE(interior.size(), 64u);
  std::mt19937 rng(3);
  std::normal_distribution<double> normal;
  const double h = model.material.thickness;
  double worst = 0;
  for (size_t b = 0; b + 8 <= 64; b += 8) {
    const ShellElementRest* eight[8];
    alignas(64) Lane8 u8[21], rho8[21], V8;
    double u[8][21];
    const double angle = b < 32 ? 0.2 : 1.5;  // half-angles 0.1 (Taylor) or 0.75 (libm)
    for (int l = 0; l < 8; ++l) {
      eight[l] = &kernel.rest(interior[b + size_t(l)]);
      for (int i = 0; i < 21; ++i) u8[i].v[l] = u[l][i] = normal(rng) * (i < 18 ? 2 * h : angle);
    }
    const ElementRestT<Lane8> packed = pack_rests(eight);
    const double sum = packed_element_remainder(packed, u8, rho8, &V8);
    double V_total = 0;
    for (int l = 0; l < 8; ++l) {
      double rho[21];
      const double V = ShellRemainderKernel::remainder(*eight[l], u[l], rho);
      V_total += V;
      double scale = 0;
      for (int i = 0; i < 21; ++i) scale = std::max(scale, std::abs(rho[i]));
      for (int i = 0; i < 21; ++i) worst = std::max(worst, std::abs(rho8[i].v[l] - rho[i]) / scale);
      EXPECT_NEAR(V8.v[l], V, 1e-12 * std::abs(V)) << "batch " << b << " lane " << l;
    }
    EXPECT_NEAR(sum, V_total, 1e-12 * std::abs(V_total));
  }
  std::printf("packed vs scalar kernel: largest force difference %.1e of the element's largest entry\n", worst);
  EXPECT_LE(worst, 1e-12);
}

TEST(ReducedForces, ElementKernelMatchesShellEnergy) {
  const ModalModel& model = small_can();
  const ShellEnergy energy(model.mesh, model.material, BendingModel::midedge);
  const ShellRemainderKernel kernel(model);
  ASSERT_EQ(kernel.num_elements(), energy.num_elements());
  ASSERT_EQ(kernel.num_dofs(), energy.num_dofs());
  std::mt19937 rng(7);
  std::normal_distribution<double> normal;
  const double h = model.material.thickness;
  Eigen::VectorXd q(energy.num_dofs());
  // Large deformations (about 2h per vertex, 0.2 rad per angle) so that the nonlinear terms count.
  for (int i = 0; i < q.size(); ++i) q[i] = normal(rng) * (i < 3 * energy.num_vertices() ? 2 * h : 0.2);
  int boundary = 0;
  for (int e = 0; e < kernel.num_elements(); e += 7) {
    const auto& dofs = kernel.element_dofs(e);
    const std::vector<int> ref_dofs = energy.element_dofs(e);
    double u[21], g[21];
    for (int i = 0; i < 21; ++i) {
      ASSERT_EQ(dofs[size_t(i)], ref_dofs[size_t(i)]);
      u[i] = dofs[size_t(i)] >= 0 ? q[dofs[size_t(i)]] : 0.0;
      boundary += i >= 9 && i < 18 && dofs[size_t(i)] < 0;
    }
    const double W = ShellRemainderKernel::energy(kernel.rest(e), u, g);
    const double W_ref = energy.element_energy(e, q);
    const Eigen::VectorXd g_ref = energy.element_gradient(e, q);
    EXPECT_NEAR(W, W_ref, 1e-10 * std::abs(W_ref)) << "element " << e;
    double gmax = 0, diff = 0;
    for (int i = 0; i < 21; ++i) gmax = std::max(gmax, std::abs(g_ref[i])), diff = std::max(diff, std::abs(g[i] - g_ref[i]));
    EXPECT_LE(diff, 1e-9 * gmax) << "element " << e;
  }
  EXPECT_GT(boundary, 0) << "no rim (boundary) triangle was checked";
}

TEST(ReducedForces, RemainderIsExactlyZeroAtRest) {
  // At u = 0: ρ = 0 and the potential 0 exactly (the rest strains are computed by the same code).
  const ModalModel& model = small_can();
  const ShellRemainderKernel kernel(model);
  const double zero[21] = {};
  double rho[21];
  for (int e = 0; e < kernel.num_elements(); e += 13) {
    EXPECT_EQ(ShellRemainderKernel::remainder(kernel.rest(e), zero, rho), 0.0);
    for (int i = 0; i < 21; ++i) EXPECT_EQ(rho[i], 0.0);
  }
}

TEST(ReducedForces, ForceIsTheGradientOfThePotential) {
  const ModalModel& model = small_can();
  const ReducedBasis basis = modal_basis(model, 0);
  const auto exact = make_exact_remainder(model, basis);
  ASSERT_EQ(exact->dimension(), 12);
  const Eigen::VectorXd q = pose(basis, model.mesh.num_vertices(), 2 * model.material.thickness, 3);
  Eigen::VectorXd f;
  const double V = exact->evaluate(q, &f);
  EXPECT_GT(V, 0.0);
  // Central differences, step 1e-4 of |q|: truncation O(δ²) and roundoff both below 1e-6.
  const double delta = 1e-4 * q.norm();
  double err = 0;
  for (int i = 0; i < q.size(); ++i) {
    Eigen::VectorXd qp = q, qm = q;
    qp[i] += delta;
    qm[i] -= delta;
    const double fd = (exact->evaluate(qp, nullptr) - exact->evaluate(qm, nullptr)) / (2 * delta);
    err = std::max(err, std::abs(fd - f[i]));
  }
  EXPECT_LE(err, 1e-6 * f.cwiseAbs().maxCoeff());
}

TEST(ReducedForces, VanishesToSecondOrderAtRest) {
  const ModalModel& model = small_can();
  const ReducedBasis basis = modal_basis(model, 0);
  const auto exact = make_exact_remainder(model, basis);
  const Eigen::VectorXd q = pose(basis, model.mesh.num_vertices(), model.material.thickness, 5);
  // |force(s q)| ∝ s² and V(s q) ∝ s³ as s → 0: slopes over peak deflections 1e-4 h .. 1e-5 h.
  // Not larger: on a thin curved shell the cubic terms overtake the quadratic ones once the
  // deflection w ≳ h²/R (about 0.01 h here; the slope is 2.3 over 1e-2 .. 1e-4 h).
  Eigen::VectorXd f1, f2;
  const double s1 = 1e-4, s2 = 1e-5;
  const double V1 = exact->evaluate(s1 * q, &f1), V2 = exact->evaluate(s2 * q, &f2);
  const double force_slope = std::log(f1.norm() / f2.norm()) / std::log(s1 / s2);
  const double energy_slope = std::log(std::abs(V1) / std::abs(V2)) / std::log(s1 / s2);
  EXPECT_NEAR(force_slope, 2.0, 0.05);
  EXPECT_NEAR(energy_slope, 3.0, 0.05);
  // And it is small against the linear force Λq there.
  const Eigen::VectorXd linear = basis.eigenvalues.cwiseProduct(s2 * q);
  EXPECT_LE(f2.norm(), 1e-6 * linear.norm());
  // Down to 1e-8 h the force keeps its slope: no roundoff floor (the bending strain is computed
  // in perturbation form; as a difference s(x̄+u) − s̄ it had a floor of ~1e-9 |Λq| at 1e-6 h,
  // so the slope over 1e-6 .. 1e-8 h came out about 0.3).
  Eigen::VectorXd f3, f4;
  exact->evaluate(1e-6 * q, &f3);
  exact->evaluate(1e-8 * q, &f4);
  EXPECT_NEAR(std::log10(f3.norm() / f4.norm()) / 2.0, 2.0, 0.05);
}

TEST(ReducedForces, CubatureWithAllElementsAtWeightOneIsExact) {
  const ModalModel& model = small_can();
  const ReducedBasis basis = modal_basis(model, 8);
  const auto exact = make_exact_remainder(model, basis);
  CubatureRule all;
  for (int e = 0; e < model.mesh.num_triangles(); ++e) all.elements.push_back(e), all.weights.push_back(1.0);
  all.num_modes = basis.dimension();
  all.mode_index = basis.mode_index;
  const auto cubature = make_cubature_remainder(model, basis, all);
  for (unsigned seed : {1u, 2u}) {
    const Eigen::VectorXd q = pose(basis, model.mesh.num_vertices(), 3 * model.material.thickness, seed);
    Eigen::VectorXd fe, fc;
    const double Ve = exact->evaluate(q, &fe), Vc = cubature->evaluate(q, &fc);
    EXPECT_NEAR(Vc, Ve, 1e-12 * std::abs(Ve));
    EXPECT_LE((fc - fe).norm(), 1e-12 * fe.norm());
  }
  // Half the weights: half the force (the rule is a weighted sum, not a lookup).
  CubatureRule half = all;
  for (double& w : half.weights) w = 0.5;
  const Eigen::VectorXd q = pose(basis, model.mesh.num_vertices(), model.material.thickness, 9);
  Eigen::VectorXd fe, fh;
  exact->evaluate(q, &fe);
  make_cubature_remainder(model, basis, half)->evaluate(q, &fh);
  EXPECT_LE((2 * fh - fe).norm(), 1e-12 * fe.norm());
}

TEST(ReducedForces, Float32RowsStayCloseAndConsistent) {
  // Rows of U rounded to float (relative 2⁻²⁴ per entry), and on AVX-512 the gather and the
  // per-point scatter in float arithmetic too: the force moves by far less than any cubature error
  // (the remainder sums element forces that largely cancel, which amplifies the rounding, hence
  // 1e-5 and not 1e-7; measured 5.5e-6 at 0.1 h with the rows stored relative to each element's
  // first vertex, 2.3e-5 with absolute rows), and it is the gradient of the float64 potential to
  // 1e-4 (central differences of that potential, which are good to about 1e-9 here).
  const ModalModel& model = small_can();
  const ReducedBasis basis = modal_basis(model, 0);
  CubatureRule all;
  for (int e = 0; e < model.mesh.num_triangles(); ++e) all.elements.push_back(e), all.weights.push_back(1.0);
  const auto f64 = make_cubature_remainder(model, basis, all, CubatureStorage::float64);
  const auto f32 = make_cubature_remainder(model, basis, all, CubatureStorage::float32);
  for (double peak : {0.1, 1.0, 3.0}) {
    const Eigen::VectorXd q = pose(basis, model.mesh.num_vertices(), peak * model.material.thickness, 21);
    Eigen::VectorXd a, b;
    f64->evaluate(q, &a);
    const double V = f32->evaluate(q, &b);
    std::printf("peak %.1f h: float32 rows %.2e from float64\n", peak, (a - b).norm() / a.norm());
    EXPECT_LE((a - b).norm(), 1e-5 * a.norm()) << "peak " << peak << " h";
    EXPECT_GT((a - b).norm(), 0.0) << "float32 storage did not round anything";
    EXPECT_NEAR(V, f64->evaluate(q, nullptr), 1e-5 * V) << "peak " << peak << " h";
    const double delta = 1e-4 * q.norm();
    double err = 0;
    for (int i = 0; i < q.size(); ++i) {
      Eigen::VectorXd qp = q, qm = q;
      qp[i] += delta;
      qm[i] -= delta;
      err = std::max(err, std::abs((f64->evaluate(qp, nullptr) - f64->evaluate(qm, nullptr)) / (2 * delta) - b[i]));
    }
    EXPECT_LE(err, 1e-4 * b.cwiseAbs().maxCoeff()) << "peak " << peak << " h";
    EXPECT_GT(V, 0.0);
  }
  // Second-order vanishing survives the rounding: ρ(ũ) is O(|ũ|²) for any ũ.
  const Eigen::VectorXd q = pose(basis, model.mesh.num_vertices(), model.material.thickness, 5);
  Eigen::VectorXd g1, g2;
  f32->evaluate(1e-4 * q, &g1);
  f32->evaluate(1e-5 * q, &g2);
  EXPECT_NEAR(std::log10(g1.norm() / g2.norm()), 2.0, 0.05);
}

TEST(ReducedForces, RefusesARuleForAnotherBasisOrOutOfRange) {
  const ModalModel& model = small_can();
  const ReducedBasis basis = modal_basis(model, 8);
  CubatureRule rule;
  rule.elements = {0, 1};
  rule.weights = {1.0, 2.0};
  rule.num_modes = 10;
  EXPECT_THROW(make_cubature_remainder(model, basis, rule), InputError);
  rule.num_modes = 8;
  rule.elements = {0, model.mesh.num_triangles()};
  EXPECT_THROW(make_cubature_remainder(model, basis, rule), InputError);
  rule.elements = {0, 1};
  rule.weights = {1.0, -1.0};
  EXPECT_THROW(make_cubature_remainder(model, basis, rule), InputError);
  EXPECT_THROW(modal_basis(model, 13), InputError);
}

}  // namespace
}  // namespace shellsound

namespace shellsound {
namespace {

// The modal derivatives' right-hand sides (synthesis/nonlinear/modal_derivatives.cpp) come from the
// remainder kernel by symmetric differences, T(a, a) = [ρ(εa) + ρ(−εa)]/ε² and polarization; the
// same T(φ_i, φ_j) = (∂K·φ_i)φ_j as the central difference of assembled Hessians, to 1e-8.
// The kernels implement the constant-strain membrane: a model of another membrane is refused
// by name rather than given a remainder of a different energy.
TEST(ReducedForces, RefusesAModelOfAnotherMembrane) {
  ModalModel model = small_can();
  for (const char* membrane : {"curved", "smoothed"}) {
    model.membrane_model = membrane;
    try {
      ShellRemainderKernel kernel(model);
      ADD_FAILURE() << membrane << " was accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(membrane), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("cst"), std::string::npos) << e.what();
    }
  }
}

TEST(ReducedForces, SecondDerivativeOfTheGradientFromTheKernelMatchesTheHessians) {
  const ModalModel& model = small_can();
  const ShellEnergy energy(model.mesh, model.material, BendingModel::midedge);
  const ShellRemainderKernel kernel(model);
  const ReducedBasis basis = modal_basis(model, 0);
  auto rho = [&](const Eigen::VectorXd& u) { return kernel.remainder_in_full_space(u); };
  const double h = model.material.thickness;
  const int nv3 = 3 * model.mesh.num_vertices();
  auto S = [&](const Eigen::VectorXd& a) {
    const double eps = 1e-3 * h / a.head(nv3).cwiseAbs().maxCoeff();
    return Eigen::VectorXd((rho(eps * a) + rho(-eps * a)) / (eps * eps));
  };
  for (auto [i, j] : {std::pair<int, int>{0, 0}, {0, 3}, {2, 5}}) {
    const Eigen::VectorXd& a = basis.U.col(i);
    const Eigen::VectorXd& b = basis.U.col(j);
    const Eigen::VectorXd T = i == j ? S(a) : Eigen::VectorXd((S(a + b) - S(a - b)) / 4);
    const double eps = 1e-3 * h / a.head(nv3).cwiseAbs().maxCoeff();
    const Eigen::VectorXd ref = (energy.hessian(eps * a) - energy.hessian(-eps * a)) / (2 * eps) * b;
    EXPECT_LE((T - ref).norm(), 1e-8 * ref.norm()) << "modes " << i << ", " << j;  // measured ≤ 1.2e-10
    std::printf("modes %d, %d: relative difference %.2e\n", i, j, (T - ref).norm() / ref.norm());
  }
}

}  // namespace
}  // namespace shellsound
