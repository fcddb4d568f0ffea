#pragma once
// The planner: from a scene, what must be computed for it, why, and about how long it takes.
// `shellsound plan scene.json` prints these decisions before anything runs; `shellsound synth`
// makes the same decisions and computes only what the cache does not already hold.
//
// The decisions are pure functions of what is known about each object (synthesis/planner_decisions.h);
// the plan's time estimates are the cost models of synthesis/cost_models.h.
//
// Decisions and their documented thresholds (docs/scene-format.md, "What the planner decides"):
// - Modes: only up to the top of the object's band, never above Nyquist, at most `mode_cap`
//   (the lowest ones) unless effects.max_modes says otherwise. Modes above the band are never
//   computed: the eigen-solve counts the eigenvalues below the band's top by inertia and solves
//   for those alone.
// - Transfer maps ("auto"): within the object's transfer budget (effects.transfer_budget, default
//   `transfer_budget_s`), the degenerate multiplets that radiate the most of the strike's sound by
//   the fallback's estimate (impulse energy ½ Σ (J_i S(ω_i))² times d_rad / (d_rad + d_material),
//   listener-independent: moving a listener never asks for new maps), priced by the transfer's cost
//   model (acoustics/transfer_cost.h) with `transfer_cost_margin`; the other modes are heard
//   through the calibrated estimate (acoustics/radiation_estimate.h). Open shells and closed
//   objects alike; the monopole model is the --compare variant.
// - Nonlinearity ("auto"): on when the estimated peak deflection over thickness, w/h, reaches
//   `nonlinear_threshold`. The estimate (synthesis/object_strikes.h) is the linear modal response
//   at each struck vertex (each impact alone; before the modes exist, the infinite plate's
//   drive-point estimate w = J / (8 √(D ρh))). 0.3 h: a flat plate's fundamental rises about
//   (0.3)² × 5.3 % ≈ 0.5 % there (docs/validation.md, "Backbone against the full-order reference": +5.29 % at w/h = 1), near the pitch
//   difference listeners notice.
#include <string>
#include <vector>

namespace shellsound {

struct PlannerSettings {
  int mode_cap = 120;                  // modes per object when effects.max_modes does not say
  double nonlinear_threshold = 0.3;    // peak deflection / thickness that turns "auto" on
  // "auto": seconds of FFAT maps per object (effects.transfer_budget overrides), chosen so that the
  // main job (`shellsound demo`) stays within 10 minutes cold on the 2-core machine; the cost
  // model's estimate times the margin must fit (its error on the can's bands: docs/performance.md,
  // "The transfer cost model").
  double transfer_budget_s = 400;
  double transfer_cost_margin = 1.3;
  int selection_evaluations = 60;  // cost-model runs select_maps may make per object
  std::string transfer_preset = "draft";
  // Reduced nonlinear model: the first `nonlinear_modes` modes plus the modal derivatives of the
  // first `derivative_sources` (docs/validation.md, "Backbone against the full-order reference": without them the reduced shell locks). A hard hit
  // excites modes beyond the sources, whose products stay locked: the 408-triangle can struck at
  // w/h = 1 sounds its fundamental +2.38 % sharp with the derivatives of 4, +0.70 % with 8, +0.10 %
  // with 10, +0.034 % with 12 (exact remainder; full order −0.006 %; test
  // NonlinearDefaultBasis.HardHitFundamentalWithinHalfAPercentOfTheFullOrder). 12 is not the
  // default: on the default scene's can it trips the energy guard at 1, 2 and 4 sub-steps alike
  // (docs/roadmap.md, "Synthesis"). Cost: about 2 s + 0.07 s per derivative vector on the 20k-triangle
  // can, in the cubature stage and again in synthesis (cost_models.cpp, estimate_derivative_seconds).
  int nonlinear_modes = 24, derivative_sources = 10;
  double cubature_tolerance = 0.1;
  int cubature_max_points = 300, cubature_poses = 120;
};

struct PlanStep {
  std::string object;      // "" for scene-wide steps
  std::string stage;       // mesh, modes, drop, excitation, nonlinear, cubature, transfer, synthesis
  std::string action;      // "cached", "compute", "skip", "use", "decide"
  std::string detail;      // what exactly (e.g. "modes below 8000 Hz, at most 60")
  std::string reason;      // why
  double estimated_seconds = 0;
};

struct Plan {
  std::vector<PlanStep> steps;
  std::vector<std::string> warnings;
  double estimated_seconds() const;
  std::string describe() const;  // the table `shellsound plan` prints
};

}  // namespace shellsound
