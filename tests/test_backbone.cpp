// Issue 4, "Backbone": the frequency of a plate's fundamental against amplitude, from the reduced
// nonlinear model (modes + modal derivatives, exact remainder), within 10 % of the full-order
// reference's shift at peak deflection w/h = 1 (validation/nonlinear_backbone.h). The criterion
// can fail: the same reduced model with its derivative coordinates lagged one step (the scheme
// before the fix) and the modes alone (locked) both miss it. And the cause of the lagged scheme's
// miss: it dissipates energy.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "common/log.h"
#include "meshes/generators.h"
#include "modal/shell_modes.h"
#include "synthesis/nonlinear/modal_derivatives.h"
#include "synthesis/nonlinear/nonlinear_synthesis.h"
#include "synthesis/nonlinear/reduced_forces.h"
#include "validation/nonlinear_backbone.h"

namespace shellsound {
namespace {

// A free steel plate 0.1 × 0.08 m, 1 mm, about 150 triangles (fundamental 400 Hz).
ModalModel small_plate() {
  MeshSize size;
  size.triangles = 140;
  Material steel = load_material("steel");
  steel.thickness = 1e-3;
  ShellModesOptions mo;
  mo.solve.num_modes = 8;
  mo.solve.progress = false;
  return compute_shell_modes(make_plate(0.1, 0.08, size), steel, false, mo);
}

}  // namespace

// Measured (148 triangles, 2026-12-15): full order +5.736 %, reduced 8 modes + derivatives of 4
// +5.775 % (0.7 % of the shift apart); lagged one step +3.40 %, modes alone +47.8 %. About 5 s,
// most of it the full order (3.3 s).
TEST(Backbone, PlateShiftWithinTenPercentOfTheFullOrderAtDeflectionH) {
  const ModalModel model = small_plate();
  BackboneOptions o;
  o.deflections_over_h = {1.0};
  o.periods = 2;
  o.full_steps_per_period = 80;
  o.derivative_source_modes = 4;
  const BackbonePoint p = backbone_study(model, o).front();
  std::printf("w/h 1: full order %+.3f %% (%.1f s), reduced 8 modes + derivatives of 4 %+.3f %%\n", 100 * p.full_shift,
              p.full_seconds, 100 * p.reduced_shift);
  EXPECT_GT(p.full_shift, 0.03);  // a shift worth comparing (the can's, 5e-5, is not)
  EXPECT_LE(std::abs(p.reduced_shift - p.full_shift), 0.1 * std::abs(p.full_shift));

  // The criterion discriminates: lagged derivative coordinates, and the modes alone, miss it.
  BackboneOptions lagged = o;
  lagged.full_steps_per_period = 0;
  lagged.quasi_static_sweeps = 0;
  const double lag = backbone_study(model, lagged).front().reduced_shift;
  BackboneOptions modes = lagged;
  modes.derivative_source_modes = 0;
  const double locked = backbone_study(model, modes).front().reduced_shift;
  std::printf("lagged one step %+.3f %%, modes alone %+.3f %%\n", 100 * lag, 100 * locked);
  EXPECT_GT(std::abs(lag - p.full_shift), 0.1 * std::abs(p.full_shift));
  EXPECT_GT(std::abs(locked - p.full_shift), 0.1 * std::abs(p.full_shift));
}

// The cause of the old half-size shift: derivative coordinates lagged one step dissipate energy
// (undamped plate at w/h = 1, 4.5 periods, measured: 31 % of the energy left); solved at every
// step they keep it (−4e-4).
TEST(Backbone, QuasiStaticDerivativeCoordinatesKeepTheEnergy) {
  const ModalModel model = small_plate();
  ModalDerivativeOptions mdo;
  mdo.source_modes = 4;
  const ReducedBasis basis = augment_with_modal_derivatives(model, modal_basis(model, 0), mdo);
  const auto exact = make_exact_remainder(model, basis);
  const int r = basis.dimension();
  ModalOscillators osc;
  osc.lambda = basis.eigenvalues;
  osc.damping = Eigen::VectorXd::Zero(r);
  osc.sample_rate = 44100;
  const double w0 = std::sqrt(model.eigenvalues[0]);
  ModalImpulse imp;
  imp.modal = Eigen::VectorXd::Zero(r);
  imp.modal[0] = model.material.thickness / model.shapes[0].rowwise().norm().maxCoeff() * w0;  // w/h = 1
  Eigen::VectorXcd c = Eigen::VectorXcd::Zero(r);
  c[0] = 1;
  double kept[2];
  for (int sweeps : {0, 1}) {
    NonlinearSynthesisOptions nso;
    nso.record_energy = true;
    nso.quasi_static_sweeps = sweeps;
    for (int j : basis.mode_index) nso.quasi_static.push_back(j < 0);
    const auto res = synthesize_nonlinear(osc, {imp}, c, int(4.5 * 44100 * 2 * M_PI / w0),
                                          [&](const Eigen::VectorXd& q, Eigen::VectorXd* f) { return exact->evaluate(q, f); },
                                          nso);
    // From rest, the impulse's energy is ½J² (q_0 alone moves at t = 0), as the full order's ½ v0ᵀ M v0.
    EXPECT_NEAR(res.input_energy, 0.5 * imp.modal[0] * imp.modal[0], 1e-9 * res.input_energy);
    kept[sweeps] = res.energy.back() / res.input_energy;
  }
  std::printf("energy kept over 4.5 periods: lagged %.4f, solved at every step %.6f\n", kept[0], kept[1]);
  EXPECT_LE(std::abs(kept[1] - 1), 2e-3);
  EXPECT_LE(kept[0], 0.5);
}

}  // namespace shellsound
