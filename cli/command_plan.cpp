// shellsound plan scene.json [--cache DIR]: what a scene needs computed, why, and about how long it
// takes; nothing is computed but the meshes.
#include <cstdio>
#include <memory>
#include <string>

#include "cli/commands.h"
#include "cli/planner_options.h"
#include "synthesis/synth.h"

namespace shellsound {

void add_plan_command(CLI::App& app) {
  struct Args {
    std::string scene;
    SynthOptions options;
  };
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
