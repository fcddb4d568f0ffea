#include "validation/scene_transfer_study.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "common/atomic_file.h"
#include "common/error.h"
#include "common/log.h"
#include "synthesis/audio_file.h"
#include "synthesis/scene.h"
#include "synthesis/scene_pipeline.h"
#include "synthesis/spectrogram.h"
#include "synthesis/synth.h"
#include "validation/error_time_plot.h"

namespace shellsound {
namespace {

struct Variant {
  std::string name, what;
  std::string transfer;   // effects.transfer of every v2 object
  double budget = -1;     // effects.transfer_budget (auto)
  bool monopole = false;  // the --compare monopole variant
};

struct Rendered {
  Variant variant;
  SceneResult result;
  double transfer_seconds = 0;
  std::vector<std::vector<double>> levels;  // per listener, per band (dB)
};

double energy_of(const std::vector<double>& levels_db) {
  double e = 0;
  for (double l : levels_db) e += std::pow(10.0, l / 10);
  return e;
}

}  // namespace

std::vector<double> third_octave_centres() {
  std::vector<double> c;
  for (int k = -10; k <= 9; ++k) c.push_back(1000 * std::pow(2.0, k / 3.0));
  return c;
}

std::vector<double> third_octave_levels(const std::vector<double>& samples, int sample_rate) {
  const Spectrogram s = compute_spectrogram(samples, sample_rate, 8192, 2048);
  Eigen::VectorXd bin_energy = Eigen::VectorXd::Zero(s.power_db.rows());
  for (Eigen::Index b = 0; b < s.power_db.rows(); ++b)
    for (Eigen::Index f = 0; f < s.power_db.cols(); ++f) bin_energy[b] += std::pow(10.0, double(s.power_db(b, f)) / 10);
  std::vector<double> levels;
  for (const double fc : third_octave_centres()) {
    const double lo = fc * std::pow(2.0, -1.0 / 6), hi = fc * std::pow(2.0, 1.0 / 6);
    double e = 0;
    for (Eigen::Index b = 0; b < bin_energy.size(); ++b)
      if (s.frequency(int(b)) >= lo && s.frequency(int(b)) < hi) e += bin_energy[b];
    levels.push_back(10 * std::log10(std::max(e, 1e-300)));
  }
  return levels;
}

std::string run_scene_transfer_study(const SceneTransferStudyOptions& options) {
  namespace fs = std::filesystem;
  fs::create_directories(options.out_dir);
  std::string scene_path = options.scene_path;
  if (scene_path.empty()) {
    scene_path = options.out_dir + "/default.scene.json";
    write_text_atomically(scene_path, default_scene_json());
  }
  const Scene original = read_scene(scene_path);
  std::vector<Variant> variants = {{"estimate", "(c) the calibrated estimate alone", "estimate"},
                                   {"monopole", "(d) the monopole model (Harmonic Shells' comparison)", "auto", -1, true}};
  for (const double b : options.budgets)
    variants.push_back({"budget-" + std::to_string(int(std::lround(b))),
                        "(b) maps within " + std::to_string(int(std::lround(b))) + " s per object, the estimate for the rest", "auto", b});
  variants.push_back({"reference", "(a) every mode mapped", "ffat"});

  std::vector<Rendered> runs;
  for (const Variant& v : variants) {
    Scene scene = original;
    for (SceneObject& o : scene.objects) {
      if (o.from_artifacts()) continue;
      o.effects.transfer = v.transfer;
      o.effects.transfer_budget = v.budget;
    }
    PipelineOptions po;
    po.cache_directory = options.out_dir + "/cache";
    po.settings.transfer_preset = options.preset;
    po.force_monopole = v.monopole;
    spdlog::info("scene-transfer: {} ({})", v.name, v.what);
    Rendered r;
    r.variant = v;
    r.result = run_scene(scene, po);
    for (const auto& [stage, t] : r.result.stage_seconds)
      if (stage == "transfer") r.transfer_seconds = t;
    for (const auto& ch : r.result.channels) r.levels.push_back(third_octave_levels(ch, r.result.sample_rate));
    write_wav(options.out_dir + "/" + v.name + ".wav", r.result.channels, r.result.sample_rate);
    runs.push_back(std::move(r));
  }
  const Rendered& ref = runs.back();

  // Each object's radiated energy per mode as the reference's maps give it: E_i d_i / (d_i + d_m,i).
  auto reference_share = [&](const Rendered& r, size_t object) {
    const ObjectSummary& a = ref.result.objects.at(object);
    double total = 0, carried = 0;
    std::vector<char> mapped(a.mode_impulse_energy.size(), 0);
    for (int i : r.result.objects.at(object).mapped_modes)
      if (i < int(mapped.size())) mapped[size_t(i)] = 1;
    for (size_t i = 0; i < a.mode_impulse_energy.size(); ++i) {
      const double d = a.mode_radiation_damping[i], m = a.mode_other_damping[i];
      const double e = d + m > 0 ? a.mode_impulse_energy[i] * d / (d + m) : 0;
      total += e;
      if (mapped[i]) carried += e;
    }
    return total > 0 ? carried / total : 0.0;
  };

  const std::vector<double> centres = third_octave_centres();
  std::string md = "# The scene's sound against its cost\n\nScene " + scene_path + ", maps preset " + options.preset +
                   ". Every variant against (a), every mode mapped, in one-third-octave bands from 100 Hz to 8 kHz at each "
                   "listener: the worst band error among the bands holding at least 1 % of (a)'s energy there, and the total "
                   "level's error. Time: the variant's whole run through the shared cache (the modes, drops and cubature are "
                   "computed by the first variant only), and its transfer stage.\n\n";
  md += "| variant | run (s) | transfer (s) |";
  for (size_t o = 0; o < original.objects.size(); ++o)
    md += " " + original.objects[o].name + ": maps, estimated share, share of (a)'s radiated energy |";
  for (size_t k = 0; k < ref.levels.size(); ++k)
    md += " listener " + std::to_string(k + 1) + ": worst band (dB) | total (dB) |";
  md += "\n|---|---|---|";
  for (size_t o = 0; o < original.objects.size(); ++o) md += "---|";
  for (size_t k = 0; k < ref.levels.size(); ++k) md += "---|---|";
  md += "\n";
  std::string csv = "variant,listener,band_hz,level_db,reference_db,difference_db\n";
  ErrorTimePlot plot;
  plot.title = "scene-transfer: worst one-third-octave band error against (a)";
  plot.x_label = "run time (s)";
  plot.y_label = "worst band |level error| (dB)";
  plot.target = 1.0;
  char line[400];
  for (const Rendered& r : runs) {
    std::snprintf(line, sizeof line, "| %s | %.0f | %.0f |", r.variant.what.c_str(), r.result.seconds, r.transfer_seconds);
    md += line;
    for (size_t o = 0; o < r.result.objects.size(); ++o) {
      const ObjectSummary& s = r.result.objects[o];
      std::snprintf(line, sizeof line, " %d of %d, %.1f %%, %.1f %% |", s.modes_mapped, s.modes, 100 * s.mapped_energy_share,
                    100 * reference_share(r, o));
      md += line;
    }
    for (size_t k = 0; k < r.levels.size(); ++k) {
      const double ref_total = energy_of(ref.levels[k]);
      double worst = 0;
      for (size_t b = 0; b < centres.size(); ++b) {
        const double diff = r.levels[k][b] - ref.levels[k][b];
        std::snprintf(line, sizeof line, "%s,%zu,%.1f,%.3f,%.3f,%.3f\n", r.variant.name.c_str(), k + 1, centres[b], r.levels[k][b],
                      ref.levels[k][b], diff);
        csv += line;
        if (std::pow(10.0, ref.levels[k][b] / 10) >= 0.01 * ref_total) worst = std::max(worst, std::abs(diff));
      }
      const double total = 10 * std::log10(energy_of(r.levels[k]) / ref_total);
      std::snprintf(line, sizeof line, " %.2f | %+.2f |", worst, total);
      md += line;
      if (&r != &ref) plot.points.push_back({r.result.seconds, std::max(worst, 1e-3), "listener " + std::to_string(k + 1),
                                             r.variant.monopole ? 3 : (r.variant.transfer == "estimate" ? 2 : 1)});
    }
    md += "\n";
  }
  plot.marker_names = {"", "(b) budgeted maps", "(c) estimate alone", "(d) monopole"};
  write_text_atomically(options.out_dir + "/scene-transfer.csv", csv);
  write_error_time_png(plot, options.out_dir + "/scene-transfer.png");
  md += "\n![worst band error against run time](scene-transfer.png)\n";
  return md;
}

}  // namespace shellsound
