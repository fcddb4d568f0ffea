// shellsound synth scene.json -o out.wav [--compare] [--cache DIR]: a scene rendered to sound in pascals,
// with its spectrogram, report and a page that plays it.
#include <cstdio>
#include <memory>

#include "cli/commands.h"
#include "cli/planner_options.h"
#include "synthesis/synth.h"

namespace shellsound {

void add_synth_command(CLI::App& app) {
  struct Args {
    std::string scene, out;
    SynthOptions options;
    bool no_extras = false;
  };
  auto args = std::make_shared<Args>();
  auto* cmd = app.add_subcommand("synth", "Render a scene (JSON, docs/scene-format.md) to a float WAV in pascals, with "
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
}

}  // namespace shellsound
