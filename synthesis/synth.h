#pragma once
// `shellsound synth scene.json -o out.wav`: reads the scene and the artifacts its objects name,
// checks them against each other (hashes, vertex indices, sizes) before computing anything, runs
// linear or reduced nonlinear synthesis per object, sums the objects at the listener and writes a
// float WAV in pascals (atomically: a failed run leaves no output).
#include <string>
#include <vector>

#include "modal/modal_model.h"
#include "synthesis/scene.h"

namespace shellsound {

struct ObjectSynthReport {
  std::string name, transfer;
  bool nonlinear = false;
  int modes = 0, modes_silent = 0;  // modes used; of those, modes that cannot ring (above Nyquist, over-damped)
  int derivative_coordinates = 0;   // nonlinear: modal-derivative coordinates held quasi-statically
  int substeps = 1;                 // nonlinear: sub-steps per sample the run needed
  double input_energy = 0, max_energy = 0;
  double seconds = 0;
};

struct SynthReport {
  std::vector<ObjectSynthReport> objects;
  double peak_pascal = 0, seconds = 0, audio_seconds = 0;
};

// The sound of the scene (pascals × gain, at scene.sample_rate).
std::vector<double> render_scene(const Scene& scene, SynthReport* report = nullptr);

// Reads the scene, renders it, writes `out_wav`; prints nothing (the CLI prints the report).
SynthReport run_synth(const std::string& scene_path, const std::string& out_wav);

// `--compare`: the three variants Harmonic Shells contrasts, each its own WAV beside out_wav:
// the scene as written (OUT), every object linear with its transfer (OUT_linear.wav), and every
// object linear with the monopole model (OUT_linear_monopole.wav).
std::vector<std::pair<std::string, SynthReport>> run_synth_compare(const std::string& scene_path,
                                                                   const std::string& out_wav);

std::string describe(const SynthReport& report);

// The demo's scene: one linear, monopole-model object (`modes_file`, relative to the scene), struck
// once at 0.05 s with 0.01 N·s pointing inwards at the vertex farthest up and out along +x (the
// can's rim), heard for `duration` s from 0.5 m beside it. Written atomically as JSON.
void write_strike_scene(const ModalModel& model, const std::string& modes_file, const std::string& scene_path,
                        double duration = 2.0);

}  // namespace shellsound
