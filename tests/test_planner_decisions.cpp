// The planner's decisions (synthesis/planner_decisions.h) on hand-made facts, without meshing or
// solving: each threshold just below and just above, the requests that override "auto", and the
// plan's lines as `shellsound plan` prints them (docs/scene-format.md, "What the planner decides").
#include <gtest/gtest.h>

#include <algorithm>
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

TEST(PlannerDecisions, RadiatedEnergyIsImpulseEnergyTimesTheShareThatLeavesAsSound) {
  ObjectFacts f = known(shell_facts(), {1.0, 2.0, 4.0, 0.0});
  f.estimated_radiation_damping = {1.0, 3.0, 0.0, 5.0};
  f.material_damping = {1.0, 1.0, 2.0, 5.0};
  std::vector<double> e = estimated_radiated_energy(f);
  ASSERT_EQ(e.size(), 4u);
  EXPECT_DOUBLE_EQ(e[0], 0.5);   // half of it radiates
  EXPECT_DOUBLE_EQ(e[1], 1.5);   // three quarters
  EXPECT_DOUBLE_EQ(e[2], 0.0);   // none radiates
  EXPECT_DOUBLE_EQ(e[3], 0.0);   // not struck
  f.band_lo_hz = 150;            // mode 0 (100 Hz) is below the band: not heard
  EXPECT_DOUBLE_EQ(estimated_radiated_energy(f)[0], 0.0);
  f.impacts_known = false;
  EXPECT_TRUE(estimated_radiated_energy(f).empty());
}

namespace {

// Facts for select_maps: modes at 100, 200, ... Hz (pairs where `pairs` says), every mode's
// energy radiating fully, and a cost model of 10 s per air mesh (one per 1000 Hz) plus 1 s per
// mode, 1 GB per mesh and mode.
ObjectFacts selection_facts(const std::vector<double>& radiated, std::vector<double> hz = {}) {
  ObjectFacts f = known(shell_facts(), radiated);
  if (!hz.empty()) f.frequencies_hz = hz;
  f.estimated_radiation_damping.assign(radiated.size(), 1.0);
  f.material_damping.assign(radiated.size(), 0.0);
  f.transfer_cost = [hz = f.frequencies_hz](const std::vector<int>& modes) {
    acoustics::TransferCost c;
    std::vector<int> meshes;
    for (int i : modes) {
      const int m = int(hz[size_t(i)] / 1000);
      if (std::find(meshes.begin(), meshes.end(), m) == meshes.end()) meshes.push_back(m);
    }
    c.seconds = 10.0 * double(meshes.size()) + double(modes.size());
    c.peak_bytes = 1e9 * double(modes.size());
    return c;
  };
  return f;
}

}  // namespace

TEST(PlannerDecisions, MapsGoToTheStrongestRadiatorsWithinTheBudgetWithTheCostModelsMargin) {
  PlannerSettings s;
  s.transfer_cost_margin = 1.5;
  // Modes 0..4 at 100..500 Hz (one mesh), mode 5 at 1500 Hz (a second mesh).
  ObjectFacts f = selection_facts({1, 8, 0, 4, 2, 16}, {100, 200, 300, 400, 500, 1500});
  f.transfer_budget_s = 1.5 * 12;  // one mesh and two modes
  MapSelection sel = select_maps(f, s);
  // The strongest, mode 5, alone costs 11 s; mode 1 beside it would open the second mesh (22 s).
  EXPECT_EQ(sel.modes, (std::vector<int>{5}));
  EXPECT_DOUBLE_EQ(sel.seconds, 11);
  EXPECT_NEAR(sel.energy_share, 16.0 / 31, 1e-12);
  f.transfer_budget_s = 1.5 * 24;  // both meshes, four modes: the four strongest
  sel = select_maps(f, s);
  EXPECT_EQ(sel.modes, (std::vector<int>{1, 3, 4, 5}));
  EXPECT_NEAR(sel.energy_share, 30.0 / 31, 1e-12);
  EXPECT_DOUBLE_EQ(sel.seconds, 24);
  EXPECT_EQ(plan_transfer(f, decide_transfer(f, s), s).detail, "FFAT maps (preset draft) for 4 of 6 modes (modes 1, 3-5)");
  // The radiated energy ranks, not the impulse energy: mode 5 radiates nothing.
  f.estimated_radiation_damping[5] = 0;
  f.transfer_budget_s = 1.5 * 12;
  EXPECT_EQ(select_maps(f, s).modes, (std::vector<int>{1, 3}));
  // A budget of 0 buys nothing, and one below the cheapest multiplet is no error.
  f.transfer_budget_s = 0;
  EXPECT_TRUE(select_maps(f, s).modes.empty());
  f.transfer_budget_s = 1.5 * 10.5;
  sel = select_maps(f, s);
  EXPECT_TRUE(sel.modes.empty());
  EXPECT_EQ(sel.energy_share, 0);
  // A mesh that would not fit in memory is never started.
  f.transfer_budget_s = 1e6;
  f.memory_bytes = 2.5e9;  // two modes' worth
  sel = select_maps(f, s);
  EXPECT_EQ(sel.modes.size(), 2u);
  EXPECT_GT(sel.multiplets_over_memory, 0);
  EXPECT_LE(sel.peak_bytes, 2.5e9);
}

TEST(PlannerDecisions, DegenerateMultipletsAreMappedWholeAndTheSearchEndsOnNegligibleModes) {
  PlannerSettings s;
  s.transfer_cost_margin = 1;
  // A pair at 200 Hz (1e-4 apart) and single modes.
  ObjectFacts f = selection_facts({1, 5, 5, 2, 1e-5}, {100, 200, 200.02, 300, 400});
  f.transfer_budget_s = 10 + 2;  // the pair, or two singles
  EXPECT_EQ(select_maps(f, s).modes, (std::vector<int>{1, 2}));
  f.transfer_budget_s = 10 + 1;  // never half a pair
  EXPECT_EQ(select_maps(f, s).modes, (std::vector<int>{3}));
  // Mode 4 carries under 0.5 % of the energy: the search ends before it.
  f.transfer_budget_s = 1e6;
  const MapSelection sel = select_maps(f, s);
  EXPECT_EQ(sel.modes, (std::vector<int>{0, 1, 2, 3}));
  EXPECT_LE(sel.evaluations, 4 + 3 + 2 + 1);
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

TEST(PlannerDecisions, AutoTransferMapsOpenShellsAndClosedObjectsAlikeAndSaysWhatTheMapsCarry) {
  PlannerSettings s;
  s.transfer_cost_margin = 1;
  for (const bool closed : {false, true}) {
    ObjectFacts f = shell_facts(closed);
    TransferDecision d = decide_transfer(f, s);  // before the modes: chosen later
    EXPECT_EQ(d.model, "ffat");
    EXPECT_NE(d.reason.find("chosen once the modes and impacts are known"), std::string::npos) << d.reason;
    ObjectFacts g = selection_facts({1, 3});
    g.closed = closed;
    g.transfer_budget_s = 11;
    d = decide_transfer(g, s);
    EXPECT_EQ(d.model, "ffat");
    EXPECT_EQ(d.reason, "auto: maps for 1 modes carrying 75.0 % of the estimated radiated energy, estimated at 11 s (budget 11 s, "
                        "margin 1); the other modes through the calibrated estimate");
    PlanStep step = plan_transfer(g, d, s);
    EXPECT_EQ(step.action, "compute");
    EXPECT_EQ(step.detail, "FFAT maps (preset draft) for 1 of 2 modes (mode 1)");
    EXPECT_DOUBLE_EQ(step.estimated_seconds, 11);
    g.transfer_budget_s = 0;
    d = decide_transfer(g, s);
    EXPECT_EQ(d.reason, "auto: a transfer budget of 0 s: every mode through the calibrated estimate (no maps)");
    step = plan_transfer(g, d, s);
    EXPECT_EQ(step.action, "skip");
    EXPECT_EQ(step.detail, "the calibrated estimate for every mode");
  }
}

TEST(PlannerDecisions, RequestsOverrideAutoAndFfatMapsEveryModeInTheBand) {
  const PlannerSettings s;
  ObjectFacts f = selection_facts({1, 0, 3});
  f.transfer = "ffat";
  f.band_lo_hz = 150;
  TransferDecision d = decide_transfer(f, s);
  EXPECT_EQ(d.model, "ffat");
  EXPECT_EQ(d.reason, "effects.transfer is \"ffat\": every mode in the band mapped");
  EXPECT_EQ(mapped_modes(f, s), (std::vector<int>{1, 2}));  // mode 0 is below the band; mode 1 is mapped unstruck
  EXPECT_EQ(plan_transfer(f, d, s).detail, "FFAT maps (preset draft) for 2 of 3 modes (modes 1-2)");
  f.transfer = "estimate";
  EXPECT_EQ(decide_transfer(f, s).model, "estimate");
  EXPECT_TRUE(mapped_modes(f, s).empty());
  f.transfer = "volume_monopole";
  EXPECT_EQ(decide_transfer(f, s).model, "volume_monopole");
  f.force_monopole = true;  // --compare
  d = decide_transfer(f, s);
  EXPECT_EQ(d.model, "monopole");
  EXPECT_EQ(d.reason, "--compare variant: monopole");
  EXPECT_TRUE(mapped_modes(f, s).empty());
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
  ObjectFacts m = selection_facts({1});
  m.transfer = "monopole";
  const PlanStep step = plan_transfer(m, decide_transfer(m, s), s);
  EXPECT_EQ(step.action, "skip");
  EXPECT_EQ(step.detail, "monopole model");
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
