#include "synthesis/synth.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "common/atomic_file.h"
#include "common/error.h"
#include "common/log.h"
#include "synthesis/audio_file.h"
#include "synthesis/report_page.h"
#include "synthesis/spectrogram.h"

namespace shellsound {
namespace {

using json = nlohmann::json;

std::string stem_of(const std::string& wav) {
  std::string stem = wav;
  if (stem.size() > 4 && stem.substr(stem.size() - 4) == ".wav") stem.resize(stem.size() - 4);
  return stem;
}

json plan_json(const Plan& p) {
  json steps = json::array();
  for (const auto& s : p.steps)
    steps.push_back({{"object", s.object}, {"stage", s.stage}, {"action", s.action}, {"detail", s.detail},
                     {"reason", s.reason}, {"estimated_seconds", s.estimated_seconds}});
  return {{"steps", steps}, {"estimated_seconds", p.estimated_seconds()}, {"warnings", p.warnings}};
}

json result_json(const SceneResult& r) {
  json cache = json::array();
  for (const auto& e : r.cache)
    cache.push_back({{"object", e.object}, {"stage", e.stage}, {"key", e.key}, {"path", e.path},
                     {"hit", e.hit}, {"seconds", e.seconds}, {"note", e.note}});
  json stages = json::array();
  for (const auto& [name, t] : r.stage_seconds) stages.push_back({{"stage", name}, {"seconds", t}});
  json objects = json::array();
  for (const auto& o : r.objects)
    objects.push_back({{"name", o.name}, {"kind", o.kind}, {"transfer", o.transfer}, {"transfer_reason", o.transfer_reason},
                       {"nonlinear", o.nonlinear}, {"nonlinear_reason", o.nonlinear_reason},
                       {"peak_deflection_over_thickness", o.peak_deflection_over_thickness},
                       {"modes", o.modes}, {"modes_mapped", o.modes_mapped}, {"modes_silent", o.modes_silent},
                       {"derivative_coordinates", o.derivative_coordinates}, {"substeps", o.substeps},
                       {"impacts", o.impacts}, {"contacts", o.contacts}, {"band_top_hz", o.band_top_hz},
                       {"mapped_modes", o.mapped_modes}, {"mapped_energy_share", o.mapped_energy_share},
                       {"estimate_energy_share", o.estimate_energy_share},
                       {"maps_estimated_seconds", o.maps_estimated_seconds}, {"peak_pascal", o.peak_pascal},
                       {"synthesis_seconds", o.synthesis_seconds}});
  int hits = 0;
  for (const auto& e : r.cache) hits += e.hit;
  return {{"plan", plan_json(r.plan)}, {"cache", cache}, {"cache_hits", hits},
          {"cache_misses", int(r.cache.size()) - hits}, {"stages", stages}, {"objects", objects},
          {"sample_rate", r.sample_rate}, {"channels", r.channels.size()}, {"audio_seconds", r.audio_seconds},
          {"peak_pascal", r.peak_pascal}, {"seconds", r.seconds}, {"warnings", r.warnings}};
}

std::string result_markdown(const std::string& title, const SceneResult& r) {
  std::string md = "## " + title + "\n\n### Plan\n\n| object | stage | action | detail | reason | estimate (s) |\n|---|---|---|---|---|---|\n";
  char line[2000];
  for (const auto& s : r.plan.steps) {
    std::snprintf(line, sizeof line, "| %s | %s | %s | %s | %s | %.0f |\n", s.object.c_str(), s.stage.c_str(), s.action.c_str(),
                  s.detail.c_str(), s.reason.c_str(), s.estimated_seconds);
    md += line;
  }
  md += "\n### Cache\n\n| object | stage | hit | seconds | file |\n|---|---|---|---|---|\n";
  for (const auto& e : r.cache) {
    std::snprintf(line, sizeof line, "| %s | %s | %s | %.2f | %s%s |\n", e.object.c_str(), e.stage.c_str(), e.hit ? "hit" : "miss",
                  e.seconds, e.path.c_str(), e.note.empty() ? "" : (" (" + e.note + ")").c_str());
    md += line;
  }
  md += "\n### Time per stage\n\n| stage | seconds |\n|---|---|\n";
  for (const auto& [name, t] : r.stage_seconds) {
    std::snprintf(line, sizeof line, "| %s | %.2f |\n", name.c_str(), t);
    md += line;
  }
  md += "\n### Objects\n\n" + describe(r);
  if (!r.warnings.empty()) {
    md += "\n### Warnings\n\n";
    for (const auto& w : r.warnings) md += "- " + w + "\n";
  }
  return md;
}

}  // namespace

std::vector<double> render_scene(const Scene& scene, SceneResult* result, const PipelineOptions& options) {
  SceneResult r = run_scene(scene, options);
  std::vector<double> out = r.channels.at(0);
  if (result) *result = std::move(r);
  return out;
}

Plan plan_scene(const std::string& scene_path, const SynthOptions& options) {
  const Scene scene = read_scene(scene_path);
  PipelineOptions po;
  po.cache_directory = options.cache_directory;
  po.settings = options.settings;
  po.plan_only = true;
  return run_scene(scene, po).plan;
}

SynthOutput run_synth(const std::string& scene_path, const std::string& out_wav, const SynthOptions& options) {
  const Scene scene = read_scene(scene_path);
  require_writable_output(out_wav);
  const std::string stem = stem_of(out_wav);
  SynthOutput out;
  std::vector<std::pair<std::string, PipelineOptions>> runs;
  PipelineOptions base;
  base.cache_directory = options.cache_directory;
  base.settings = options.settings;
  runs.emplace_back("scene", base);
  if (options.compare) {
    PipelineOptions lin = base, mono = base;
    lin.force_linear = true;
    mono.force_linear = mono.force_monopole = true;
    runs.emplace_back("linear", lin);
    runs.emplace_back("linear_monopole", mono);
  }
  // Render every variant before writing anything, so that a failure leaves no output.
  for (const auto& [name, po] : runs) {
    SynthVariant v;
    v.name = name;
    v.wav = name == "scene" ? out_wav : stem + "_" + name + ".wav";
    v.result = run_scene(scene, po);
    out.variants.push_back(std::move(v));
  }
  for (const auto& v : out.variants) {
    write_wav(v.wav, v.result.channels, scene.sample_rate);
    out.files.push_back(v.wav);
  }
  if (!options.extras) return out;
  std::vector<ReportEntry> entries;
  json report = {{"scene", scene_path}, {"gain", scene.gain}, {"variants", json::array()}};
  std::string md = "# shellsound synth " + scene_path + "\n\n";
  if (scene.gain != 1.0) md += "Output gain: " + std::to_string(scene.gain) + " (samples are pascals × gain).\n\n";
  // The spectrogram marks the scene's impacts and the drops' release times (a drop's contacts
  // follow its release by the fall time).
  std::vector<std::pair<double, std::string>> events;
  int scene_impacts = 0;
  for (const auto& i : scene.impacts)
    events.emplace_back(i.time, (i.source == "scene" ? "impact " + std::to_string(++scene_impacts) : i.source) + " (" +
                                    i.object + ")");
  for (size_t j = 0; j < scene.drops.size(); ++j)
    events.emplace_back(scene.drops[j].time,
                        "drop " + std::to_string(j + 1) + " (" + scene.drops[j].object + ") release");
  for (const auto& v : out.variants) {
    const std::string png = stem_of(v.wav) + ".png";
    double fmax = 0.5 * scene.sample_rate;
    for (const auto& o : v.result.objects) fmax = std::min(fmax, std::max(2000.0, 1.25 * o.band_top_hz));
    std::vector<Spectrogram> panels;
    std::vector<std::string> titles;
    for (size_t c = 0; c < v.result.channels.size(); ++c) {
      // A hop giving about as many frames as the figure's 1000 columns (64 to 512 samples), so
      // that a short sound is not drawn as a few wide blocks.
      const int hop = std::clamp(int(v.result.channels[c].size() / 1000), 64, 512);
      panels.push_back(compute_spectrogram(v.result.channels[c], scene.sample_rate, 2048, hop));
      titles.push_back("listener " + std::to_string(c + 1));
    }
    write_spectrogram_figure(panels, titles, events, png, fmax);
    out.files.push_back(png);
    json j = result_json(v.result);
    j["name"] = v.name, j["wav"] = v.wav, j["spectrogram"] = png;
    report["variants"].push_back(j);
    md += result_markdown(v.name + " (" + std::filesystem::path(v.wav).filename().string() + ")", v.result) + "\n";
    char caption[300];
    std::snprintf(caption, sizeof caption, "%s: %.3g s, %zu channel(s), peak %.4g Pa%s", v.name.c_str(), v.result.audio_seconds,
                  v.result.channels.size(), v.result.peak_pascal,
                  events.empty()        ? ""
                  : scene.drops.empty() ? "; cyan lines: the impacts"
                                        : "; cyan lines: the impacts and the drops' releases");
    entries.push_back({v.name, v.wav, png, caption});
  }
  write_text_atomically(stem + ".report.json", report.dump(2) + "\n");
  write_text_atomically(stem + ".report.md", md);
  write_report_page(stem + ".html", "shellsound: " + std::filesystem::path(scene_path).filename().string(), entries, md);
  for (const char* ext : {".report.json", ".report.md", ".html"}) out.files.push_back(stem + ext);
  return out;
}

void write_strike_scene(const ModalModel& model, const std::string& modes_file, const std::string& scene_path,
                        double duration) {
  const auto& V = model.mesh.vertices;
  const Eigen::Vector3d lo = V.colwise().minCoeff(), hi = V.colwise().maxCoeff(), mid = 0.5 * (lo + hi);
  int best = 0;
  for (int v = 1; v < V.rows(); ++v)
    if (V(v, 0) + V(v, 2) > V(best, 0) + V(best, 2)) best = v;
  Eigen::Vector3d inward = mid - Eigen::Vector3d(V.row(best));
  inward.z() = 0;
  inward = inward.norm() > 0 ? inward.normalized() : Eigen::Vector3d(-1, 0, 0);
  const Eigen::Vector3d J = 0.01 * inward, listener = mid + Eigen::Vector3d(0.5, 0, 0.1);
  char text[1024];
  std::snprintf(text, sizeof text,
                "{\n  \"sample_rate\": 44100,\n  \"duration\": %.3f,\n"
                "  \"objects\": [{\"name\": \"object\", \"modes\": \"%s\", \"transfer\": \"monopole\"}],\n"
                "  \"impacts\": [{\"object\": \"object\", \"time\": 0.05, \"vertex\": %d, "
                "\"impulse\": [%.6g, %.6g, %.6g]}],\n"
                "  \"listener\": {\"position\": [%.6g, %.6g, %.6g]}\n}\n",
                duration, modes_file.c_str(), best, J.x(), J.y(), J.z(), listener.x(), listener.y(), listener.z());
  write_atomically(scene_path, [&](const std::string& tmp) {
    std::FILE* f = std::fopen(tmp.c_str(), "w");
    if (!f || std::fputs(text, f) < 0 || std::fclose(f) != 0)
      throw InputError(scene_path + ": cannot write", "choose a writable directory");
  });
}

std::string default_scene_json() {
  // The default can (docs/theory.md §0: steel, r 0.08 m, h 0.2 m, 0.5 mm wall) struck softly then hard by a 10 mm
  // steel ball on the rim, and a ceramic bowl dropped beside it onto a hard floor; two listeners
  // (stereo) half a metre in front.
  return R"({
  "schema_version": 2,
  "sample_rate": 44100,
  "duration": 4.0,
  "objects": [
    {"name": "can", "mesh": {"generator": "can", "radius": 0.08, "height": 0.2, "triangles": 20000},
     "kind": "shell", "material": "steel", "thickness": 5e-4,
     "effects": {"nonlinear": "auto", "transfer": "auto", "band": [20, 8000], "max_modes": 240}},
    {"name": "bowl", "mesh": {"generator": "bowl", "rim_radius": 0.07, "depth": 0.05, "triangles": 4000},
     "kind": "shell", "material": "ceramic", "thickness": 3e-3, "pose": {"position": [0.35, 0, 0]},
     "effects": {"nonlinear": "auto", "transfer": "auto", "band": [20, 8000]}}
  ],
  "impacts": [
    {"object": "can", "time": 0.1, "position": [0.08, 0.0, 0.2], "direction": [-1, 0, 0], "speed": 0.3},
    {"object": "can", "time": 1.2, "position": [0.08, 0.0, 0.2], "direction": [-1, 0, 0], "speed": 6.0}
  ],
  "drops": [
    {"object": "bowl", "time": 2.4, "height": 0.12, "rotation": {"axis": [1, 0, 0], "angle_deg": 20},
     "angular_velocity": [0, 2, 0]}
  ],
  "listeners": [{"position": [0.1, -0.6, 0.25]}, {"position": [0.3, -0.6, 0.25]}]
}
)";
}

std::string describe(const SceneResult& r) {
  std::string s;
  char line[600];
  for (const auto& o : r.objects) {
    std::snprintf(line, sizeof line, "  %-10s %s, %s, transfer %s, %d modes (%d silent, %d mapped), %d impact(s), peak w/h %.3g, %.2f s\n",
                  o.name.c_str(), o.kind.c_str(), o.nonlinear ? "nonlinear" : "linear", o.transfer.c_str(), o.modes,
                  o.modes_silent, o.modes_mapped, o.impacts, o.peak_deflection_over_thickness, o.synthesis_seconds);
    s += line;
    s += "             nonlinear: " + o.nonlinear_reason + "\n             transfer: " + o.transfer_reason + "\n";
    if (o.transfer == "ffat" || o.transfer == "estimate") {
      std::snprintf(line, sizeof line,
                    "             sound: %d mode(s) through maps, %.1f %% of the estimated radiated energy; %.1f %% through the "
                    "calibrated estimate (its level error: docs/performance.md, \"The fallback against the maps\"); peak %.3g Pa\n",
                    o.modes_mapped, 100 * o.mapped_energy_share, 100 * o.estimate_energy_share, o.peak_pascal);
      s += line;
    } else {
      std::snprintf(line, sizeof line, "             sound: peak %.3g Pa\n", o.peak_pascal);
      s += line;
    }
    if (o.nonlinear) {
      std::snprintf(line, sizeof line, "             %d modal-derivative coordinates, %d sub-step(s)/sample\n",
                    o.derivative_coordinates, o.substeps);
      s += line;
    }
  }
  int hits = 0;
  for (const auto& e : r.cache) hits += e.hit;
  std::snprintf(line, sizeof line, "  cache: %d hit(s), %d miss(es)\n", hits, int(r.cache.size()) - hits);
  s += line;
  for (const auto& e : r.cache) {
    std::snprintf(line, sizeof line, "    %-10s %-9s %s %.2f s  %s%s\n", e.object.c_str(), e.stage.c_str(), e.hit ? "hit " : "miss",
                  e.seconds, e.path.c_str(), e.note.empty() ? "" : ("  (" + e.note + ")").c_str());
    s += line;
  }
  std::snprintf(line, sizeof line, "  %.3g s of audio, %zu channel(s), in %.3g s (synthesis %.3g s), peak %.4g Pa\n",
                r.audio_seconds, r.channels.size(), r.seconds, r.synthesis_seconds, r.peak_pascal);
  s += line;
  for (const auto& w : r.warnings) s += "  warning: " + w + "\n";
  return s;
}

}  // namespace shellsound
