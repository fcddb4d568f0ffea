// The planner's decisions (synthesis/planner_decisions.h) on hand-made facts, without meshing or
// solving: each threshold just below and just above, the requests that override "auto", and the
// plan's lines as `shellsound plan` prints them (docs/scene-format.md, "What the planner decides").
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "modal/material.h"
#include "synthesis/cost_models.h"
#include "synthesis/object_strikes.h"
#include "synthesis/planner_decisions.h"

using namespace shellsound;

namespace {

// A thin shell struck once: its modes and impacts not known yet.
ObjectFacts shell_facts(bool closed = false) {
  ObjectFacts f;
  f.name = "can";
  f.shell = true;
  f.closed = closed;
  f.triangles = 20000;
  f.sample_rate = 44100;
  return f;
}

// `n` modes at 100, 200, ... Hz.
std::vector<double> ladder(int n) {
  std::vector<double> hz;
  for (int i = 1; i <= n; ++i) hz.push_back(100.0 * i);
  return hz;
}

// The same facts once the modes and impacts are known, with these impulse energies (one per mode).
ObjectFacts known(ObjectFacts f, const std::vector<double>& energies, double peak_over_thickness = 0) {
  f.modes_known = true;
  f.frequencies_hz = ladder(int(energies.size()));
  f.impacts_known = true;
  f.mode_energies = energies;
  f.peak_deflection_over_thickness = peak_over_thickness;
  return f;
}

}  // namespace

TEST(PlannerDecisions, ModesStopAtTheBandsTopOrNyquistAndAtTheCap) {
  const PlannerSettings s;  // mode_cap 120
  ObjectFacts f = shell_facts();
  f.band_hi_hz = 8000;
  EXPECT_EQ(select_modes(f, s).band_top_hz, 8000);
  EXPECT_EQ(select_modes(f, s).mode_cap, 120);
  f.band_hi_hz = 30000;  // above Nyquist
  EXPECT_EQ(select_modes(f, s).band_top_hz, 22050);
  f.band_hi_hz = 0;  // no band
  EXPECT_EQ(select_modes(f, s).band_top_hz, 22050);
  f.band_lo_hz = 50;
  EXPECT_EQ(select_modes(f, s).band_lo_hz, 50);
  f.max_modes = 40;  // effects.max_modes replaces the planner's cap
  EXPECT_EQ(select_modes(f, s).mode_cap, 40);
  EXPECT_EQ(expected_modes(f, s), 40);
  f.modes_known = true, f.frequencies_hz = ladder(17);
  EXPECT_EQ(expected_modes(f, s), 17);
}

TEST(PlannerDecisions, ModesPlanLineSaysTheBandAndTheCap) {
  const PlannerSettings s;
  ObjectFacts f = shell_facts();
  f.band_hi_hz = 8000;
  const PlanStep a = plan_modes(f, s);
  EXPECT_EQ(a.stage, "modes");
  EXPECT_EQ(a.action, "compute");
  EXPECT_EQ(a.detail, "modes below 8000 Hz, at most 120 (thin shell, mid-edge bending)");
  EXPECT_EQ(a.reason, "the object's band tops at 8000 Hz; the planner's mode cap 120");
  EXPECT_DOUBLE_EQ(a.estimated_seconds, estimate_modes_seconds(20000, 120, false));
  f.band_hi_hz = 0, f.max_modes = 240, f.shell = false;
  const PlanStep b = plan_modes(f, s);
  EXPECT_EQ(b.detail, "modes below 22050 Hz, at most 240 (solid, P2 tetrahedra)");
  EXPECT_EQ(b.reason, "no band given: up to Nyquist; effects.max_modes");
  EXPECT_DOUBLE_EQ(b.estimated_seconds, estimate_modes_seconds(20000, 240, true));
  EXPECT_GT(b.estimated_seconds, a.estimated_seconds);  // solids cost more
}

TEST(PlannerDecisions, TheCapWarnsOnlyWhenItEndsTheModes) {
  const PlannerSettings s;
  ObjectFacts f = shell_facts();
  f.band_hi_hz = 8000, f.max_modes = 12;
  f.modes_known = true;
  f.frequencies_hz = ladder(11);  // the band ended them
  EXPECT_EQ(mode_cap_warning(f, s), "");
  f.frequencies_hz = ladder(12);  // the cap did
  EXPECT_EQ(mode_cap_warning(f, s),
            "can: the mode cap (12) ends the modes at 1200 Hz, below the band's top 8000 Hz (raise effects.max_modes for more)");
}

TEST(PlannerDecisions, MapsOnlyForModesWithinTheExcitationCutAndInTheBand) {
  PlannerSettings s;
  s.excitation_db = -60;  // energies down to 1e-6 of the strongest
  ObjectFacts f = known(shell_facts(), {1.0, 1.01e-6, 0.99e-6, 0.5, 0.0});
  EXPECT_EQ(excited_modes(f, s), (std::vector<int>{0, 1, 3}));
  s.excitation_db = -20;  // down to 1e-2: mode 1 drops out
  EXPECT_EQ(excited_modes(f, s), (std::vector<int>{0, 3}));
  f.band_lo_hz = 150;  // mode 0 (100 Hz) is below the band: not heard, no map
  EXPECT_EQ(excited_modes(f, s), (std::vector<int>{3}));
  f.impacts_known = false;  // nothing is excited before the impacts are known
  EXPECT_TRUE(excited_modes(f, s).empty());
  EXPECT_TRUE(excited_modes(known(shell_facts(), {0.0, 0.0}), s).empty());  // nothing struck
}

TEST(PlannerDecisions, AutoTurnsNonlinearOnAtTheThresholdOfTheModalPeak) {
  PlannerSettings s;
  s.nonlinear_threshold = 0.3;
  const double t = s.nonlinear_threshold;
  const NonlinearDecision below = decide_nonlinear(known(shell_facts(), {1.0}, std::nextafter(t, 0.0)), s);
  const NonlinearDecision at = decide_nonlinear(known(shell_facts(), {1.0}, t), s);
  const NonlinearDecision above = decide_nonlinear(known(shell_facts(), {1.0}, 0.31), s);
  EXPECT_FALSE(below.on);
  EXPECT_TRUE(at.on);
  EXPECT_TRUE(above.on);
  EXPECT_EQ(below.reason, "peak deflection 0.3 h (linear modal response at the struck vertex) < 0.3 h");
  EXPECT_EQ(above.reason, "peak deflection 0.31 h (linear modal response at the struck vertex) >= 0.3 h");
  EXPECT_EQ(above.peak_deflection_over_thickness, 0.31);
  s.nonlinear_threshold = 0.5;  // the setting, not a constant, decides
  EXPECT_FALSE(decide_nonlinear(known(shell_facts(), {1.0}, 0.31), s).on);
}

TEST(PlannerDecisions, BeforeTheModesTheInfinitePlateEstimateDecides) {
  const PlannerSettings s;
  ObjectFacts f = shell_facts();
  ASSERT_TRUE(reads_infinite_plate_estimate(f));
  f.peak_deflection_over_thickness = 0.297;
  NonlinearDecision d = decide_nonlinear(f, s);
  EXPECT_FALSE(d.on);
  EXPECT_EQ(d.reason, "estimated peak deflection 0.297 h (infinite-plate estimate) < 0.3 h");
  f.peak_deflection_over_thickness = std::nextafter(s.nonlinear_threshold, 0.0);  // just below
  EXPECT_FALSE(decide_nonlinear(f, s).on);
  f.peak_deflection_over_thickness = s.nonlinear_threshold;  // at
  EXPECT_TRUE(decide_nonlinear(f, s).on);
  f.peak_deflection_over_thickness = 2.06;
  f.dropped = true;
  d = decide_nonlinear(f, s);
  EXPECT_TRUE(d.on);
  EXPECT_EQ(d.reason, "estimated peak deflection 2.06 h (infinite-plate estimate; the drop's impacts are not known yet) >= 0.3 h");
  // Solids are linear whatever the estimate, and the estimate is not read for them.
  f.shell = false;
  EXPECT_FALSE(reads_infinite_plate_estimate(f));
  d = decide_nonlinear(f, s);
  EXPECT_FALSE(d.on);
  EXPECT_EQ(d.reason, "solids are synthesized linearly");
  // Once the impacts are known, the modal response replaces the estimate.
  f.shell = true;
  EXPECT_FALSE(reads_infinite_plate_estimate(known(f, {1.0}, 0)));
}

TEST(PlannerDecisions, TheInfinitePlateDeflectsByImpulseOverEightRootDRhoH) {
  Material steel;
  steel.youngs_modulus = 200e9, steel.poisson_ratio = 0.3, steel.density = 7850, steel.thickness = 1e-3;
  // D = E h³ / (12 (1 − ν²)) = 18.315 N·m, 8 √(D ρh) = 95.93 kg/s.
  EXPECT_NEAR(infinite_plate_deflection(steel, 0.02878), 3.0e-4, 3.0e-4 * 1e-3);
  steel.thickness = 2e-3;  // 8 √(D ρh) grows as h²
  EXPECT_NEAR(infinite_plate_deflection(steel, 0.02878), 0.75e-4, 0.75e-4 * 1e-3);
}

TEST(PlannerDecisions, OnAndOffOverrideTheEstimateAndCompareLinearOverridesAll) {
  const PlannerSettings s;
  ObjectFacts f = known(shell_facts(), {1.0}, 5.0);  // far above the threshold
  f.nonlinear = "off";
  NonlinearDecision d = decide_nonlinear(f, s);
  EXPECT_FALSE(d.on);
  EXPECT_EQ(d.reason, "effects.nonlinear is \"off\"");
  EXPECT_EQ(d.peak_deflection_over_thickness, 5.0);  // still reported
  f.peak_deflection_over_thickness = 0.01, f.nonlinear = "on";
  EXPECT_TRUE(decide_nonlinear(f, s).on);
  f.force_linear = true;
  EXPECT_FALSE(decide_nonlinear(f, s).on);
  f.nonlinear = "auto", f.peak_deflection_over_thickness = 5.0;
  EXPECT_FALSE(decide_nonlinear(f, s).on);
  EXPECT_EQ(plan_nonlinear(f, decide_nonlinear(f, s), s).step.reason, "--compare variant: linear");
  // Before the modes, only "auto" decides: "on" is on in the plan, "off" leaves it off.
  ObjectFacts g = shell_facts();
  g.nonlinear = "on";
  EXPECT_FALSE(reads_infinite_plate_estimate(g));
  d = decide_nonlinear(g, s);
  EXPECT_FALSE(d.on);
  EXPECT_EQ(d.reason, "");
  const NonlinearPlan p = plan_nonlinear(g, d, s);
  EXPECT_TRUE(p.on);
  EXPECT_EQ(p.step.reason, "effects.nonlinear is \"on\"");
  g.nonlinear = "off";
  EXPECT_FALSE(plan_nonlinear(g, decide_nonlinear(g, s), s).on);
}

TEST(PlannerDecisions, ArtifactsAndSolidsDecideWithoutTheEstimate) {
  const PlannerSettings s;
  ObjectFacts v1 = known(shell_facts(), {1.0}, 5.0);
  v1.from_artifacts = true, v1.nonlinear = "on", v1.artifacts_nonlinear = true;
  v1.artifacts_cubature = "can.cubature.h5";
  EXPECT_FALSE(decide_nonlinear(v1, s).on);  // no cubature loaded
  v1.has_cubature = true;
  const NonlinearDecision d = decide_nonlinear(v1, s);
  EXPECT_TRUE(d.on);
  EXPECT_EQ(d.reason, "as the scene says");
  const NonlinearPlan p = plan_nonlinear(v1, d, s);
  EXPECT_EQ(p.step.stage, "nonlinear");
  EXPECT_EQ(p.step.action, "use");
  EXPECT_EQ(p.step.detail, "can.cubature.h5");
  v1.nonlinear = "off", v1.artifacts_nonlinear = false;
  EXPECT_FALSE(decide_nonlinear(v1, s).on);
  ObjectFacts solid = known(shell_facts(true), {1.0}, 5.0);
  solid.shell = false;
  EXPECT_FALSE(decide_nonlinear(solid, s).on);
  EXPECT_EQ(decide_nonlinear(solid, s).reason, "solids are synthesized linearly");
}

TEST(PlannerDecisions, TheCubatureCouplesTheFirstModesPlusTheDerivatives) {
  PlannerSettings s;  // 24 modes, derivatives of the first 10: 55 vectors
  ObjectFacts f = shell_facts();
  f.peak_deflection_over_thickness = 2.06;
  NonlinearPlan p = plan_nonlinear(f, decide_nonlinear(f, s), s);
  EXPECT_TRUE(p.on);
  EXPECT_EQ(p.modes, 24);
  EXPECT_EQ(p.derivative_vectors, 55);
  EXPECT_EQ(p.step.stage, "cubature");
  EXPECT_EQ(p.step.action, "compute");
  EXPECT_EQ(p.step.detail, "24 modes + 55 modal derivatives, at most 300 points");
  EXPECT_EQ(p.step.reason, "estimated peak deflection 2.06 h (infinite-plate estimate) >= 0.3 h "
                           "(decided again once the modes and impacts are known)");
  EXPECT_DOUBLE_EQ(p.step.estimated_seconds, estimate_cubature_seconds(20000, 79, 55, 300));
  // Fewer modes than the basis asks for: all of them.
  f = known(f, std::vector<double>(12, 1.0), 2.06);
  p = plan_nonlinear(f, decide_nonlinear(f, s), s);
  EXPECT_EQ(p.modes, 12);
  EXPECT_EQ(coupled_modes(f, s), 12);
  EXPECT_EQ(p.step.detail, "12 modes + 55 modal derivatives, at most 300 points");
  // Linear: no cubature, nothing to compute.
  f.peak_deflection_over_thickness = 0.1;
  p = plan_nonlinear(f, decide_nonlinear(f, s), s);
  EXPECT_FALSE(p.on);
  EXPECT_EQ(p.step.action, "skip");
  EXPECT_EQ(p.step.detail, "linear modal synthesis");
  EXPECT_EQ(p.step.estimated_seconds, 0);
}

TEST(PlannerDecisions, AutoTransferMapsClosedObjectsWithinTheBudgetOnly) {
  PlannerSettings s;
  s.transfer_budget_s = 900;  // closed objects' maps: 30 s per mode
  ObjectFacts f = shell_facts(true);
  f.modes_known = true;
  f.frequencies_hz = ladder(30);  // 900 s: not over the budget
  TransferDecision d = decide_transfer(f, s);
  EXPECT_EQ(d.model, "ffat");
  EXPECT_EQ(d.reason, "auto: a closed object, maps estimated at 900 s");
  f.frequencies_hz = ladder(31);  // 930 s
  d = decide_transfer(f, s);
  EXPECT_EQ(d.model, "monopole");
  EXPECT_EQ(d.reason, "auto: maps estimated at 930 s, over the 900 s budget (the monopole model's level is one arbitrary constant)");
  // Only the excited modes count once the impacts are known: 3 of the 31.
  std::vector<double> energies(31, 0.0);
  energies[0] = 1, energies[4] = 0.5, energies[9] = 0.1;
  EXPECT_EQ(decide_transfer(known(f, energies), s).reason, "auto: a closed object, maps estimated at 90 s");
  // Before the modes, the cap counts.
  ObjectFacts g = shell_facts(true);
  g.max_modes = 31;
  EXPECT_EQ(decide_transfer(g, s).model, "monopole");
  g.max_modes = 12;
  EXPECT_EQ(decide_transfer(g, s).reason, "auto: a closed object, maps estimated at 360 s");
}

TEST(PlannerDecisions, AutoTransferUsesTheMonopoleForOpenShellsAndRequestsOverrideAuto) {
  const PlannerSettings s;
  ObjectFacts f = shell_facts(false);
  f.max_modes = 1;  // even one map
  TransferDecision d = decide_transfer(f, s);
  EXPECT_EQ(d.model, "monopole");
  EXPECT_EQ(d.reason.rfind("auto: an open shell's FFAT maps (a two-sided screen, validated on the oscillating disk)", 0), 0u);
  f.transfer = "ffat";
  d = decide_transfer(f, s);
  EXPECT_EQ(d.model, "ffat");
  EXPECT_EQ(d.reason, "effects.transfer is \"ffat\"");
  f.transfer = "volume_monopole";
  EXPECT_EQ(decide_transfer(f, s).model, "volume_monopole");
  f.force_monopole = true;  // --compare
  d = decide_transfer(f, s);
  EXPECT_EQ(d.model, "monopole");
  EXPECT_EQ(d.reason, "--compare variant: monopole");
  // v1 objects: the model they name, or FFAT when they name maps.
  ObjectFacts v1 = shell_facts(true);
  v1.from_artifacts = true, v1.artifacts_ffat = "can.ffat.h5";
  d = decide_transfer(v1, s);
  EXPECT_EQ(d.model, "ffat");
  EXPECT_EQ(d.reason, "the scene names the transfer model and its maps");
  EXPECT_EQ(plan_transfer(v1, d, s).detail, "can.ffat.h5");
  v1.artifacts_ffat = "";
  EXPECT_EQ(decide_transfer(v1, s).model, "monopole");
  v1.artifacts_transfer = "volume_monopole";
  EXPECT_EQ(decide_transfer(v1, s).model, "volume_monopole");
}

TEST(PlannerDecisions, TransferPlanLineCountsTheMaps) {
  const PlannerSettings s;
  ObjectFacts f = shell_facts(true);
  f.transfer = "ffat", f.max_modes = 12;
  PlanStep step = plan_transfer(f, decide_transfer(f, s), s);
  EXPECT_EQ(step.action, "compute");
  EXPECT_EQ(step.detail, "FFAT maps (preset draft) for 12 modes at most (the modes excited within 60 dB of the strongest: "
                         "decided once the modes exist)");
  EXPECT_DOUBLE_EQ(step.estimated_seconds, 12 * estimate_map_seconds(true));
  std::vector<double> energies(12, 0.0);
  energies[0] = 1, energies[1] = 1e-3;
  f = known(f, energies);
  step = plan_transfer(f, decide_transfer(f, s), s);
  EXPECT_EQ(step.detail, "FFAT maps (preset draft) for 2 modes");
  EXPECT_DOUBLE_EQ(step.estimated_seconds, 2 * estimate_map_seconds(true));
  f.transfer = "monopole";
  step = plan_transfer(f, decide_transfer(f, s), s);
  EXPECT_EQ(step.action, "skip");
  EXPECT_EQ(step.detail, "monopole model");
  EXPECT_EQ(step.estimated_seconds, 0);
}

TEST(PlannerDecisions, SynthesisLineAddsTheNonlinearObjectsCost) {
  const PlannerSettings s;
  SynthesisFacts f;
  f.listeners = 2, f.sample_rate = 44100, f.duration_s = 4;
  f.objects = {{240, 20145, false}, {120, 4187, false}};
  const PlanStep linear = plan_synthesis(f, s);
  EXPECT_EQ(linear.object, "");
  EXPECT_EQ(linear.detail, "2 listener(s), 4 s at 44100 Hz");
  EXPECT_EQ(linear.reason, "the sound is always rendered (it depends on the listener)");
  EXPECT_DOUBLE_EQ(linear.estimated_seconds, estimate_synthesis_seconds(360, 4, 2, 44100, 0));
  f.objects[0].nonlinear = true;
  const PlanStep nonlinear = plan_synthesis(f, s);
  EXPECT_DOUBLE_EQ(nonlinear.estimated_seconds,
                   estimate_derivative_seconds(20145, 55) +
                       estimate_synthesis_seconds(360, 4, 2, 44100, estimate_nonlinear_seconds_per_sample(79, 300)));
  EXPECT_GT(nonlinear.estimated_seconds, linear.estimated_seconds + 10);
}
