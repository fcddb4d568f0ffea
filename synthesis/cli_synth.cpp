#include <cstdio>
#include <memory>

#include "synthesis/cli_commands.h"
#include "synthesis/synth.h"

namespace shellsound {

// ---- shellsound synth scene.json -o out.wav ----
void add_synth_command(CLI::App& app) {
  struct Args {
    std::string scene, out;
    bool compare = false;
  };
  auto args = std::make_shared<Args>();
  auto* cmd = app.add_subcommand("synth", "Render a scene (JSON, README \"Scene file\") to a float WAV in pascals");
  cmd->add_option("scene", args->scene, "scene file (*.json)")->required();
  cmd->add_option("-o,--output", args->out, "output WAV")->required();
  cmd->add_flag("--compare", args->compare,
                "also write OUT_linear.wav (every object linear) and OUT_linear_monopole.wav (linear, monopole model)");
  cmd->callback([args]() {
    if (args->compare) {
      for (const auto& [path, rep] : run_synth_compare(args->scene, args->out))
        std::printf("wrote %s\n%s", path.c_str(), describe(rep).c_str());
      return;
    }
    const SynthReport rep = run_synth(args->scene, args->out);
    std::printf("wrote %s\n%s", args->out.c_str(), describe(rep).c_str());
  });
}

}  // namespace shellsound
