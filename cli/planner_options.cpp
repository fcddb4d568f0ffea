#include "cli/planner_options.h"

namespace shellsound {

void add_planner_options(CLI::App* cmd, SynthOptions& o) {
  cmd->add_option("--cache", o.cache_directory,
                  "artifact cache (default: $SHELLSOUND_CACHE, else .shellsound-cache beside the scene)");
  cmd->add_option("--mode-cap", o.settings.mode_cap, "modes per object when the scene's effects.max_modes does not say")
      ->capture_default_str();
  cmd->add_option("--nonlinear-threshold", o.settings.nonlinear_threshold,
                  "effects.nonlinear \"auto\": nonlinear from this peak deflection / thickness")
      ->capture_default_str();
  cmd->add_option("--transfer-budget", o.settings.transfer_budget_s,
                  "effects.transfer \"auto\": seconds of FFAT maps per object (effects.transfer_budget overrides; 0: the estimate alone)")
      ->capture_default_str();
  cmd->add_option("--transfer-preset", o.settings.transfer_preset, "FFAT preset for the maps the planner computes")
      ->capture_default_str();
  cmd->add_option("--derivative-sources", o.settings.derivative_sources,
                  "nonlinear objects: modal derivatives of this many of the lowest modes join the reduced basis")
      ->capture_default_str();
  cmd->add_option("--cubature-points", o.settings.cubature_max_points, "nonlinear objects: the cubature's point budget")
      ->capture_default_str();
}

}  // namespace shellsound
