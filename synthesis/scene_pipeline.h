#pragma once
// A scene from file to sound: validate it against its objects (meshes read or generated first,
// so vertex indices and listener positions are checked before any heavy computation), plan, get
// every artifact from the cache or compute it (mesh -> modes -> drop -> impacts -> cubature ->
// transfer maps), then synthesize every listener's channel.
#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "acoustics/ffat_map.h"
#include "modal/modal_model.h"
#include "synthesis/artifact_cache.h"
#include "synthesis/planner.h"
#include "synthesis/scene.h"

namespace shellsound {

struct PipelineOptions {
  std::string cache_directory;   // "" : default_cache_directory(scene directory)
  PlannerSettings settings;
  bool plan_only = false;        // stop after planning (no artifact is computed; meshes are)
  // --compare variants: every object linear; and every object with the monopole model.
  bool force_linear = false, force_monopole = false;
};

struct ObjectSummary {
  std::string name, kind, transfer, nonlinear_reason, transfer_reason;
  bool nonlinear = false;
  int modes = 0, modes_mapped = 0, modes_silent = 0, derivative_coordinates = 0, substeps = 1, impacts = 0;
  double peak_deflection_over_thickness = 0, band_top_hz = 0;
  // Of the estimated radiated energy (planner_decisions.h, estimated_radiated_energy): the share
  // the mapped modes carry and the share left to the estimate; the maps' estimated cost.
  double mapped_energy_share = 0, estimate_energy_share = 0, maps_estimated_seconds = 0;
  std::vector<int> mapped_modes;
  double peak_pascal = 0;  // the object's own sound, the largest over the listeners (× gain)
  // Per mode as synthesized: the impulse energy ½ Σ (J_i S(ω_i))², the radiation damping (the
  // map's, else the estimate's; 0 under the monopole models) and the rest of the damping (1/s).
  std::vector<double> mode_impulse_energy, mode_radiation_damping, mode_other_damping;
  std::vector<std::string> contacts;  // each impact's contact model
  double synthesis_seconds = 0;
};

struct SceneResult {
  Plan plan;
  std::vector<CacheEvent> cache;
  std::vector<ObjectSummary> objects;
  std::vector<std::vector<double>> channels;  // one per listener, pascals × gain
  int sample_rate = 44100;
  double peak_pascal = 0, seconds = 0, synthesis_seconds = 0, audio_seconds = 0;
  std::vector<std::pair<std::string, double>> stage_seconds;  // per stage, in order
  std::vector<std::string> warnings;
};

// Parses nothing: `scene` comes from read_scene. Throws InputError for scenes that do not fit
// their objects (vertex out of range, listener inside an object's map sphere, ...).
SceneResult run_scene(const Scene& scene, const PipelineOptions& options);


}  // namespace shellsound
