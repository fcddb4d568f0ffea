#pragma once
// The planner's decisions as pure functions of what is known about one object (ObjectFacts) and
// the planner's settings: which modes, which of them get FFAT maps, whether the object is
// nonlinear (and so needs a cubature), which transfer model, and the plan's lines with their
// reasons and estimated seconds. The scene pipeline gathers the facts stage by stage, calls
// these, and applies the results; a decision made before the modes (or a drop's impacts) exist is
// made again once they do. Thresholds and their reasons: synthesis/planner.h and
// docs/scene-format.md, "What the planner decides"; the estimates behind them: docs/theory.md §13.3.
//
// A returned PlanStep's action is "compute" for an artifact the plan would compute: the pipeline,
// which knows what the cache holds, makes it "cached" (and 0 s).
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "acoustics/transfer_cost.h"
#include "synthesis/planner.h"

namespace shellsound {

// What the decisions read about one object.
struct ObjectFacts {
  std::string name;
  // What the object is.
  bool shell = true;             // kind "shell" (a thin shell); false: "solid"
  bool closed = false;           // its surface encloses a volume
  int triangles = 0;             // of its surface
  // v1 objects name precomputed artifacts instead of a mesh (docs/scene-format.md, "Schema v2 and v1").
  bool from_artifacts = false;
  std::string artifacts_ffat, artifacts_cubature;  // the files it names ("" when none)
  std::string artifacts_transfer;  // its "transfer" ("": FFAT when it names maps, else monopole)
  bool artifacts_nonlinear = false;  // its "nonlinear": true
  bool has_cubature = false;     // a cubature rule is loaded (v1: the one it names)
  // What the scene asks for (docs/scene-format.md, "Every key").
  std::string nonlinear = "auto";  // effects.nonlinear: "auto" | "on" | "off"
  std::string transfer = "auto";   // effects.transfer: "auto" | "ffat" | "monopole" | "volume_monopole"
  double band_lo_hz = 0, band_hi_hz = 0;  // effects.band; band_hi_hz 0: up to Nyquist
  int max_modes = 0;             // effects.max_modes; 0: PlannerSettings::mode_cap
  int sample_rate = 44100;       // the scene's
  bool dropped = false;          // the scene drops it: some impacts come from the drop's simulation
  // The --compare variants: every object linear; every object with the monopole model.
  bool force_linear = false, force_monopole = false;
  // Known once the modes exist.
  bool modes_known = false;
  std::vector<double> frequencies_hz;  // of every mode computed, ascending
  // The fallback's estimate of each mode's radiation damping and the mode's other damping
  // (material, measured T60s), 1/s; the share of its energy that leaves as sound is their ratio
  // d_rad / (d_rad + d_material).
  std::vector<double> estimated_radiation_damping, material_damping;
  // The transfer's cost model (acoustics/transfer_cost.h) for the maps of these modes, transferred
  // as a model of their own (as the pipeline does): a screen's air mesh follows the structural
  // wavelengths of the modes it carries, so a subset may cost far less than its share of the whole.
  std::function<acoustics::TransferCost(const std::vector<int>& modes)> transfer_cost;
  // select_maps's result, when the pipeline has made it already (it is made once per object).
  std::shared_ptr<const struct MapSelection> selection;
  double memory_bytes = 0;       // what a transfer may use (80 % of the available memory; 0: unknown)
  double transfer_budget_s = -1; // effects.transfer_budget; < 0: PlannerSettings::transfer_budget_s
  // Known once the modes and every impact (a drop's too) are: the decisions are then final.
  bool impacts_known = false;
  std::vector<double> mode_energies;   // impulse energy ½ Σ_impacts (J_i S(ω_i))² of each mode
  // The estimated peak deflection over thickness w/h: while impacts_known is false, the infinite
  // plate's w = J / (8 √(D ρh)) of the largest scene impulse (read by "auto" for shells only:
  // reads_infinite_plate_estimate); after, the peak of the linear modal response at the struck
  // vertices, each impact alone (shells that do not come from artifacts).
  double peak_deflection_over_thickness = 0;
};

// The modes to compute: those below band_top_hz (the band's top, at most Nyquist), at most
// mode_cap of them (the lowest); those below band_lo_hz are computed but not heard.
struct ModeSelection {
  double band_lo_hz = 0, band_top_hz = 0;
  int mode_cap = 0;
};
ModeSelection select_modes(const ObjectFacts& facts, const PlannerSettings& settings);
// The plan's "modes" line (a v2 object: v1 objects use the modes they name).
PlanStep plan_modes(const ObjectFacts& facts, const PlannerSettings& settings);
// When the cap, not the band, ended the modes: the warning that says so; "" otherwise.
std::string mode_cap_warning(const ObjectFacts& facts, const PlannerSettings& settings);
// The modes the object has, or before they exist the most it will have (the cap).
int expected_modes(const ObjectFacts& facts, const PlannerSettings& settings);

// The sound energy each mode is estimated to radiate, listener-independent: its impulse energy
// times d_rad / (d_rad + d_material), with the fallback's d_rad (acoustics/radiation_estimate.h).
// Modes below band_lo_hz radiate nothing that is heard: 0. Empty until impacts_known.
std::vector<double> estimated_radiated_energy(const ObjectFacts& facts);

// The modes "auto" maps: degenerate multiplets (frequencies within 1e-3) ranked by their estimated
// radiated energy, each taken when the maps chosen so far plus it, priced by facts.transfer_cost
// times settings.transfer_cost_margin, stay within the budget, and skipped when an air mesh would
// not fit in memory. A multiplet in a band already bought costs its GMRES solves only, so the
// budget fills bands before it opens new ones when they carry comparable energy. The search stops
// once what is left untried carries under 0.5 % of the energy, or after `selection_evaluations`
// prices (each a cost-model run, 0.3-1.5 s on the 20k-triangle can). Empty until impacts_known
// (and with a budget of 0).
struct MapSelection {
  std::vector<int> modes;          // ascending
  double seconds = 0;              // the cost model's estimate for them (before the margin)
  double energy_share = 0;         // of the estimated radiated energy, 0..1
  double budget_s = 0;
  double peak_bytes = 0;           // the cost model's peak memory for them
  int multiplets = 0, multiplets_over_memory = 0, evaluations = 0;
};
MapSelection select_maps(const ObjectFacts& facts, const PlannerSettings& settings);
double transfer_budget(const ObjectFacts& facts, const PlannerSettings& settings);

// Nonlinearity: "on", "off", or under "auto" on when the estimated peak deflection over thickness
// reaches settings.nonlinear_threshold (shells; solids are linear). Before impacts_known, only
// "auto" decides (on stays false and reason "" otherwise: the plan states the request).
struct NonlinearDecision {
  bool on = false;
  std::string reason;
  double peak_deflection_over_thickness = 0;  // the estimate decided on (0 when none was read)
};
NonlinearDecision decide_nonlinear(const ObjectFacts& facts, const PlannerSettings& settings);
// Whether decide_nonlinear, before impacts_known, reads peak_deflection_over_thickness.
bool reads_infinite_plate_estimate(const ObjectFacts& facts);

// The plan's nonlinear line: whether the object is synthesized nonlinearly ("on" is on already
// before the modes exist), the reduced basis its cubature is trained for, and the "cubature" step
// (a v1 object's "nonlinear" step: it uses the cubature it names).
struct NonlinearPlan {
  bool on = false;
  int modes = 0;               // r: the modes the cubature couples (coupled_modes)
  int derivative_vectors = 0;  // of the first settings.derivative_sources modes
  PlanStep step;
};
NonlinearPlan plan_nonlinear(const ObjectFacts& facts, const NonlinearDecision& decision, const PlannerSettings& settings);
// r = min(settings.nonlinear_modes, the object's modes): the first r modes are coupled through the
// cubature, the modes above stay linear.
int coupled_modes(const ObjectFacts& facts, const PlannerSettings& settings);

// The transfer model ("ffat": maps for the modes in `mapped`, the estimate for the others;
// "estimate"; "monopole"; "volume_monopole"): as asked, or under "auto" "ffat" with the maps the
// budget buys (select_maps), for open shells and closed objects alike.
struct TransferDecision {
  std::string model;
  std::string reason;
};
TransferDecision decide_transfer(const ObjectFacts& facts, const PlannerSettings& settings);
// The modes that get FFAT maps: under "auto" select_maps's, under "ffat" every mode in the band,
// none otherwise (and none until impacts_known; v1 objects name their maps).
std::vector<int> mapped_modes(const ObjectFacts& facts, const PlannerSettings& settings);
// The plan's "transfer" line.
PlanStep plan_transfer(const ObjectFacts& facts, const TransferDecision& decision, const PlannerSettings& settings);

// The scene-wide "synthesis" line: every object's modes at every listener, and for the nonlinear
// objects the remainder's cubature per sample and the derivatives synthesis rebuilds.
struct SynthesisFacts {
  int listeners = 1, sample_rate = 44100;
  double duration_s = 0;
  struct Object {
    int modes = 0;  // expected_modes
    int triangles = 0;
    bool nonlinear = false;  // NonlinearPlan::on
  };
  std::vector<Object> objects;
};
PlanStep plan_synthesis(const SynthesisFacts& facts, const PlannerSettings& settings);

}  // namespace shellsound
