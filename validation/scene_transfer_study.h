#pragma once
// What the sound's accuracy costs: a scene rendered with every mode mapped (the reference), with
// the planner's budgeted maps and the calibrated estimate for the rest at several budgets, with the
// estimate alone, and with the monopole model; each against the reference in one-third-octave
// bands at every listener (`shellsound validate scene-transfer SCENE -o DIR`; docs/validation.md,
// "The scene's sound against its cost").
#include <string>
#include <vector>

namespace shellsound {

struct SceneTransferStudyOptions {
  std::string scene_path;      // "": the built-in default scene (written into out_dir)
  std::string out_dir;
  std::vector<double> budgets = {100, 400, 1600};  // s per object, the planner's budgeted variants
  std::string preset = "draft";                    // the maps' transfer preset (the planner's)
};

// Renders every variant through one cache in out_dir/cache (a rerun, or one cut short, computes
// only what is missing: the reference's maps resume), writes out_dir/<variant>.wav,
// scene-transfer.csv and scene-transfer.png (worst band error against compute time), and returns
// the report (Markdown).
std::string run_scene_transfer_study(const SceneTransferStudyOptions& options);

// One-third-octave band levels (dB, up to a common constant) of a sound, bands centred on
// 1000·2^(k/3) Hz from 100 Hz to 8 kHz (k = -10..9), from the summed short-time power spectra.
std::vector<double> third_octave_levels(const std::vector<double>& samples, int sample_rate);
std::vector<double> third_octave_centres();

}  // namespace shellsound
