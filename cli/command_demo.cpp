// shellsound demo -o out/demo: the main job on the built-in default object (the steel can: mesh,
// modes, frequency table, one strike) and then the built-in default scene, planned and rendered.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "cli/commands.h"
#include "cli/modes_options.h"
#include "common/atomic_file.h"
#include "common/log.h"
#include "meshes/generators.h"
#include "meshes/mesh_io.h"
#include "synthesis/synth.h"

namespace shellsound {
namespace {

struct DemoArgs {
  std::string out_dir = "out/demo";
  int triangles = 20000;
  bool scene_only_strike = false;
  ModesArgs modes;
};

}  // namespace

void add_demo_command(CLI::App& app) {
  auto args = std::make_shared<DemoArgs>();
  DemoArgs& d = *args;
  auto* cmd = app.add_subcommand("demo", "The main job on the default object: a steel can (r 0.08 m, h 0.2 m, open "
                                         "top, wall 0.5 mm, ~20k triangles): mesh, modes, frequency table, a struck sound (WAV)");
  cmd->add_option("-o,--output", d.out_dir, "output directory")->capture_default_str();
  cmd->add_option("--triangles", d.triangles, "target triangle count")->capture_default_str();
  cmd->add_flag("--strike-only", d.scene_only_strike, "stop after the single strike (skip the default scene)");
  d.modes.thickness = 5e-4;
  add_modes_options(cmd, d.modes);
  cmd->final_callback([args]() {
    DemoArgs& d = *args;
    std::filesystem::create_directories(d.out_dir);
    const std::string mesh_path = d.out_dir + "/can.obj";
    d.modes.output = d.out_dir + "/can.modes.h5";
    require_writable_output(d.modes.output);
    const double t0 = wall_seconds();
    MeshSize size;
    size.triangles = d.triangles;
    TriMesh mesh = make_can(0.08, 0.2, size);
    write_mesh(mesh, mesh_path);
    const ModalModel model = run_modes(d.modes, mesh, "default can");
    write_outputs(model, d.modes);
    std::printf("default object: steel can, radius 0.08 m, height 0.2 m, open top, wall %.2g m, %d triangles\n",
                d.modes.thickness, mesh.num_triangles());
    print_frequency_table(model, stdout);
    // The sound of the v1 strike scene: one strike on the rim, linear, monopole model.
    const std::string scene_path = d.out_dir + "/can.scene.json", wav_path = d.out_dir + "/can.wav";
    write_strike_scene(model, "can.modes.h5", scene_path);
    const SynthOutput strike = run_synth(scene_path, wav_path, SynthOptions{"", PlannerSettings{}, false, false});
    std::printf("wrote %s, %s, %s and %s in %.1f s\n%s", mesh_path.c_str(), d.modes.output.c_str(), scene_path.c_str(),
                wav_path.c_str(), wall_seconds() - t0, describe(strike.variants.at(0).result).c_str());
    if (d.scene_only_strike) return;
    // The main job: the built-in default scene (the can struck softly, then hard; a dropped bowl),
    // planned, computed through the cache in out/demo/cache, and rendered with its report.
    const double t1 = wall_seconds();
    const std::string default_scene = d.out_dir + "/default.scene.json", default_wav = d.out_dir + "/default.wav";
    write_text_atomically(default_scene, default_scene_json());
    SynthOptions so;
    so.cache_directory = d.out_dir + "/cache";
    std::printf("\ndefault scene %s, plan:\n%s", default_scene.c_str(), plan_scene(default_scene, so).describe().c_str());
    std::fflush(stdout);
    const SynthOutput out = run_synth(default_scene, default_wav, so);
    std::printf("%s", describe(out.variants.at(0).result).c_str());
    for (const auto& f : out.files) std::printf("wrote %s\n", f.c_str());
    std::printf("default scene in %.1f s (main job %.1f s)\n", wall_seconds() - t1, wall_seconds() - t0);
  });
}

}  // namespace shellsound
