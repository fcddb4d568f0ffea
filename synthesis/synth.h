#pragma once
// `shellsound synth scene.json -o out.wav`: runs the scene pipeline (synthesis/scene_pipeline.h:
// plan, cached artifacts, synthesis) and writes, atomically and only once everything is rendered,
//   out.wav            float WAV in pascals (× a recorded gain), one channel per listener
//   out.png            its spectrogram (FFTW)
//   out.report.json    plan, cache hits and misses, per-stage time, per-object decisions, warnings
//   out.report.md      the same for people
//   out.html           a self-contained page that plays each WAV beside its spectrogram
// `--compare` adds the three variants Harmonic Shells contrasts: the scene as written (OUT),
// every object linear with its transfer (OUT_linear.wav), linear with the monopole model
// (OUT_linear_monopole.wav), each with its spectrogram, all on one page.
#include <string>
#include <vector>

#include "modal/modal_model.h"
#include "synthesis/scene.h"
#include "synthesis/scene_pipeline.h"

namespace shellsound {

struct SynthOptions {
  std::string cache_directory;  // "" : default_cache_directory(scene directory)
  PlannerSettings settings;
  bool compare = false;
  bool extras = true;           // spectrogram, report and page beside the WAV
};

struct SynthVariant {
  std::string name, wav;        // "scene" | "linear" | "linear_monopole"
  SceneResult result;
};

struct SynthOutput {
  std::vector<SynthVariant> variants;
  std::vector<std::string> files;  // everything written
};

// The sound of the scene at its first listener (pascals × gain).
std::vector<double> render_scene(const Scene& scene, SceneResult* result = nullptr, const PipelineOptions& options = {});

SynthOutput run_synth(const std::string& scene_path, const std::string& out_wav, const SynthOptions& options = {});

// Plans the scene without computing any artifact (meshes are generated or read, and cached).
Plan plan_scene(const std::string& scene_path, const SynthOptions& options = {});

std::string describe(const SceneResult& result);

// The demo's scene v1: one linear, monopole-model object (`modes_file`, relative to the scene),
// struck once at 0.05 s with 0.01 N·s pointing inwards at the vertex farthest up and out along +x
// (the can's rim), heard for `duration` s from 0.5 m beside it. Written atomically as JSON.
void write_strike_scene(const ModalModel& model, const std::string& modes_file, const std::string& scene_path,
                        double duration = 2.0);

// The default scene of the main job (README.md, "Quick start (Debian 12, as root)"): the default can
// (docs/theory.md §0) struck softly, then hard, and a dropped bowl (scene v2).
std::string default_scene_json();

}  // namespace shellsound
