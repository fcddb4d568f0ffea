#pragma once
// Rendering a scene's sound from its objects' computed artifacts: per object its modal
// oscillators (material damping, the maps' radiation damping, measured T60s), the transfer to
// every listener (fixed, or following a dropped object block by block), linear synthesis and,
// for nonlinear objects, the reduced remainder through its cubature; then the objects mixed into
// one channel per listener (docs/theory.md §12).
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "acoustics/ffat_map.h"
#include "acoustics/radiation_estimate.h"
#include "modal/modal_model.h"
#include "synthesis/drop_simulation.h"
#include "synthesis/nonlinear/reduced_forces.h"
#include "synthesis/object_strikes.h"
#include "synthesis/scene.h"
#include "synthesis/scene_pipeline.h"

namespace shellsound {

// What one object's sound is rendered from: its artifacts and the planner's decisions about them.
struct ObjectArtifacts {
  const SceneObject* spec = nullptr;   // pose, damping overrides, radiation damping
  std::string where;                   // "/objects/i", the JSON path errors name
  std::shared_ptr<ModalModel> model;   // the object's modes (all computed)
  double band_lo = 0;                  // Hz: modes below are not heard
  std::vector<ObjectStrike> strikes;   // its impacts, in time order
  std::optional<DropResult> drop;      // when the scene drops it: its poses move the listeners in its frame
  bool nonlinear = false;              // planner_decisions.h: decide_nonlinear
  // "ffat" (maps for `mapped`, the estimate for the other modes) | "estimate" | "monopole" |
  // "volume_monopole" (decide_transfer)
  std::string transfer;
  std::vector<int> mapped;             // modes that get FFAT maps, ascending (v1: all, when it names maps)
  std::shared_ptr<acoustics::FfatMaps> maps;   // maps->modes[k] belongs to mode mapped[k]
  std::shared_ptr<ModalModel> mapped_model;    // the model the maps belong to
  // The calibrated estimate of every mode's sound (acoustics/radiation_estimate.h) and its
  // radiation dampings: the transfer of the modes without a map.
  std::shared_ptr<const acoustics::RadiationEstimate> estimate;
  Eigen::VectorXd estimate_damping;
  std::shared_ptr<CubatureRule> cubature;
  int nonlinear_modes = 0;             // r: the modes the cubature couples
};

// Renders every object at every listener and mixes them: channel k is gain × Σ_objects p_k
// (pascals × gain). summaries[i] holds objects[i]'s decisions; rendering adds its impacts'
// contacts, the modes synthesized, mapped and silent, the nonlinear integrator's sub-steps and
// the time taken, and the summaries become result.objects. Sets result's channels, sample_rate,
// audio_seconds, peak_pascal and synthesis_seconds. Throws InputError for a damping override of a
// mode beyond those computed.
void render_scene(const Scene& scene, const std::vector<const ObjectArtifacts*>& objects, std::vector<ObjectSummary> summaries,
                  SceneResult& result);

}  // namespace shellsound
