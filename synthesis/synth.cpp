#include "synthesis/synth.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>

#include "acoustics/ffat_map.h"
#include "acoustics/source_hash.h"
#include "common/atomic_file.h"
#include "common/error.h"
#include "common/log.h"
#include "modal/modal_model.h"
#include "synthesis/audio_file.h"
#include "synthesis/cubature.h"
#include "synthesis/listener_transfer.h"
#include "synthesis/modal_synthesis.h"
#include "synthesis/nonlinear_synthesis.h"
#include "synthesis/object_dynamics.h"

namespace shellsound {
namespace {

// Everything one object needs, loaded and cross-checked before any sound is computed.
struct LoadedObject {
  const SceneObject* spec = nullptr;
  ModalModel model;
  std::unique_ptr<acoustics::FfatMaps> maps;
  std::unique_ptr<CubatureRule> cubature;
  ObjectDynamics dynamics;  // oscillators, transfer, impulses (and the nonlinear remainder)
};

LoadedObject load_object(const Scene& scene, size_t index) {
  LoadedObject o;
  o.spec = &scene.objects[index];
  const SceneObject& spec = *o.spec;
  const std::string where = scene.path + ": /objects/" + std::to_string(index);
  o.model = read_modal_model(spec.modes);
  // Derived files must belong to this model (their hash is over all its modes), checked before
  // any truncation.
  const std::string hash = source_modes_sha256(o.model);
  if (!spec.ffat.empty()) {
    o.maps = std::make_unique<acoustics::FfatMaps>(acoustics::read_ffat_file(spec.ffat));
    acoustics::require_ffat_source(*o.maps, hash, spec.ffat);
    if (int(o.maps->modes.size()) != o.model.num_modes())
      throw InputError(spec.ffat + ": " + std::to_string(o.maps->modes.size()) + " maps for " +
                           std::to_string(o.model.num_modes()) + " modes",
                       "rerun shellsound transfer on " + spec.modes);
  }
  int r = spec.max_modes > 0 ? std::min(spec.max_modes, o.model.num_modes()) : o.model.num_modes();
  if (spec.nonlinear) {
    o.cubature = std::make_unique<CubatureRule>(read_cubature(spec.cubature, o.model));
    int trained = 0;
    for (int j : o.cubature->mode_index) trained += j >= 0;
    if (spec.max_modes > 0 && trained != r)
      throw InputError(where + "/max_modes: " + std::to_string(r) + " modes, but " + spec.cubature + " was trained for " +
                           std::to_string(trained),
                       "leave max_modes out, or train the cubature with --modes " + std::to_string(r));
    r = trained;
  }
  truncate_modes(o.model, r);
  if (o.maps) {
    o.maps->modes.resize(size_t(r));
    o.maps->radiation_damping.resize(size_t(r));
  }
  ObjectDynamicsOptions opt;
  opt.transfer = parse_transfer_model(spec.transfer);
  opt.sum = parse_listener_sum(scene.sum);
  opt.radiation_damping = spec.radiation_damping && o.maps;
  opt.cubature = o.cubature.get();
  std::vector<SceneImpact> impacts;
  for (size_t j = 0; j < scene.impacts.size(); ++j) {
    const SceneImpact& imp = scene.impacts[j];
    if (imp.object != spec.name) continue;
    if (imp.vertex >= o.model.mesh.num_vertices())
      throw InputError(scene.path + ": /impacts/" + std::to_string(j) + "/vertex: vertex " + std::to_string(imp.vertex) +
                           " is out of range (" + spec.modes + " has " + std::to_string(o.model.mesh.num_vertices()) +
                           " vertices)",
                       "give a 0-based vertex index below " + std::to_string(o.model.mesh.num_vertices()));
    impacts.push_back(imp);
  }
  o.dynamics = build_object_dynamics(o.model, o.maps.get(), scene.listener, double(scene.sample_rate), impacts, opt);
  return o;
}

}  // namespace

std::vector<double> render_scene(const Scene& scene, SynthReport* report) {
  const double t_start = wall_seconds();
  std::vector<LoadedObject> objects;
  for (size_t i = 0; i < scene.objects.size(); ++i) objects.push_back(load_object(scene, i));

  const int n = scene.num_samples();
  std::vector<double> out(size_t(n), 0.0);
  SynthReport rep;
  for (auto& o : objects) {
    const double t0 = wall_seconds();
    ObjectSynthReport orep;
    orep.name = o.spec->name;
    orep.transfer = o.spec->transfer;
    orep.nonlinear = o.spec->nonlinear;
    RenderStats st;
    std::vector<double> p = render_object(o.dynamics, n, &st);
    orep.modes = st.modes;
    orep.modes_silent = st.modes_silent;
    orep.derivative_coordinates = st.derivative_coordinates;
    orep.substeps = st.substeps;
    orep.input_energy = st.input_energy;
    orep.max_energy = st.max_energy;
    for (int s = 0; s < n; ++s) out[size_t(s)] += scene.gain * p[size_t(s)];
    orep.seconds = wall_seconds() - t0;
    rep.objects.push_back(orep);
  }
  for (double x : out) rep.peak_pascal = std::max(rep.peak_pascal, std::abs(x));
  rep.seconds = wall_seconds() - t_start;
  rep.audio_seconds = scene.duration;
  if (report) *report = rep;
  return out;
}

SynthReport run_synth(const std::string& scene_path, const std::string& out_wav) {
  const Scene scene = read_scene(scene_path);
  SynthReport rep;
  const std::vector<double> samples = render_scene(scene, &rep);
  write_wav(out_wav, samples, scene.sample_rate);
  return rep;
}

std::vector<std::pair<std::string, SynthReport>> run_synth_compare(const std::string& scene_path,
                                                                   const std::string& out_wav) {
  const Scene scene = read_scene(scene_path);
  std::string stem = out_wav;
  if (stem.size() > 4 && stem.substr(stem.size() - 4) == ".wav") stem.resize(stem.size() - 4);
  Scene linear = scene, monopole = scene;
  for (auto& o : linear.objects) o.nonlinear = false;
  for (auto& o : monopole.objects) o.nonlinear = false, o.transfer = "monopole", o.ffat.clear();
  const std::vector<std::pair<std::string, const Scene*>> variants = {
      {out_wav, &scene}, {stem + "_linear.wav", &linear}, {stem + "_linear_monopole.wav", &monopole}};
  // Render all three before writing any, so that a failure leaves no output.
  std::vector<std::pair<std::string, SynthReport>> reports;
  std::vector<std::vector<double>> sounds;
  for (const auto& [path, sc] : variants) {
    SynthReport rep;
    sounds.push_back(render_scene(*sc, &rep));
    reports.emplace_back(path, rep);
  }
  for (size_t i = 0; i < variants.size(); ++i) write_wav(variants[i].first, sounds[i], scene.sample_rate);
  return reports;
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

std::string describe(const SynthReport& r) {
  std::string s;
  char line[300];
  for (const auto& o : r.objects) {
    std::snprintf(line, sizeof line, "  %-12s %s, transfer %s, %d modes (%d silent), %.2f s", o.name.c_str(),
                  o.nonlinear ? "nonlinear" : "linear", o.transfer.c_str(), o.modes, o.modes_silent, o.seconds);
    s += line;
    if (o.nonlinear) {
      std::snprintf(line, sizeof line, ", %d modal-derivative coordinates, %d sub-step(s)/sample, peak energy %.3g of input %.3g",
                    o.derivative_coordinates, o.substeps, o.max_energy, o.input_energy);
      s += line;
    }
    s += "\n";
  }
  std::snprintf(line, sizeof line, "  %.3g s of audio in %.3g s (%.3g s per audio second), peak %.4g Pa\n", r.audio_seconds,
                r.seconds, r.seconds / std::max(r.audio_seconds, 1e-12), r.peak_pascal);
  s += line;
  return s;
}

}  // namespace shellsound
