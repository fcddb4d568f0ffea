// shellsound synth scene.json -o out.wav [--compare] [--cache DIR]
// shellsound plan scene.json [--cache DIR]
#include <cstdio>
#include <memory>

#include "synthesis/cli_commands.h"
#include "synthesis/synth.h"

namespace shellsound {

namespace {
void add_planner_options(CLI::App* cmd, SynthOptions& o) {
  cmd->add_option("--cache", o.cache_directory,
                  "artifact cache (default: $SHELLSOUND_CACHE, else .shellsound-cache beside the scene)");
  cmd->add_option("--mode-cap", o.settings.mode_cap, "modes per object when the scene's effects.max_modes does not say")
      ->capture_default_str();
  cmd->add_option("--nonlinear-threshold", o.settings.nonlinear_threshold,
                  "effects.nonlinear \"auto\": nonlinear from this peak deflection / thickness")
      ->capture_default_str();
  cmd->add_option("--transfer-budget", o.settings.transfer_budget_s,
                  "effects.transfer \"auto\": FFAT maps only when estimated under this many seconds")
      ->capture_default_str();
  cmd->add_option("--transfer-preset", o.settings.transfer_preset, "FFAT preset for the maps the planner computes")
      ->capture_default_str();
  cmd->add_option("--derivative-sources", o.settings.derivative_sources,
                  "nonlinear objects: modal derivatives of this many of the lowest modes join the reduced basis")
      ->capture_default_str();
  cmd->add_option("--cubature-points", o.settings.cubature_max_points, "nonlinear objects: the cubature's point budget")
      ->capture_default_str();
}
}  // namespace

void add_synth_command(CLI::App& app) {
  struct Args {
    std::string scene, out;
    SynthOptions options;
    bool no_extras = false;
  };
  auto args = std::make_shared<Args>();
  auto* cmd = app.add_subcommand("synth", "Render a scene (JSON, README \"Scene file\") to a float WAV in pascals, with "
                                          "its spectrogram, report and a page that plays it");
  cmd->add_option("scene", args->scene, "scene file (*.json)")->required();
  cmd->add_option("-o,--output", args->out, "output WAV")->required();
  cmd->add_flag("--compare", args->options.compare,
                "also write OUT_linear.wav (every object linear) and OUT_linear_monopole.wav (linear, monopole model)");
  cmd->add_flag("--wav-only", args->no_extras, "write the WAV(s) only (no spectrogram, report or page)");
  add_planner_options(cmd, args->options);
  cmd->callback([args]() {
    args->options.extras = !args->no_extras;
    const SynthOutput out = run_synth(args->scene, args->out, args->options);
    for (const auto& v : out.variants) {
      std::printf("%s -> %s\nplan:\n%s%s", v.name.c_str(), v.wav.c_str(), v.result.plan.describe().c_str(),
                  describe(v.result).c_str());
    }
    for (const auto& f : out.files) std::printf("wrote %s\n", f.c_str());
  });

  auto pargs = std::make_shared<Args>();
  auto* plan = app.add_subcommand("plan", "Print what a scene needs computed, why, and about how long it takes "
                                          "(nothing is computed but the meshes)");
  plan->add_option("scene", pargs->scene, "scene file (*.json)")->required();
  add_planner_options(plan, pargs->options);
  plan->callback([pargs]() {
    const Plan p = plan_scene(pargs->scene, pargs->options);
    std::printf("plan for %s:\n%s", pargs->scene.c_str(), p.describe().c_str());
    std::fflush(stdout);
  });
}

}  // namespace shellsound
