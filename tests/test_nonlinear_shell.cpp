// Reduced nonlinear synthesis with the real shell remainder (synthesis-core issue, "Must hold"):
// the linear limit and its slope, "not excited means not excited", energy over 10⁵ steps with
// exact and cubature forces, and the pitch glide of a hard hit.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdio>

#include "common/log.h"
#include "meshes/generators.h"
#include "modal/shell_modes.h"
#include "synthesis/nonlinear/cubature.h"
#include "synthesis/modal_synthesis.h"
#include "synthesis/nonlinear/nonlinear_synthesis.h"
#include "synthesis/object_dynamics.h"
#include "synthesis/nonlinear/modal_derivatives.h"
#include "synthesis/nonlinear/reduced_forces.h"
#include "tests/small_can_modes.h"
#include "tests/spectral_peak.h"

namespace shellsound {
namespace {

// A small steel can (about 360 triangles, 0.5 mm wall): a curved shell, so bending and stretching
// couple at second order.
struct Fixture {
  ModalModel model;
  ReducedBasis basis;
  std::unique_ptr<ReducedRemainder> exact;
};
const Fixture& fixture() {
  static const Fixture f = [] {
    Fixture f;
    MeshSize size;
    size.triangles = 360;
    const TriMesh mesh = make_can(0.04, 0.08, size);
    Material steel = load_material("steel");
    steel.thickness = 5e-4;
    ShellModesOptions opt;
    opt.solve.num_modes = 8;
    opt.solve.progress = false;
    f.model = compute_shell_modes(mesh, steel, false, opt);
    f.basis = modal_basis(f.model, 0);
    f.exact = make_exact_remainder(f.model, f.basis);
    return f;
  }();
  return f;
}

RemainderFunction as_function(const ReducedRemainder& r) {
  return [&r](const Eigen::VectorXd& q, Eigen::VectorXd* f) { return r.evaluate(q, f); };
}
RemainderFunction no_remainder() {
  return [](const Eigen::VectorXd&, Eigen::VectorXd* f) {
    if (f) f->setZero();
    return 0.0;
  };
}

ModalOscillators oscillators(const ModalModel& m, bool damped) {
  ModalOscillators o;
  o.lambda = m.eigenvalues;
  o.damping = damped ? modal_damping(m, nullptr, false) : Eigen::VectorXd::Zero(m.num_modes());
  o.sample_rate = 44100;
  return o;
}

using testing_helpers::linear_peak_deflection;

ModalImpulse strike(const ModalModel& m, double deflection, int vertex = -1) {
  return testing_helpers::wall_strike(m, deflection, vertex);
}

double rel_l2(const std::vector<double>& a, const std::vector<double>& b) {
  double d = 0, n = 0;
  for (size_t i = 0; i < a.size(); ++i) d += (a[i] - b[i]) * (a[i] - b[i]), n += b[i] * b[i];
  return std::sqrt(d / n);
}

}  // namespace

// Nonlinear = linear to 1e-6 at a peak deflection of 1e-6 h, and the difference grows in
// proportion to the impulse (the remainder is quadratic in q: relative difference ∝ |J|).
TEST(NonlinearShell, LinearLimitAndItsSlope) {
  const Fixture& f = fixture();
  const double h = f.model.material.thickness;
  const ModalOscillators o = oscillators(f.model, true);
  const Eigen::VectorXcd c = Eigen::VectorXcd::Ones(f.model.num_modes());
  std::vector<double> diffs;
  // Two decades at and below 1e-6 h (above about 1e-5 h higher-order terms take over and the
  // difference grows like |J|²: 8.1e-9, 3.0e-7, 2.7e-5 at 1e-5, 1e-4, 1e-3 h on a 660-triangle
  // version of this can).
  for (double scale : {1e-8, 1e-7, 1e-6}) {
    const std::vector<ModalImpulse> imp = {strike(f.model, scale * h)};
    const auto lin = synthesize_linear(o, imp, c, 2205);
    const auto nl = synthesize_nonlinear(o, imp, c, 2205, as_function(*f.exact)).samples;
    diffs.push_back(rel_l2(nl, lin));
  }
  const double slope = std::log10(diffs[2] / diffs[0]) / 2;
  std::printf("relative L2 nonlinear vs linear: %.3g, %.3g, %.3g at 1e-8, 1e-7, 1e-6 h; slope %.3f\n", diffs[0],
              diffs[1], diffs[2], slope);
  EXPECT_LE(diffs[2], 1e-6);
  EXPECT_NEAR(slope, 1.0, 0.1);
}

// An impact on a nodal line of mode k leaves it silent in linear synthesis, and a hard one
// excites it through the nonlinear coupling.
TEST(NonlinearShell, NotExcitedMeansNotExcited) {
  // A round can's nodal lines through a vertex are its modes' planes of symmetry, so a symmetric
  // strike there cannot excite the mode even nonlinearly (a selection rule, not the test's
  // subject). An elliptic can (x stretched by 1.3) keeps only the planes x = 0 and y = 0; nodal
  // points away from them are ordinary.
  MeshSize size;
  size.triangles = 900;
  TriMesh mesh = make_can(0.04, 0.08, size);
  mesh.vertices.col(0) *= 1.3;
  Material steel = load_material("steel");
  steel.thickness = 5e-4;
  ShellModesOptions mo;
  mo.solve.num_modes = 8;
  mo.solve.progress = false;
  const ModalModel m = compute_shell_modes(mesh, steel, false, mo);
  const ReducedBasis basis = modal_basis(m, 0);
  const auto exact = make_exact_remainder(m, basis);
  // A point on a nodal line of mode k (its normal displacement w_k = φ_k·n changes sign along a
  // wall edge, mid-height, off the symmetry planes), struck along the normal there: the impulse
  // goes to the edge's two vertices with the linear weights (1 − t, t) of the point, so mode k's
  // modal impulse (1 − t) w_k(v1) + t w_k(v2) is zero (to rounding) and linear synthesis never
  // excites it.
  const int k = 2;
  auto normal_at = [&](int v) {
    const Eigen::Vector3d x = m.mesh.vertices.row(v);
    return Eigen::Vector3d(-x.x() / 1.69, -x.y(), 0).normalized();  // inward: -∇(x²/1.3² + y²)
  };
  int v1 = -1, v2 = -1;
  double t = 0, best = 1e9;
  const double max_w = m.shapes[size_t(k)].rowwise().norm().maxCoeff();
  for (int tri = 0; tri < m.mesh.num_triangles(); ++tri)
    for (int e = 0; e < 3; ++e) {
      const int a = m.mesh.triangles(tri, e), b = m.mesh.triangles(tri, (e + 1) % 3);
      const Eigen::Vector3d xa = m.mesh.vertices.row(a), xb = m.mesh.vertices.row(b);
      const Eigen::Vector3d mid = 0.5 * (xa + xb);
      if (std::abs(mid.z() - 0.04) > 0.02 || std::abs(mid.x()) < 0.012 || std::abs(mid.y()) < 0.012) continue;
      const double wa = m.shapes[size_t(k)].row(a).dot(normal_at(a)), wb = m.shapes[size_t(k)].row(b).dot(normal_at(b));
      if (wa * wb >= 0) continue;
      const double score = std::abs(mid.z() - 0.04);
      if (score < best) best = score, v1 = a, v2 = b, t = wa / (wa - wb);
    }
  ASSERT_GE(v1, 0);
  const Eigen::Vector3d n = ((1 - t) * normal_at(v1) + t * normal_at(v2)).normalized();
  auto impact = [&](double deflection) {
    ModalImpulse j = modal_impulse(m, v1, (1 - t) * normal_at(v1), 0.0);
    j.modal += modal_impulse(m, v2, t * normal_at(v2), 0.0).modal;
    j.modal *= deflection / linear_peak_deflection(m, j.modal);
    return j;
  };
  const double w_point = ((1 - t) * m.shapes[size_t(k)].row(v1) + t * m.shapes[size_t(k)].row(v2)).dot(n.transpose());
  std::printf("mode %d: |w_k| / max |φ_k| = %.2e at the struck point (edge %d-%d, t = %.3f)\n", k,
              std::abs(w_point) / max_w, v1, v2, t);
  ASSERT_LE(std::abs(w_point) / max_w, 1e-3);
  const ModalOscillators o = oscillators(m, true);
  const Eigen::VectorXcd c = Eigen::VectorXcd::Ones(m.num_modes());
  const double h = m.material.thickness;
  const std::vector<ModalImpulse> soft = {impact(1e-3 * h)};
  const auto lin = synthesize_nonlinear(o, soft, c, 4410, no_remainder());
  const double lin_ratio = lin.peak_mode_energy[k] / lin.peak_mode_energy.sum();
  const std::vector<ModalImpulse> hard = {impact(2.0 * h)};
  const auto nl = synthesize_nonlinear(o, hard, c, 4410, as_function(*exact));
  const double nl_ratio = nl.peak_mode_energy[k] / nl.peak_mode_energy.sum();
  std::printf("E_k/E: linear %.2e, nonlinear at w/h = 2: %.2e\n", lin_ratio, nl_ratio);
  EXPECT_LE(lin_ratio, 1e-8);
  EXPECT_GE(nl_ratio, 1e-3);
}

// Undamped, peak deflection above h (remainder energy >= 5 % of the total): E = Σ ½ω²|q̂|² + V
// drifts <= 0.5 % over 10⁵ steps, with the exact remainder and with a cubature rule, its rows in
// float64 and in float32 (float arithmetic on AVX-512: its force is not an exact gradient, so the
// drift is checked, not assumed); the float32 signal starts within 1e-4 of the float64 one.
TEST(NonlinearShell, EnergyOverOneHundredThousandStepsExactAndCubature) {
  const Fixture& f = fixture();
  const ModalModel& m = f.model;
  const ModalOscillators o = oscillators(m, false);
  const Eigen::VectorXcd c = Eigen::VectorXcd::Ones(m.num_modes());
  CubatureOptions co;
  co.tolerance = 0.02;
  co.max_points = 300;
  co.progress = false;
  const CubatureRule rule = train_cubature(m, f.basis, co);
  const auto cub = make_cubature_remainder(m, f.basis, rule);
  const auto cub32 = make_cubature_remainder(m, f.basis, rule, CubatureStorage::float32);
  NonlinearSynthesisOptions opt;
  opt.record_energy = true;
  const std::vector<ModalImpulse> imp = {strike(m, 1.5 * m.material.thickness)};
  std::vector<double> signal64;
  for (int which = 0; which < 3; ++which) {
    const ReducedRemainder& rem = which == 0 ? *f.exact : which == 1 ? *cub : *cub32;
    const double t0 = wall_seconds();
    const auto r = synthesize_nonlinear(o, imp, c, 100000, as_function(rem), opt);
    double drift = 0;
    for (double e : r.energy) drift = std::max(drift, std::abs(e / r.energy[1] - 1));
    std::printf("%s (%d points): V/E %.3f, energy drift %.2e over 1e5 steps, %d sub-step(s), %.1f s\n",
                which == 0 ? "exact" : which == 1 ? "cubature" : "cubature, float32 rows",
                which == 0 ? m.mesh.num_triangles() : rule.num_points(), r.max_remainder_energy / r.input_energy, drift,
                r.substeps, wall_seconds() - t0);
    EXPECT_GE(r.max_remainder_energy, 0.05 * r.input_energy);
    EXPECT_LE(drift, 5e-3);
    if (which == 1) signal64 = r.samples;
    if (which == 2) {
      // Over the first 1000 samples (five periods of the fundamental). Later the two drift apart
      // as any perturbation does in this undamped 8-mode system at w/h = 1.5 (measured: 6e-6 at
      // 1000 samples, 2e-4 at 10⁴, O(1) at 3·10⁴), which the energy check above covers.
      double d2 = 0, n2 = 0;
      for (size_t i = 0; i < 1000; ++i)
        d2 += (r.samples[i] - signal64[i]) * (r.samples[i] - signal64[i]), n2 += signal64[i] * signal64[i];
      std::printf("float32 rows vs float64: relative L2 difference over 1000 samples %.2e\n", std::sqrt(d2 / n2));
      EXPECT_LE(std::sqrt(d2 / n2), 1e-4);
    }
  }
}

// Pitch glide: the fundamental of a hard hit (peak deflection h) is higher while the amplitude is
// large; its spectral peak moves >= 0.5 % between 0.05 s and 0.5 s, and by <= 0.01 % in linear
// synthesis.
TEST(NonlinearShell, HardHitGlidesInPitchLinearDoesNot) {
  const Fixture& f = fixture();
  const ModalModel& m = f.model;
  const ModalOscillators o = oscillators(m, true);
  Eigen::VectorXcd c = Eigen::VectorXcd::Zero(m.num_modes());
  c[0] = 1;  // listen to the fundamental's coordinate
  // A hard hit: linear peak deflection h. (At 3h this 8-mode model's motion is no longer a single
  // gliding line: energy moves between modes and the spectral peak jumps between 240 and 283 Hz.)
  const std::vector<ModalImpulse> imp = {strike(m, 1.0 * m.material.thickness)};
  const int n = int(0.6 * 44100);
  const auto nl = synthesize_nonlinear(o, imp, c, n, as_function(*f.exact)).samples;
  const auto lin = synthesize_linear(o, imp, c, n);
  const double f0 = std::sqrt(m.eigenvalues[0]) / (2 * M_PI);
  const int len = 4096;
  using testing_helpers::peak_frequency;
  const double nl_early = peak_frequency(nl, int(0.05 * 44100), len, 44100, 0.8 * f0, 1.3 * f0);
  const double nl_late = peak_frequency(nl, int(0.5 * 44100), len, 44100, 0.8 * f0, 1.3 * f0);
  const double lin_early = peak_frequency(lin, int(0.05 * 44100), len, 44100, 0.8 * f0, 1.3 * f0);
  const double lin_late = peak_frequency(lin, int(0.5 * 44100), len, 44100, 0.8 * f0, 1.3 * f0);
  std::printf("fundamental %.2f Hz: nonlinear %.3f -> %.3f Hz, linear %.4f -> %.4f Hz\n", f0, nl_early, nl_late,
              lin_early, lin_late);
  EXPECT_GE(std::abs(nl_early / nl_late - 1), 5e-3);
  EXPECT_LE(std::abs(lin_early / lin_late - 1), 1e-4);
}

// The locking the backbone study shows, end to end: the same hard hit (w/h = 1) through a cubature
// trained on modes alone glides far above the linear pitch; through a cubature trained on modes +
// modal derivatives (held quasi-statically), the pitch stays within 1 % of linear, as the
// full-order model's does (measured for this strike, the same initial velocity in the full space,
// damped, 44.1 kHz steps: 221.330 Hz, −0.006 %). The strike excites all 8 modes, so the
// derivatives are those of all 8: with those of the first 4 only, the products of modes 4–7 stay
// locked and the fundamental rises +1.72 % with the exact remainder (+2.03 % through the cubature;
// the derivative coordinates lagged one step hid this, at +0.2 %, by dissipating energy);
// with all 8, +0.009 % exact, +0.046 % through the cubature.
TEST(NonlinearShell, ModalDerivativesRemoveTheLockingEndToEnd) {
  const Fixture& f = fixture();
  const ModalModel& m = f.model;
  const double f0 = std::sqrt(m.eigenvalues[0]) / (2 * M_PI);
  CubatureOptions co;
  co.tolerance = 0.05;
  co.max_points = 300;
  co.progress = false;
  double pitch[2];
  for (int derivatives : {0, 8}) {
    const ReducedBasis basis = cubature_basis(m, 0, derivatives);
    CubatureRule rule = train_cubature(m, basis, co);
    rule.derivative_source_modes = derivatives;
    SceneImpact imp;
    imp.time = 0;
    imp.impulse = Eigen::Vector3d::Zero();
    ObjectDynamicsOptions opt;
    opt.transfer = TransferModel::monopole;
    opt.cubature = &rule;
    ObjectDynamics d = build_object_dynamics(m, nullptr, Eigen::Vector3d(0.5, 0, 0.04), 44100, {}, opt);
    d.impulses = {strike(m, 1.0 * m.material.thickness)};
    d.impulses[0].modal.conservativeResize(d.oscillators.lambda.size());
    d.impulses[0].modal.tail(d.oscillators.lambda.size() - m.num_modes()).setZero();
    d.transfer.setZero();
    d.transfer[0] = 1;
    const auto y = render_object(d, int(0.2 * 44100));
    pitch[derivatives ? 1 : 0] = testing_helpers::peak_frequency(y, int(0.05 * 44100), 4096, 44100, 0.8 * f0, 1.3 * f0);
  }
  std::printf("w/h = 1, fundamental %.2f Hz: modes alone %.2f Hz, with derivatives %.2f Hz\n", f0, pitch[0], pitch[1]);
  EXPECT_GE(pitch[0] / f0 - 1, 0.05);
  EXPECT_LE(std::abs(pitch[1] / f0 - 1), 0.01);
}

}  // namespace shellsound
