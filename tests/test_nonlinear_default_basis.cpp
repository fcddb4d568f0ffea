// The planner's default reduced nonlinear basis (PlannerSettings: the first nonlinear_modes modes
// plus the modal derivatives of the first derivative_sources, cubature tolerance, point budget and
// poses) on a hard hit that excites many modes: its fundamental must sound where the full-order
// model's does.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "common/error.h"
#include "common/log.h"
#include "synthesis/nonlinear/cubature.h"
#include "synthesis/nonlinear/modal_derivatives.h"
#include "synthesis/object_dynamics.h"
#include "synthesis/planner.h"
#include "synthesis/nonlinear/reduced_forces.h"
#include "tests/small_can_modes.h"
#include "tests/spectral_peak.h"

namespace shellsound {
namespace {

using testing_helpers::linear_peak_deflection;

ModalImpulse strike(const ModalModel& m, double deflection, int vertex = -1) {
  return testing_helpers::wall_strike(m, deflection, vertex);
}

constexpr int kRate = 44100;
constexpr int kWindowStart = int(0.05 * kRate), kWindow = 4096;  // the peak over 0.05–0.14 s

// The fundamental of the strike through the planner's basis and cubature (as scene_pipeline
// trains it: cubature_basis(model, r, derivative_sources), then the scene's render path), heard
// on the fundamental's coordinate alone.
double reduced_fundamental(const ModalModel& m, const ModalImpulse& hit, const PlannerSettings& s, bool exact_remainder) {
  const double t0 = wall_seconds();
  const int r = std::min(s.nonlinear_modes, m.num_modes());
  CubatureOptions co;
  co.tolerance = s.cubature_tolerance;
  co.max_points = s.cubature_max_points;
  co.poses = s.cubature_poses;
  co.progress = false;
  const ReducedBasis basis = cubature_basis(m, r, s.derivative_sources);
  CubatureRule rule = train_cubature(m, basis, co);
  rule.derivative_source_modes = s.derivative_sources;
  ObjectDynamicsOptions opt;
  opt.transfer = TransferModel::monopole;
  opt.cubature = &rule;
  ObjectDynamics d = build_object_dynamics(m, nullptr, Eigen::Vector3d(0.5, 0, 0.04), kRate, {}, opt);
  if (exact_remainder) {  // the same basis, the remainder without the cubature's error
    std::shared_ptr<const ReducedRemainder> exact = make_exact_remainder(m, basis);
    d.remainder = [exact](const Eigen::VectorXd& q, Eigen::VectorXd* f) { return exact->evaluate(q, f); };
  }
  const int n = int(d.oscillators.lambda.size());
  d.impulses = {hit};
  d.impulses[0].modal.conservativeResize(n);
  d.impulses[0].modal.tail(n - m.num_modes()).setZero();
  d.transfer.setZero();
  d.transfer[0] = 1;
  const auto y = render_object(d, kWindowStart + kWindow);
  const double f0 = std::sqrt(m.eigenvalues[0]) / (2 * M_PI);
  std::printf("derivatives of %d: basis %d, %d cubature points (training error %.3g), %s remainder, %.1f s\n",
              s.derivative_sources, n, int(rule.elements.size()), rule.training_error, exact_remainder ? "exact" : "cubature",
              wall_seconds() - t0);
  return testing_helpers::peak_frequency(y, kWindowStart, kWindow, kRate, 0.8 * f0, 1.3 * f0);
}

}  // namespace

// The planner's default basis on a hard hit (w/h = 1) of the 408-triangle can's wall, which excites
// most of its 24 modes: the fundamental (peak over 0.05–0.14 s, damped, 44.1 kHz) within 0.5 % of
// the full-order model's. The full order (synthesis/nonlinear/full_order_shell.h, the same initial velocity
// b.U·J in the full space, Rayleigh damping, 44.1 kHz steps) measured 221.330 Hz, −0.006 % of the
// linear 221.344 Hz (2026-12-15, 468 s at load 5: too slow to rerun here). Measured on the reduced
// side, exact remainder / cubature (planner settings, seed 1): derivatives of 4 +2.38 % / +2.45 %,
// of 8 +0.70 % / +1.02 %, of 10 +0.10 % / +0.14 % (+0.106 % / +0.188 % since the relaxed sweeps and
// the relative float32 rows), of 12 +0.034 % / +0.27 %. Seeds 2–3 move the
// cubature's value of 10 to +0.43 % and +0.31 % (the cubature at tolerance 0.1 adds ±0.4 %).
// The old default (4) must fail the same check, so the test tells the two apart.
TEST(NonlinearDefaultBasis, HardHitFundamentalWithinHalfAPercentOfTheFullOrder) {
  const ModalModel m = testing_helpers::small_can_modes(360, 24);
  ASSERT_EQ(m.num_modes(), 24);
  const double f_linear = std::sqrt(m.eigenvalues[0]) / (2 * M_PI);
  const double f_full = f_linear * (1 - 0.006e-2);
  const ModalImpulse hit = strike(m, 1.0 * m.material.thickness);
  const PlannerSettings defaults;
  ASSERT_LE(m.num_modes(), defaults.nonlinear_modes);  // every mode is in the nonlinear basis
  const double exact = reduced_fundamental(m, hit, defaults, true), cubature = reduced_fundamental(m, hit, defaults, false);
  PlannerSettings old = defaults;
  old.derivative_sources = 4;
  const double old_exact = reduced_fundamental(m, hit, old, true);
  std::printf("%d triangles, linear %.3f Hz, full order %.3f Hz: derivatives of %d %.3f Hz (%+.3f %%) exact, %.3f Hz "
              "(%+.3f %%) cubature; of 4 %.3f Hz (%+.3f %%) exact\n",
              m.mesh.num_triangles(), f_linear, f_full, defaults.derivative_sources, exact, 100 * (exact / f_full - 1),
              cubature, 100 * (cubature / f_full - 1), old_exact, 100 * (old_exact / f_full - 1));
  EXPECT_LE(std::abs(exact / f_full - 1), 5e-3);
  EXPECT_LE(std::abs(cubature / f_full - 1), 5e-3);
  EXPECT_GE(old_exact / f_full - 1, 1e-2);  // the old default: the locking the derivatives of 4 leave
}

// Hard case: a strike at w/h = 4 through 24 modes + the derivatives of the first 16 (basis 160,
// exact remainder): the quasi-static sweeps' plain fixed point stops contracting there, and the
// energy guard stopped the render at every sub-step count (16 tried). The relaxed, residual-driven
// sweeps finish at one sub-step (measured 0.32 extra sweeps per step, about 7 s).
TEST(NonlinearDefaultBasis, HardHitThroughManyDerivativesStaysStable) {
  const ModalModel m = testing_helpers::small_can_modes(360, 24);
  const ReducedBasis basis = cubature_basis(m, 24, 16);
  CubatureRule all;  // every element at weight 1: the exact remainder through the cubature path
  for (int e = 0; e < m.mesh.num_triangles(); ++e) all.elements.push_back(e), all.weights.push_back(1.0);
  all.num_modes = basis.dimension();
  all.mode_index = basis.mode_index;
  all.derivative_source_modes = 16;
  ObjectDynamicsOptions opt;
  opt.transfer = TransferModel::monopole;
  opt.cubature = &all;
  opt.cubature_storage = CubatureStorage::float64;
  auto render = [&](bool relax, int max_substeps, RenderStats* st) {
    opt.nonlinear_options.relax_quasi_static = relax;
    opt.nonlinear_options.max_substeps = max_substeps;
    ObjectDynamics d = build_object_dynamics(m, nullptr, Eigen::Vector3d(0.5, 0, 0.04), kRate, {}, opt);
    const int n = int(d.oscillators.lambda.size());
    ModalImpulse hit = strike(m, 4.0 * m.material.thickness);
    hit.modal.conservativeResize(n);
    hit.modal.tail(n - m.num_modes()).setZero();
    d.impulses = {hit};
    return render_object(d, kRate / 5, st);
  };
  RenderStats st;
  const std::vector<double> y = render(true, 16, &st);
  std::printf("derivatives of 16, w/h = 4: %d sub-step(s), %.3f extra sweeps per step, max energy / input %.4f\n",
              st.substeps, st.extra_sweeps_per_step, st.max_energy / st.input_energy);
  EXPECT_EQ(st.substeps, 1);
  EXPECT_EQ(st.derivative_coordinates, basis.dimension() - 24);
  EXPECT_LE(st.max_energy, 1.02 * st.input_energy);
  double peak = 0;
  for (double v : y) peak = std::max(peak, std::abs(v));
  EXPECT_GT(peak, 0.0);
  // The plain sweep, one sub-step: the guard stops it.
  EXPECT_THROW(render(false, 1, nullptr), NumericalError);
}

}  // namespace shellsound
