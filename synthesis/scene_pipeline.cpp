#include "synthesis/scene_pipeline.h"

#include <Eigen/Geometry>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>

#include "acoustics/source_hash.h"
#include "acoustics/transfer.h"
#include "common/atomic_file.h"
#include "common/error.h"
#include "common/log.h"
#include "meshes/generators.h"
#include "meshes/mesh_checks.h"
#include "meshes/mesh_io.h"
#include "modal/object_modes.h"
#include "modal/material.h"
#include "synthesis/contact.h"
#include "synthesis/nonlinear/cubature.h"
#include "synthesis/drop_simulation.h"
#include "synthesis/listener_transfer.h"
#include "synthesis/nonlinear/modal_derivatives.h"
#include "synthesis/modal_synthesis.h"
#include "synthesis/object_dynamics.h"

namespace shellsound {
namespace {

using json = nlohmann::json;
constexpr double kTwoPi = 2 * M_PI;

std::string fmt(const char* f, double a) {
  char s[64];
  std::snprintf(s, sizeof s, f, a);
  return s;
}

// ---- rough cost models for the plan (measured on the 2-core machine, README "Scenes") ----
double estimate_mesh_seconds(int triangles) { return 0.2 + 6e-5 * triangles; }
// The default can (20k triangles, ~60k unknowns): 50 modes in 19 s.
double estimate_modes_seconds(int triangles, int modes, bool solid) {
  const double t = 19.0 * std::pow(std::max(triangles, 500) / 20000.0, 1.15) * std::pow(std::max(modes, 10) / 50.0, 0.6);
  return solid ? 10 * t : t;
}
// Modal derivatives (synthesis/nonlinear/modal_derivatives.h): a factorization, then per derivative vector
// four passes of the element kernel (its right-hand side) and one solve; default can (20k
// triangles, 2026-12-15, load 1.2-2): 55 vectors in a few seconds, about 2 s + 0.07 s per vector.
// The cubature stage computes them, and synthesis again (attach_nonlinear_remainder rebuilds the
// basis the rule was trained on).
double estimate_derivative_seconds(int triangles, int vectors) { return (2.0 + 0.07 * vectors) * (triangles / 20000.0); }
// Cubature: the derivatives, then training, which grows with the basis size and the point budget
// (default can, 300 points, 120 poses: basis 34 in 1.7 s, 60 in 5.1 s, 79 in 11.2 s).
double estimate_cubature_seconds(int triangles, int basis, int vectors, int points) {
  return 3.0 + estimate_derivative_seconds(triangles, vectors) +
         6e-6 * double(basis) * basis * points * std::pow(triangles / 20000.0, 0.3);
}
double estimate_map_seconds(bool closed) { return closed ? 30.0 : 120.0; }
// Linear: about 1e9 mode-samples per second (AVX2); nonlinear: the remainder's cubature costs
// about 2e-8 s per basis column and point per sample, and the cubature at tolerance 0.1 keeps about
// basis + 20 points (default can: 48 for basis 34, 83 for 60, 101 for 79), plus rebuilding the
// derivatives (estimate_derivative_seconds).
double estimate_synthesis_seconds(int modes, double audio_seconds, int channels, int sample_rate, double nonlinear_cost) {
  return channels * modes * audio_seconds * sample_rate / 1e9 + nonlinear_cost * audio_seconds * sample_rate;
}

// A cached mesh: "SSMESH01", int64 vertices, triangles, closed, the vertices (doubles), the
// triangles (int32), then the 64 hex digits of the SHA-256 of everything before them.
void write_cached_mesh(const TriMesh& m, bool closed, const std::string& path) {
  std::string bytes = "SSMESH01";
  auto put = [&](const void* p, size_t n) { bytes.append(static_cast<const char*>(p), n); };
  const std::int64_t head[3] = {m.num_vertices(), m.num_triangles(), closed ? 1 : 0};
  put(head, sizeof head);
  put(m.vertices.data(), sizeof(double) * size_t(m.vertices.size()));
  put(m.triangles.data(), sizeof(int) * size_t(m.triangles.size()));
  bytes += sha256_hex(bytes);
  write_text_atomically(path, bytes);  // the bytes as they are
}

TriMesh read_cached_mesh(const std::string& path, bool* closed) {
  std::ifstream in(path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const size_t head = 8 + 3 * sizeof(std::int64_t);
  if (bytes.size() < head + 64 || bytes.compare(0, 8, "SSMESH01") != 0)
    throw std::runtime_error(path + ": not a cached mesh");
  std::int64_t h[3];
  std::memcpy(h, bytes.data() + 8, sizeof h);
  if (h[0] < 0 || h[1] < 0 || bytes.size() != head + size_t(h[0]) * 3 * sizeof(double) + size_t(h[1]) * 3 * sizeof(int) + 64)
    throw std::runtime_error(path + ": truncated cached mesh");
  if (sha256_hex(bytes.substr(0, bytes.size() - 64)) != bytes.substr(bytes.size() - 64))
    throw std::runtime_error(path + ": cached mesh fails its checksum");
  TriMesh m;
  m.vertices.resize(Eigen::Index(h[0]), 3);
  m.triangles.resize(Eigen::Index(h[1]), 3);
  std::memcpy(m.vertices.data(), bytes.data() + head, size_t(h[0]) * 3 * sizeof(double));
  std::memcpy(m.triangles.data(), bytes.data() + head + size_t(h[0]) * 3 * sizeof(double), size_t(h[1]) * 3 * sizeof(int));
  if (m.triangles.size() && (m.triangles.minCoeff() < 0 || m.triangles.maxCoeff() >= m.num_vertices()))
    throw std::runtime_error(path + ": cached mesh has triangle indices out of range");
  *closed = h[2] != 0;
  return m;
}

// The sphere a generated shape lies in, from its parameters (the generators' placement in
// meshes/generators.cpp): centre at the middle of its extent, radius the farthest point of the
// exact surface (the mesh's vertices lie on it). Lets a listener be checked before meshing.
void generator_sphere(const SceneMesh& mesh, Eigen::Vector3d& c, double& R) {
  ShapeSpec g;
  g.shape = mesh.generator;
  for (const auto& [k, v] : mesh.parameters) set_shape_parameter(g, k, v);
  c.setZero();
  if (g.shape == "sphere" || g.shape == "icosphere" || g.shape == "disc") R = g.radius;
  else if (g.shape == "plate") R = 0.5 * std::hypot(g.a, g.b);
  else if (g.shape == "can") c.z() = 0.5 * g.height, R = std::hypot(g.radius, 0.5 * g.height);
  else if (g.shape == "bowl") c.z() = 0.5 * g.depth, R = std::hypot(g.rim_radius, 0.5 * g.depth);  // the rim is farthest
  else if (g.shape == "cymbal") c.z() = 0.5 * g.dome_height, R = std::hypot(g.radius, 0.5 * g.dome_height);
  else R = 0;
}

// Everything about one object, filled in stage by stage.
struct ObjectState {
  const SceneObject* spec = nullptr;
  int index = 0;
  std::string where;            // "/objects/i"
  Material material;
  bool shell = true;
  std::string mesh_key, modes_key;
  TriMesh surface;              // body frame, checked
  bool closed = false;
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  double bounding_radius = 0;
  double band_lo = 0, band_top = 0;
  int mode_cap = 0;
  std::shared_ptr<ModalModel> model;   // the object's modes (all computed)
  // Impacts on this object, resolved.
  struct Strike {
    double time = 0;
    int vertex = 0;
    Eigen::Vector3d J = Eigen::Vector3d::Zero();
    ContactModel contact;
    std::string source;
  };
  std::vector<Strike> strikes;
  std::optional<DropResult> drop;
  bool drops_done = false;
  bool nonlinear = false;
  std::string nonlinear_reason, transfer, transfer_reason;
  double peak_w_over_h = 0;
  std::vector<int> mapped;             // modes that get FFAT maps
  std::shared_ptr<acoustics::FfatMaps> maps;   // for `mapped` (or, v1, for all modes)
  std::shared_ptr<ModalModel> mapped_model;    // the model the maps belong to
  std::shared_ptr<CubatureRule> cubature;
  int nonlinear_modes = 0;
};

Eigen::Vector3d vertex_normal(const TriMesh& m, int v) {
  Eigen::Vector3d n = Eigen::Vector3d::Zero();
  for (int t = 0; t < m.num_triangles(); ++t)
    for (int c = 0; c < 3; ++c)
      if (m.triangles(t, c) == v) {
        const Eigen::Vector3d a = m.vertices.row(m.triangles(t, 0)), b = m.vertices.row(m.triangles(t, 1)),
                              d = m.vertices.row(m.triangles(t, 2));
        n += (b - a).cross(d - a);  // area-weighted
      }
  return n.norm() > 0 ? n.normalized() : Eigen::Vector3d(0, 0, 1);
}

json material_json(const Material& m) {
  return {{"E", m.youngs_modulus}, {"nu", m.poisson_ratio}, {"rho", m.density}, {"h", m.thickness},
          {"alpha", m.mass_damping}, {"beta", m.stiffness_damping}};
}

class Pipeline {
 public:
  Pipeline(const Scene& scene, const PipelineOptions& options)
      : scene_(scene), opt_(options), set_(options.settings),
        cache_(options.cache_directory.empty() ? default_cache_directory(scene.directory) : options.cache_directory) {}

  SceneResult run() {
    const double t0 = wall_seconds();
    stage("inputs", [&] { resolve_inputs(); });
    check_listeners_before_meshing();
    stage("meshes", [&] { for (auto& o : objects_) obtain_mesh(o); });
    validate_against_meshes();
    plan();
    result_.plan = plan_;
    if (opt_.plan_only) {
      result_.cache = cache_.events();
      result_.seconds = wall_seconds() - t0;
      return std::move(result_);
    }
    stage("modes", [&] { for (auto& o : objects_) obtain_modes(o); });
    stage("drops", [&] { for (auto& o : objects_) simulate_drops(o); });
    stage("impacts", [&] { for (auto& o : objects_) resolve_strikes(o), decide_effects(o); });
    stage("cubature", [&] { for (auto& o : objects_) obtain_cubature(o); });
    stage("transfer", [&] { for (auto& o : objects_) obtain_maps(o); });
    stage("synthesis", [&] { synthesize(); });
    result_.cache = cache_.events();
    result_.seconds = wall_seconds() - t0;
    return std::move(result_);
  }

 private:
  template <class F>
  void stage(const std::string& name, F&& f) {
    const double t = wall_seconds();
    f();
    result_.stage_seconds.emplace_back(name, wall_seconds() - t);
  }

  [[noreturn]] void fail(const std::string& path, const std::string& problem, const std::string& fix) const {
    throw InputError(scene_.path + ": " + path + ": " + problem, fix);
  }

  // ---- inputs: materials, keys of the mesh sources (fast, no computation) ----
  void resolve_inputs() {
    for (size_t i = 0; i < scene_.objects.size(); ++i) {
      ObjectState o;
      o.spec = &scene_.objects[i];
      o.index = int(i);
      o.where = "/objects/" + std::to_string(i);
      const SceneObject& s = *o.spec;
      o.shell = s.kind == "shell";
      if (s.from_artifacts()) {
        load_v1_artifacts(o);
      } else {
        try {
          o.material = object_material(s.material, s.thickness, o.shell);
        } catch (const InputError& e) {
          fail(o.where + "/material", e.problem(), e.fix());
        }
        json src;
        if (!s.mesh.file.empty()) {
          src = {{"file_sha256", file_sha256(s.mesh.file)}, {"units", s.mesh.units}};
        } else {
          src = {{"generator", s.mesh.generator}};
          for (const auto& [k, v] : s.mesh.parameters) src[k] = v;
        }
        o.mesh_key = artifact_key("mesh", src);
      }
      const double nyquist = 0.5 * scene_.sample_rate;
      o.band_lo = s.effects.band_lo;
      o.band_top = s.effects.band_hi > 0 ? std::min(s.effects.band_hi, nyquist) : nyquist;
      o.mode_cap = s.effects.max_modes > 0 ? s.effects.max_modes : set_.mode_cap;
      objects_.push_back(std::move(o));
    }
  }

  // v1 objects: the artifacts the scene names, checked against each other (hashes over all the
  // modes) before the modes are cut to max_modes or to the cubature's.
  void load_v1_artifacts(ObjectState& o) {
    const SceneObject& s = *o.spec;
    o.model = std::make_shared<ModalModel>(read_modal_model(s.modes));
    o.material = o.model->material;
    o.shell = o.model->kind == "shell";
    const std::string hash = source_modes_sha256(*o.model);
    if (!s.ffat.empty()) {
      o.maps = std::make_shared<acoustics::FfatMaps>(acoustics::read_ffat_file(s.ffat));
      acoustics::require_ffat_source(*o.maps, hash, s.ffat);
      if (int(o.maps->modes.size()) != o.model->num_modes())
        throw InputError(s.ffat + ": " + std::to_string(o.maps->modes.size()) + " maps for " +
                             std::to_string(o.model->num_modes()) + " modes",
                         "rerun shellsound transfer on " + s.modes);
    }
    int r = s.max_modes > 0 ? std::min(s.max_modes, o.model->num_modes()) : o.model->num_modes();
    if (s.nonlinear) {
      o.cubature = std::make_shared<CubatureRule>(read_cubature(s.cubature, *o.model));
      int trained = 0;
      for (int j : o.cubature->mode_index) trained += j >= 0;
      if (s.max_modes > 0 && trained != r)
        fail(o.where + "/max_modes", std::to_string(r) + " modes, but " + s.cubature + " was trained for " + std::to_string(trained),
             "leave max_modes out, or train the cubature with --modes " + std::to_string(r));
      r = trained;
      o.nonlinear_modes = trained;
    }
    truncate_modes(*o.model, r);
    if (o.maps) {
      o.maps->modes.resize(size_t(r));
      o.maps->radiation_damping.resize(size_t(r));
      o.mapped_model = o.model;
    }
  }

  // ---- meshes (cached; cheap, so they are obtained before planning and validation) ----
  void obtain_mesh(ObjectState& o) {
    const SceneObject& s = *o.spec;
    if (s.from_artifacts()) {
      o.surface = o.model->mesh;
      o.closed = o.model->closed;
    } else {
      auto prepare = [&](TriMesh m, const std::string& source, bool apply_units) {
        ObjectModesOptions check;
        check.source = source;
        if (apply_units && !s.mesh.units.empty()) check.units = parse_length_unit(s.mesh.units);
        if (!apply_units) check.units = LengthUnit::m;
        try {
          const MeshReport rep = prepare_object_mesh(m, check);
          o.closed = rep.closed;
        } catch (const InputError& e) {
          fail(o.where + "/mesh", e.problem(), e.fix());
        }
        return m;
      };
      // The cache holds the checked mesh in a small binary file (SHA-256 of its payload inside):
      // read back in milliseconds, without checking it again.
      std::function<TriMesh(const std::string&)> load = [&](const std::string& p) { return read_cached_mesh(p, &o.closed); };
      std::function<TriMesh()> compute = [&]() {
        if (!s.mesh.file.empty()) return prepare(read_mesh(s.mesh.file), s.mesh.file, true);
        ShapeSpec spec;
        spec.shape = s.mesh.generator;
        for (const auto& [k, v] : s.mesh.parameters) set_shape_parameter(spec, k, v);
        return prepare(make_shape(spec), s.mesh.generator + " generator", false);
      };
      std::function<void(const TriMesh&, const std::string&)> store = [&](const TriMesh& m, const std::string& p) {
        write_cached_mesh(m, o.closed, p);
      };
      // A mesh file is read and checked in place (its bytes are in the key); generated meshes are cached.
      o.surface = s.mesh.file.empty() ? cache_.get<TriMesh>(s.name, "mesh", o.mesh_key, "mesh.bin", load, compute, store) : compute();
    }
    // The sphere FFAT maps are valid outside (the transfer's, meshes/tri_mesh.h).
    const BoundingSphere sphere = bounding_sphere(o.surface);
    o.center = sphere.center;
    o.bounding_radius = sphere.radius;
  }

  // Generated objects: the listener against the exact shape's sphere, before any meshing.
  void check_listeners_before_meshing() {
    for (auto& o : objects_) {
      if (o.spec->from_artifacts() || o.spec->mesh.generator.empty()) continue;
      generator_sphere(o.spec->mesh, o.center, o.bounding_radius);
      check_listeners(o);
    }
  }

  void check_listeners(const ObjectState& o) const {
    for (size_t k = 0; k < scene_.listeners.size(); ++k) {
      const Eigen::Vector3d x = o.spec->pose.to_body(scene_.listeners[k]);
      const double d = (x - o.center).norm();
      if (d > o.bounding_radius) continue;
      const Eigen::Vector3d c = o.spec->pose.rotation * o.center + o.spec->pose.position;
      char s[400];
      std::snprintf(s, sizeof s,
                    "the listener is inside object '%s''s map sphere (centre (%.4g, %.4g, %.4g) m, radius %.4g m): "
                    "%.4g m from the centre",
                    o.spec->name.c_str(), c.x(), c.y(), c.z(), o.bounding_radius, d);
      fail("/listeners/" + std::to_string(k) + "/position", s,
           "move the listener farther than " + fmt("%.4g", o.bounding_radius) + " m from that centre");
    }
  }

  void validate_against_meshes() {
    for (size_t j = 0; j < scene_.impacts.size(); ++j) {
      const SceneImpact& imp = scene_.impacts[j];
      const ObjectState& o = objects_[size_t(scene_.object_index(imp.object))];
      const int nv = o.spec->from_artifacts() ? o.model->mesh.num_vertices() : o.surface.num_vertices();
      if (!imp.has_position && imp.vertex >= nv)
        fail("/impacts/" + std::to_string(j) + "/vertex",
             "vertex " + std::to_string(imp.vertex) + " is out of range (object '" + imp.object + "' has " +
                 std::to_string(nv) + " vertices)",
             "give a 0-based vertex index below " + std::to_string(nv) + ", or a body-frame \"position\"");
    }
    // The mesh's own sphere (the one FFAT maps are valid outside), for every object with maps.
    for (const auto& o : objects_)
      if (o.spec->from_artifacts() ? !o.spec->ffat.empty() : true) check_listeners(o);
  }

  // ---- the plan: what the cache holds and what must be computed ----
  void plan() {
    for (auto& o : objects_) {
      const SceneObject& s = *o.spec;
      const int tris = o.surface.num_triangles();
      if (s.from_artifacts()) {
        plan_.steps.push_back({s.name, "modes", "use", s.modes, "the scene names precomputed modes", 0});
      } else {
        // Meshes are cheap and obtained before planning (validation needs them): say which were made now.
        bool mesh_hit = true;
        for (const auto& e : cache_.events())
          if (e.object == s.name && e.stage == "mesh") mesh_hit = e.hit;
        plan_.steps.push_back({s.name, "mesh", mesh_hit ? "cached" : "computed",
                               std::to_string(tris) + " triangles, " + (o.closed ? "closed" : "open"),
                               s.mesh.file.empty() ? "generator " + s.mesh.generator : "file " + s.mesh.file,
                               mesh_hit ? 0 : estimate_mesh_seconds(tris)});
        o.modes_key = modes_key(o);
        const bool cached = cache_.contains("modes", o.modes_key, "modes.h5");
        const std::string detail = "modes below " + fmt("%.0f", o.band_top) + " Hz, at most " + std::to_string(o.mode_cap) +
                                   (o.shell ? " (thin shell, mid-edge bending)" : " (solid, P2 tetrahedra)");
        std::string reason = s.effects.band_hi > 0 ? "the object's band tops at " + fmt("%.0f", s.effects.band_hi) + " Hz"
                                                   : "no band given: up to Nyquist";
        reason += s.effects.max_modes > 0 ? "; effects.max_modes" : "; the planner's mode cap " + std::to_string(set_.mode_cap);
        plan_.steps.push_back({s.name, "modes", cached ? "cached" : "compute", detail, reason,
                               cached ? 0 : estimate_modes_seconds(tris, o.mode_cap, !o.shell)});
        if (cached) load_cached_modes(o);
      }
      for (size_t j = 0; j < scene_.drops.size(); ++j)
        if (scene_.drops[j].object == s.name) {
          const bool cached = (o.model || !o.mesh_key.empty()) && o.shell &&
                              cache_.contains("drop", drop_key(o, j), "drop.json");
          plan_.steps.push_back({s.name, "drop", cached ? "cached" : "compute",
                                 "Bullet, from " + fmt("%.3g", scene_.drops[j].height) + " m",
                                 "the scene drops it: contacts become impacts", cached ? 0 : 0.5 + 0.1 * scene_.duration});
        }
      // Effects that depend on the modes (and impacts) are decided now when the modes are cached.
      // Effects that depend on the impacts are decided now when the modes (and the drop) are cached.
      const bool know_modes = o.model != nullptr;
      bool know_impacts = !has_drop(s.name);
      if (know_modes && !know_impacts && o.shell) {
        know_impacts = true;
        for (size_t j = 0; j < scene_.drops.size(); ++j)
          if (scene_.drops[j].object == s.name) know_impacts &= cache_.contains("drop", drop_key(o, j), "drop.json");
        if (know_impacts) simulate_drops(o);  // loads the cached drop
      }
      if (know_modes && know_impacts) {
        resolve_strikes(o);
        decide_effects(o);
      } else {
        decide_effects_before_modes(o);
      }
      plan_nonlinear_and_transfer(o, know_modes && know_impacts);
    }
    double audio_modes = 0;
    for (const auto& o : objects_) audio_modes += o.model ? o.model->num_modes() : o.mode_cap;
    double nonlinear_cost = 0, rebuild_seconds = 0;  // s per sample; s
    for (const auto& o : objects_)
      if (o.nonlinear) {
        const int vectors = set_.derivative_sources * (set_.derivative_sources + 1) / 2, basis = set_.nonlinear_modes + vectors;
        nonlinear_cost += 2e-8 * basis * std::min(set_.cubature_max_points, basis + 20);
        rebuild_seconds += estimate_derivative_seconds(o.surface.num_triangles(), vectors);
      }
    plan_.steps.push_back({"", "synthesis", "compute",
                           std::to_string(scene_.listeners.size()) + " listener(s), " + fmt("%.3g", scene_.duration) + " s at " +
                               std::to_string(scene_.sample_rate) + " Hz",
                           "the sound is always rendered (it depends on the listener)",
                           rebuild_seconds + estimate_synthesis_seconds(int(audio_modes), scene_.duration,
                                                                        int(scene_.listeners.size()), scene_.sample_rate,
                                                                        nonlinear_cost)});
  }

  bool has_drop(const std::string& name) const {
    for (const auto& d : scene_.drops)
      if (d.object == name) return true;
    return false;
  }

  std::string modes_key(const ObjectState& o) const {
    return artifact_key("modes", {{"mesh", o.mesh_key}, {"material", material_json(o.material)}, {"kind", o.spec->kind},
                                  {"fmax_hz", o.band_top}, {"max_modes", o.mode_cap}, {"bending", "midedge"},
                                  {"mass", "lumped"}, {"fe_degree", o.shell ? 0 : 2}});
  }

  void load_cached_modes(ObjectState& o) {
    try {
      o.model = std::make_shared<ModalModel>(read_modal_model(cache_.path("modes", o.modes_key, "modes.h5")));
    } catch (const std::exception&) {
      o.model.reset();  // unreadable: obtain_modes recomputes and replaces it
    }
  }

  void decide_effects_before_modes(ObjectState& o) {
    const SceneObject& s = *o.spec;
    if (s.effects.nonlinear == "auto" && !opt_.force_linear) {
      if (!o.shell) {
        o.nonlinear = false;
        o.nonlinear_reason = "solids are synthesized linearly";
        return;
      }
      // Infinite-plate drive point: the velocity jumps by J Y with the real mobility
      // Y = 1 / (8 √(D ρh)), so the displacement under an impulse steps to w = J / (8 √(D ρh)).
      const Material& m = o.material;
      const double h = m.thickness, D = m.youngs_modulus * h * h * h / (12 * (1 - m.poisson_ratio * m.poisson_ratio));
      double w = 0;
      for (const auto& imp : scene_.impacts)
        if (imp.object == s.name) w = std::max(w, estimated_impulse(o, imp) / (8 * std::sqrt(D * m.density * h)));
      o.peak_w_over_h = w / h;
      o.nonlinear = o.peak_w_over_h >= set_.nonlinear_threshold;
      o.nonlinear_reason = "estimated peak deflection " + fmt("%.3g", o.peak_w_over_h) + " h (infinite-plate estimate" +
                           (has_drop(s.name) ? "; the drop's impacts are not known yet" : "") + ") " +
                           (o.nonlinear ? ">= " : "< ") + fmt("%.2g", set_.nonlinear_threshold) + " h";
    }
  }

  // J of a scene impact before the modes are known (speed-based impacts through the contact).
  double estimated_impulse(const ObjectState& o, const SceneImpact& imp) const {
    if (imp.has_impulse_vector || (imp.impulse_magnitude == 0 && imp.speed == 0)) return imp.impulse.norm();
    if (imp.impulse_magnitude > 0) return imp.impulse_magnitude;
    const Material ball = load_material(imp.impactor.material);
    const double mass = imp.impactor.mass > 0 ? imp.impactor.mass : ball.density * 4.0 / 3.0 * M_PI * std::pow(imp.impactor.radius, 3);
    return ball_contact(mass, imp.impactor.radius, ball, o.material, o.shell ? o.material.thickness : 0.0, imp.speed).impulse;
  }

  void plan_nonlinear_and_transfer(ObjectState& o, bool decided) {
    const SceneObject& s = *o.spec;
    const int tris = o.surface.num_triangles();
    // Nonlinearity.
    std::string nl_action = o.nonlinear ? "compute" : "skip";
    std::string nl_reason;
    if (opt_.force_linear) nl_reason = "--compare variant: linear";
    else if (s.effects.nonlinear == "on") nl_reason = "effects.nonlinear is \"on\"";
    else if (s.effects.nonlinear == "off") nl_reason = "effects.nonlinear is \"off\"";
    else nl_reason = o.nonlinear_reason + (decided ? "" : " (decided again once the modes and impacts are known)");
    if (s.effects.nonlinear == "on" && !opt_.force_linear) o.nonlinear = true;
    if (s.from_artifacts()) {
      plan_.steps.push_back({s.name, "nonlinear", o.nonlinear ? "use" : "skip",
                             o.nonlinear ? s.cubature : "linear modal synthesis", nl_reason, 0});
    } else {
      const int r = std::min(set_.nonlinear_modes, o.model ? o.model->num_modes() : o.mode_cap);
      const int basis = r + set_.derivative_sources * (set_.derivative_sources + 1) / 2;
      std::string key;
      bool cached = false;
      if (o.model) {
        key = cubature_key(o, r);
        cached = cache_.contains("cubature", key, "cubature.h5");
      }
      plan_.steps.push_back({s.name, "cubature", o.nonlinear ? (cached ? "cached" : "compute") : "skip",
                             o.nonlinear ? std::to_string(r) + " modes + " +
                                               std::to_string(basis - r) + " modal derivatives, at most " +
                                               std::to_string(set_.cubature_max_points) + " points"
                                         : "linear modal synthesis",
                             nl_reason,
                             o.nonlinear && !cached ? estimate_cubature_seconds(tris, basis, basis - r, set_.cubature_max_points) : 0});
    }
    // Transfer.
    decide_transfer(o);
    if (s.from_artifacts()) {
      plan_.steps.push_back({s.name, "transfer", "use", o.transfer == "ffat" ? s.ffat : o.transfer, o.transfer_reason, 0});
      return;
    }
    if (o.transfer != "ffat") {
      plan_.steps.push_back({s.name, "transfer", "skip", o.transfer + " model", o.transfer_reason, 0});
      return;
    }
    const int n_maps = decided ? int(o.mapped.size()) : (o.model ? o.model->num_modes() : o.mode_cap);
    bool cached = false;
    if (decided) cached = cache_.contains("ffat", ffat_key(o), "ffat.h5");
    plan_.steps.push_back({s.name, "transfer", cached ? "cached" : "compute",
                           "FFAT maps (preset " + set_.transfer_preset + ") for " + std::to_string(n_maps) + " modes" +
                               (decided ? "" : " at most (the modes excited within " + fmt("%.0f", -set_.excitation_db) +
                                                   " dB of the strongest: decided once the modes exist)"),
                           o.transfer_reason, cached ? 0 : n_maps * estimate_map_seconds(o.closed)});
  }

  void decide_transfer(ObjectState& o) {
    const SceneObject& s = *o.spec;
    if (opt_.force_monopole) {
      o.transfer = "monopole", o.transfer_reason = "--compare variant: monopole";
      return;
    }
    if (s.from_artifacts()) {
      o.transfer = !s.transfer.empty() ? s.transfer : (s.ffat.empty() ? "monopole" : "ffat");
      o.transfer_reason = "the scene names the transfer model" + std::string(s.ffat.empty() ? "" : " and its maps");
      return;
    }
    if (s.effects.transfer != "auto") {
      o.transfer = s.effects.transfer;
      o.transfer_reason = "effects.transfer is \"" + s.effects.transfer + "\"";
      return;
    }
    const int n = o.model ? int(o.mapped.empty() ? o.model->num_modes() : o.mapped.size()) : o.mode_cap;
    const double est = n * estimate_map_seconds(o.closed);
    if (!o.closed) {
      o.transfer = "monopole";
      o.transfer_reason = "auto: an open shell's FFAT maps (a two-sided screen, validated on the oscillating disk) "
                          "cost 15-150 s per mode on the default can, rising with frequency, and the planner has no "
                          "per-frequency cost model for them yet (README, \"Acoustic transfer\"); ask for "
                          "\"transfer\": \"ffat\" to compute them. The monopole model is Harmonic Shells' comparison "
                          "model: its level is one arbitrary constant";
    } else if (est > set_.transfer_budget_s) {
      o.transfer = "monopole";
      o.transfer_reason = "auto: maps estimated at " + fmt("%.0f", est) + " s, over the " +
                          fmt("%.0f", set_.transfer_budget_s) + " s budget (the monopole model's level is one arbitrary constant)";
    } else {
      o.transfer = "ffat";
      o.transfer_reason = "auto: a closed object, maps estimated at " + fmt("%.0f", est) + " s";
    }
  }

  // ---- modes ----
  void obtain_modes(ObjectState& o) {
    const SceneObject& s = *o.spec;
    if (s.from_artifacts()) return;
    o.modes_key = modes_key(o);
    std::function<std::shared_ptr<ModalModel>(const std::string&)> load = [](const std::string& p) {
      return std::make_shared<ModalModel>(read_modal_model(p));
    };
    std::function<std::shared_ptr<ModalModel>()> compute = [&]() {
      EigenSolveOptions solve;
      solve.fmax_hz = o.band_top;
      solve.max_modes = o.mode_cap;
      solve.seed = seed_from_key(o.modes_key);
      spdlog::info("{}: modes below {:.0f} Hz (at most {})", s.name, o.band_top, o.mode_cap);
      if (!o.shell && !o.closed)
        fail(o.where + "/kind", "a solid needs a closed surface", "close the mesh, or use kind \"shell\"");
      ObjectModesOptions opt;
      opt.solid = !o.shell;
      opt.source = s.name;
      opt.solve = solve;
      return std::make_shared<ModalModel>(compute_object_modes(o.surface, o.closed, o.material, opt));
    };
    std::function<void(const std::shared_ptr<ModalModel>&, const std::string&)> store =
        [](const std::shared_ptr<ModalModel>& m, const std::string& p) { write_modal_model(*m, p); };
    try {
      o.model = cache_.get<std::shared_ptr<ModalModel>>(s.name, "modes", o.modes_key, "modes.h5", load, compute, store);
    } catch (const InputError& e) {
      if (std::string(e.problem()).find("no elastic mode below") != std::string::npos)
        fail(o.where, "object '" + s.name + "' has no elastic mode below " + fmt("%.0f", o.band_top) +
                          " Hz (its lowest rings above the band and Nyquist)",
             "raise effects.band's top or the sample rate, or check the object's size, units and material");
      fail(o.where, "object '" + s.name + "': " + e.problem(), e.fix());
    }
    if (o.model->num_modes() >= o.mode_cap)
      result_.warnings.push_back(s.name + ": the mode cap (" + std::to_string(o.mode_cap) + ") ends the modes at " +
                                 fmt("%.0f", o.model->frequency_hz(o.model->num_modes() - 1)) + " Hz, below the band's top " +
                                 fmt("%.0f", o.band_top) + " Hz (raise effects.max_modes for more)");
  }

  // ---- drops ----
  // The drop's key: the object's shape and material, everything about the drop, the window.
  std::string drop_key(const ObjectState& o, size_t j) const {
    const SceneDrop& d = scene_.drops[j];
    auto mat = [](const Eigen::Matrix3d& R) { return std::vector<double>(R.data(), R.data() + 9); };
    auto vec = [](const Eigen::Vector3d& v) { return std::vector<double>{v.x(), v.y(), v.z()}; };
    return artifact_key("drop", {{"mesh", o.mesh_key.empty() ? source_modes_sha256(*o.model) : o.mesh_key},
                                 {"material", material_json(o.material)}, {"height", d.height},
                                 {"rotation", mat(o.spec->pose.rotation * d.rotation)}, {"velocity", vec(d.velocity)},
                                 {"angular_velocity", vec(d.angular_velocity)}, {"restitution", d.restitution},
                                 {"friction", d.friction}, {"release", d.time}, {"window", scene_.duration - d.time}});
  }

  static json drop_json(const DropResult& r) {
    auto vec = [](const Eigen::Vector3d& v) { return std::vector<double>{v.x(), v.y(), v.z()}; };
    json impacts = json::array(), poses = json::array();
    for (const auto& i : r.impacts)
      impacts.push_back({{"time", i.time}, {"vertex", i.vertex}, {"impulse_body", vec(i.impulse_body)},
                         {"impulse_world", vec(i.impulse_world)}, {"point_world", vec(i.point_world)},
                         {"approach_speed", i.approach_speed}});
    for (const auto& p : r.poses)
      poses.push_back({{"time", p.time}, {"rotation", std::vector<double>(p.rotation.data(), p.rotation.data() + 9)},
                       {"translation", vec(p.translation)}});
    return {{"impacts", impacts}, {"poses", poses}, {"contact_impulse", vec(r.contact_impulse)},
            {"gravity_impulse", vec(r.gravity_impulse)}, {"momentum_change", vec(r.momentum_change)},
            {"contact_angular_impulse", vec(r.contact_angular_impulse)},
            {"angular_momentum_change", vec(r.angular_momentum_change)}, {"raw_contacts", r.raw_contacts},
            {"merged", r.merged}, {"resting_dropped", r.resting_dropped}, {"steps", r.steps}};
  }

  static DropResult drop_from_json(const json& j) {
    auto vec = [](const json& a) { return Eigen::Vector3d(a.at(0).get<double>(), a.at(1).get<double>(), a.at(2).get<double>()); };
    DropResult r;
    for (const auto& i : j.at("impacts"))
      r.impacts.push_back({i.at("time").get<double>(), i.at("vertex").get<int>(), vec(i.at("impulse_body")),
                           vec(i.at("impulse_world")), vec(i.at("point_world")), i.at("approach_speed").get<double>()});
    for (const auto& p : j.at("poses")) {
      BodyPose b;
      b.time = p.at("time").get<double>();
      const std::vector<double> R = p.at("rotation").get<std::vector<double>>();
      if (R.size() != 9) throw std::runtime_error("a pose's rotation is not 3x3");
      b.rotation = Eigen::Map<const Eigen::Matrix3d>(R.data());
      b.translation = vec(p.at("translation"));
      r.poses.push_back(b);
    }
    r.contact_impulse = vec(j.at("contact_impulse"));
    r.gravity_impulse = vec(j.at("gravity_impulse"));
    r.momentum_change = vec(j.at("momentum_change"));
    r.contact_angular_impulse = vec(j.at("contact_angular_impulse"));
    r.angular_momentum_change = vec(j.at("angular_momentum_change"));
    r.raw_contacts = j.at("raw_contacts").get<int>();
    r.merged = j.at("merged").get<int>();
    r.resting_dropped = j.at("resting_dropped").get<int>();
    r.steps = j.at("steps").get<int>();
    return r;
  }

  // ---- drops (Bullet; cached like every other precomputation) ----
  void simulate_drops(ObjectState& o) {
    if (o.drops_done) return;
    o.drops_done = true;
    for (size_t j = 0; j < scene_.drops.size(); ++j) {
      const SceneDrop& d = scene_.drops[j];
      if (d.object != o.spec->name) continue;
      if (!o.shell) fail("/drops/" + std::to_string(j), "drops of solids are not supported yet", "drop a shell object");
      const std::string key = drop_key(o, j);
      std::function<std::shared_ptr<DropResult>(const std::string&)> load = [](const std::string& p) {
        std::ifstream in(p);
        if (!in) throw std::runtime_error(p + ": cannot read");
        return std::make_shared<DropResult>(drop_from_json(json::parse(in)));
      };
      std::function<std::shared_ptr<DropResult>()> compute = [&]() {
        const RigidBodyInertia inertia = shell_inertia(o.surface, o.material.density * o.material.thickness);
        DropSpec spec;
        spec.height = d.height;
        spec.orientation = o.spec->pose.rotation * d.rotation;
        spec.velocity = d.velocity;
        spec.angular_velocity = d.angular_velocity;
        spec.release_time = d.time;
        spec.restitution = d.restitution;
        spec.friction = d.friction;
        spec.seed = seed_from_key(key);
        return std::make_shared<DropResult>(simulate_drop(o.surface, inertia, spec, scene_.duration - d.time, 1.0 / 200));
      };
      std::function<void(const std::shared_ptr<DropResult>&, const std::string&)> store =
          [](const std::shared_ptr<DropResult>& r, const std::string& p) {
            write_text_atomically(p, drop_json(*r).dump());  // doubles round-trip exactly
          };
      const std::shared_ptr<DropResult> r = cache_.get<std::shared_ptr<DropResult>>(o.spec->name, "drop", key, "drop.json", load, compute, store);
      o.drop = *r;
      result_.warnings.push_back(o.spec->name + ": the drop gave " + std::to_string(r->impacts.size()) + " impacts from " +
                                 std::to_string(r->raw_contacts) + " contacts (" + std::to_string(r->resting_dropped) +
                                 " resting contacts dropped, " + std::to_string(r->merged) + " merged)");
    }
  }

  // ---- impacts: vertex, impulse vector, contact model ----
  void resolve_strikes(ObjectState& o) {
    if (!o.strikes.empty()) return;
    const ModalModel& model = *o.model;
    for (size_t j = 0; j < scene_.impacts.size(); ++j) {
      const SceneImpact& imp = scene_.impacts[j];
      if (imp.object != o.spec->name) continue;
      ObjectState::Strike st;
      st.source = "impact " + std::to_string(j);
      st.vertex = imp.has_position ? nearest_vertex(model.mesh, imp.position)
                                   : (o.shell || o.spec->from_artifacts()
                                          ? imp.vertex
                                          : nearest_vertex(model.mesh, o.surface.vertices.row(imp.vertex)));
      const Eigen::Vector3d dir = imp.has_direction ? imp.direction : Eigen::Vector3d(-vertex_normal(model.mesh, st.vertex));
      const bool ideal_default = o.spec->from_artifacts() && imp.speed == 0;
      const double h = o.shell ? model.material.thickness : 0.0;
      // A vector impulse (also when the impact was built in code with only `impulse` set).
      const bool vector_given = imp.has_impulse_vector || (imp.impulse_magnitude == 0 && imp.speed == 0);
      double J = vector_given ? imp.impulse.norm() : imp.impulse_magnitude;
      const Material ball = load_material(imp.impactor.material);
      const double mass =
          imp.impactor.mass > 0 ? imp.impactor.mass : ball.density * 4.0 / 3.0 * M_PI * std::pow(imp.impactor.radius, 3);
      if (imp.speed > 0) {
        st.contact = ball_contact(mass, imp.impactor.radius, ball, model.material, h, imp.speed);
        J = st.contact.impulse;
      } else if (imp.contact_duration >= 0) {
        st.contact = half_sine_contact(J, imp.contact_duration);
      } else if (ideal_default || !(J > 0)) {
        st.contact = half_sine_contact(J, 0.0);  // v1: ideal impulses
      } else {
        st.contact = ball_contact_for_impulse(mass, imp.impactor.radius, ball, model.material, h, J);
      }
      st.J = vector_given ? imp.impulse : Eigen::Vector3d(J * dir);
      st.time = imp.time;
      o.strikes.push_back(st);
    }
    if (o.drop) {
      for (const auto& di : o.drop->impacts) {
        ObjectState::Strike st;
        st.source = "drop";
        st.vertex = di.vertex;
        st.J = di.impulse_body;
        st.time = di.time;
        // A ground contact: the object (mass M ≫ nothing) meets a rigid floor; Hertz between the
        // object's material and a steel floor at the approach speed, with the shell's yield.
        const Material floor = load_material("steel");
        st.contact = ball_contact_for_impulse(std::max(1e-6, di.impulse_world.norm() / std::max(di.approach_speed, 1e-3) / 2),
                                              0.01, floor, model.material, o.shell ? model.material.thickness : 0.0,
                                              di.impulse_world.norm());
        if (st.J.norm() > 0) o.strikes.push_back(st);
      }
      std::sort(o.strikes.begin(), o.strikes.end(), [](const auto& a, const auto& b) { return a.time < b.time; });
    }
  }

  std::vector<ModalImpulse> modal_impulses(const ObjectState& o, const ModalModel& model) const {
    std::vector<ModalImpulse> out;
    for (const auto& st : o.strikes) {
      ModalImpulse m = modal_impulse(model, st.vertex, st.J, st.time + st.contact.centroid);
      for (int i = 0; i < model.num_modes(); ++i) m.modal[i] *= st.contact.spectrum(std::sqrt(std::max(model.eigenvalues[i], 0.0)));
      out.push_back(m);
    }
    return out;
  }

  // Peak |u| at each struck vertex under its impact alone, from the linear modal response
  //   u(t) = Σ_i φ_i(v) J_i S(ω_i) e^{−d_i t/2} sin(ω_d,i t) / ω_d,i,
  // sampled at 32 points per period of the highest mode (a sampled sinusoid's peak is then within
  // 1 − cos(π/32) = 0.5 %) over 20 periods of the lowest, at least 50 ms (modes beat: the
  // largest excursion is rarely in the first period).
  double peak_deflection(const ObjectState& o) const {
    const ModalModel& m = *o.model;
    if (m.num_modes() == 0) return 0;
    const Eigen::VectorXd d = modal_damping(m, nullptr, false);
    const double w_lo = std::sqrt(std::max(m.eigenvalues[0], 1e-12)), w_hi = std::sqrt(std::max(m.eigenvalues.maxCoeff(), 1e-12));
    const double dt = kTwoPi / w_hi / 32, T = std::min(0.5, std::max(0.05, 20 * kTwoPi / w_lo));
    const int steps = int(std::min(4e5, std::ceil(T / dt)));
    double peak = 0;
    for (const auto& st : o.strikes) {
      std::vector<Eigen::Vector3d> a;  // per mode: φ_i(v) J_i S / ω_d
      std::vector<double> wd, half_d;
      for (int i = 0; i < m.num_modes(); ++i) {
        const double w = std::sqrt(std::max(m.eigenvalues[i], 0.0)), disc = w * w - 0.25 * d[i] * d[i];
        if (disc <= 0) continue;
        const Eigen::Vector3d phi = m.shapes[size_t(i)].row(st.vertex).transpose();
        const double Ji = phi.dot(st.J) * st.contact.spectrum(w);
        wd.push_back(std::sqrt(disc));
        half_d.push_back(0.5 * d[i]);
        a.push_back(phi * Ji / wd.back());
      }
      for (int k = 1; k <= steps; ++k) {
        const double t = k * dt;
        Eigen::Vector3d u = Eigen::Vector3d::Zero();
        for (size_t i = 0; i < a.size(); ++i) u += a[i] * (std::exp(-half_d[i] * t) * std::sin(wd[i] * t));
        peak = std::max(peak, u.norm());
      }
    }
    return peak;
  }

  void decide_effects(ObjectState& o) {
    const SceneObject& s = *o.spec;
    const ModalModel& m = *o.model;
    // Excitation: the modes' impulse energies ½ Σ (J_i S_i)², listener-independent.
    Eigen::VectorXd energy = Eigen::VectorXd::Zero(m.num_modes());
    for (const auto& imp : modal_impulses(o, m)) energy += 0.5 * imp.modal.array().square().matrix();
    o.mapped.clear();
    const double top = energy.size() ? energy.maxCoeff() : 0;
    for (int i = 0; i < m.num_modes(); ++i)
      if (top > 0 && energy[i] >= top * std::pow(10.0, set_.excitation_db / 10) && m.frequency_hz(i) >= o.band_lo)
        o.mapped.push_back(i);
    if (!o.shell || s.from_artifacts()) {
      o.nonlinear = (s.nonlinear || s.effects.nonlinear == "on") && !opt_.force_linear && (o.cubature || !s.from_artifacts());
      o.nonlinear_reason = s.from_artifacts() ? "as the scene says" : "solids are synthesized linearly";
      return;
    }
    o.peak_w_over_h = peak_deflection(o) / m.material.thickness;
    if (s.effects.nonlinear == "auto" && !opt_.force_linear) {
      o.nonlinear = o.peak_w_over_h >= set_.nonlinear_threshold;
      o.nonlinear_reason = "peak deflection " + fmt("%.3g", o.peak_w_over_h) + " h (linear modal response at the struck vertex) " +
                           (o.nonlinear ? ">= " : "< ") + fmt("%.2g", set_.nonlinear_threshold) + " h";
    } else {
      o.nonlinear = s.effects.nonlinear == "on" && !opt_.force_linear;
      o.nonlinear_reason = "effects.nonlinear is \"" + s.effects.nonlinear + "\"";
    }
  }

  // ---- cubature ----
  std::string cubature_key(const ObjectState& o, int r) const {
    return artifact_key("cubature", {{"modes", o.modes_key}, {"r", r}, {"derivatives", set_.derivative_sources},
                                     {"tolerance", set_.cubature_tolerance}, {"max_points", set_.cubature_max_points},
                                     {"poses", set_.cubature_poses}});
  }

  void obtain_cubature(ObjectState& o) {
    const SceneObject& s = *o.spec;
    if (!o.nonlinear) return;
    if (s.from_artifacts()) return;  // loaded with the modes
    const int r = std::min(set_.nonlinear_modes, o.model->num_modes());
    const std::string key = cubature_key(o, r);
    const ModalModel& model = *o.model;
    std::function<std::shared_ptr<CubatureRule>(const std::string&)> load = [&](const std::string& p) {
      return std::make_shared<CubatureRule>(read_cubature(p, model));
    };
    std::function<std::shared_ptr<CubatureRule>()> compute = [&]() {
      const ReducedBasis basis = cubature_basis(model, r, set_.derivative_sources);
      CubatureOptions co;
      co.tolerance = set_.cubature_tolerance;
      co.max_points = set_.cubature_max_points;
      co.poses = set_.cubature_poses;
      co.seed = seed_from_key(key);
      co.progress = false;
      auto rule = std::make_shared<CubatureRule>(train_cubature(model, basis, co));
      rule->derivative_source_modes = set_.derivative_sources;
      return rule;
    };
    std::function<void(const std::shared_ptr<CubatureRule>&, const std::string&)> store =
        [](const std::shared_ptr<CubatureRule>& c, const std::string& p) { write_cubature(*c, p); };
    o.cubature = cache_.get<std::shared_ptr<CubatureRule>>(s.name, "cubature", key, "cubature.h5", load, compute, store);
    o.nonlinear_modes = r;
  }

  // ---- transfer maps ----
  std::string ffat_key(const ObjectState& o) const {
    return artifact_key("ffat", {{"modes", o.modes_key}, {"mapped", o.mapped}, {"preset", set_.transfer_preset}});
  }

  void obtain_maps(ObjectState& o) {
    const SceneObject& s = *o.spec;
    decide_transfer(o);
    if (s.from_artifacts()) return;  // loaded with the modes
    if (o.transfer != "ffat" || o.mapped.empty()) return;
    // The maps belong to a model holding exactly the mapped modes (their own file in the cache).
    auto sub = std::make_shared<ModalModel>(*o.model);
    sub->shapes.clear();
    sub->eigenvalues.resize(int(o.mapped.size()));
    sub->residuals.resize(int(o.mapped.size()));
    Eigen::MatrixXd angles(o.model->edge_angles.rows() ? int(o.mapped.size()) : 0, o.model->edge_angles.cols());
    for (size_t k = 0; k < o.mapped.size(); ++k) {
      const int i = o.mapped[k];
      sub->shapes.push_back(o.model->shapes[size_t(i)]);
      sub->eigenvalues[int(k)] = o.model->eigenvalues[i];
      sub->residuals[int(k)] = o.model->residuals[i];
      if (angles.rows()) angles.row(int(k)) = o.model->edge_angles.row(i);
    }
    sub->edge_angles = angles;
    const std::string key = ffat_key(o);
    const std::string sub_path = cache_.path("ffat", key, "modes.h5");
    std::function<std::shared_ptr<acoustics::FfatMaps>(const std::string&)> load = [&](const std::string& p) {
      auto maps = std::make_shared<acoustics::FfatMaps>(acoustics::read_ffat_file(p));
      acoustics::require_ffat_source(*maps, source_modes_sha256(*sub), p);
      return maps;
    };
    std::function<std::shared_ptr<acoustics::FfatMaps>()> compute = [&]() {
      write_modal_model(*sub, sub_path);
      return std::shared_ptr<acoustics::FfatMaps>();
    };
    std::function<void(const std::shared_ptr<acoustics::FfatMaps>&, const std::string&)> store =
        [&](const std::shared_ptr<acoustics::FfatMaps>&, const std::string& p) {
          acoustics::TransferOptions to;
          to.preset = acoustics::transfer_preset(set_.transfer_preset);
          to.seed = seed_from_key(key);
          acoustics::run_transfer(sub_path, p, to);
        };
    o.maps = cache_.get<std::shared_ptr<acoustics::FfatMaps>>(s.name, "ffat", key, "ffat.h5", load, compute, store);
    o.mapped_model = sub;
  }

  // ---- synthesis ----
  void synthesize() {
    const int n = scene_.num_samples();
    result_.sample_rate = scene_.sample_rate;
    result_.audio_seconds = scene_.duration;
    result_.channels.assign(scene_.listeners.size(), std::vector<double>(size_t(n), 0.0));
    const double t_syn = wall_seconds();
    for (auto& o : objects_) {
      ObjectSummary sum;
      sum.name = o.spec->name;
      sum.kind = o.shell ? "shell" : "solid";
      sum.transfer = o.transfer;
      sum.transfer_reason = o.transfer_reason;
      sum.nonlinear = o.nonlinear;
      sum.nonlinear_reason = o.nonlinear_reason;
      sum.peak_deflection_over_thickness = o.peak_w_over_h;
      sum.band_top_hz = o.band_top;
      sum.impacts = int(o.strikes.size());
      for (const auto& st : o.strikes) sum.contacts.push_back(st.source + " at " + fmt("%.4g", st.time) + " s: " + st.contact.description());
      const double t0 = wall_seconds();
      const std::vector<std::vector<double>> p = render(o, &sum);
      for (size_t k = 0; k < scene_.listeners.size(); ++k)
        for (int s = 0; s < n; ++s) result_.channels[k][size_t(s)] += scene_.gain * p[k][size_t(s)];
      sum.synthesis_seconds = wall_seconds() - t0;
      result_.objects.push_back(sum);
    }
    for (const auto& ch : result_.channels)
      for (double x : ch) result_.peak_pascal = std::max(result_.peak_pascal, std::abs(x));
    result_.synthesis_seconds = wall_seconds() - t_syn;
  }

  // The object's sound at every listener (world frame): one channel each.
  std::vector<std::vector<double>> render(const ObjectState& o, ObjectSummary* sum) {
    const int n = scene_.num_samples();
    const size_t L = scene_.listeners.size();
    const ModalModel& full = *o.model;
    const bool ffat = o.transfer == "ffat" && o.maps;
    // The model synthesized: the mapped modes under FFAT (the others are below the excitation
    // threshold), else every mode in the band.
    const ModalModel& model = ffat ? *o.mapped_model : full;
    std::vector<int> index;  // model mode -> full mode
    if (ffat && !o.spec->from_artifacts()) index = o.mapped;
    else for (int i = 0; i < model.num_modes(); ++i) index.push_back(i);
    ObjectDynamicsOptions opt;
    opt.transfer = parse_transfer_model(ffat ? "ffat" : (o.transfer == "ffat" ? "monopole" : o.transfer));
    opt.sum = parse_listener_sum(scene_.sum);
    opt.radiation_damping = o.spec->radiation_damping && ffat;
    const acoustics::FfatMaps* maps = ffat ? o.maps.get() : nullptr;
    // c_i at a world-frame point for a body pose; modes below the band are not heard.
    auto transfer_at = [&](const Eigen::Vector3d& x_body) {
      Eigen::VectorXcd c = listener_transfer(model, maps, opt.transfer, opt.sum, x_body, opt.air);
      for (int k = 0; k < model.num_modes(); ++k)
        if (model.frequency_hz(k) < o.band_lo) c[k] = 0;
      return c;
    };
    ModalOscillators osc;
    osc.lambda = model.eigenvalues;
    osc.damping = modal_damping(model, maps, opt.radiation_damping);
    osc.sample_rate = double(scene_.sample_rate);
    // Measured decay times replace the damping of their modes: d = 2 ln(1000) / T60.
    for (const auto& ov : o.spec->damping) {
      if (ov.mode >= full.num_modes())
        fail(o.where + "/damping", "mode " + std::to_string(ov.mode) + " is beyond the " + std::to_string(full.num_modes()) +
                                       " modes computed",
             "give a mode index below " + std::to_string(full.num_modes()));
      for (size_t k = 0; k < index.size(); ++k)
        if (index[k] == ov.mode) osc.damping[int(k)] = 2 * std::log(1000.0) / ov.t60;
    }
    const std::vector<ModalImpulse> impulses = modal_impulses(o, model);
    sum->modes = model.num_modes();
    sum->modes_mapped = ffat ? model.num_modes() : 0;
    sum->modes_silent = 0;
    for (const auto& w : modes_that_cannot_ring(osc)) sum->modes_silent += !w.empty();
    std::vector<std::vector<double>> channels;

    // The transfer to each listener: fixed, or (a dropped object moves) one column per block of
    // 256 samples, the listener's direction in the body frame following the object.
    const int block = 256, blocks = (n + block - 1) / block;
    std::vector<Eigen::VectorXcd> c;
    std::vector<Eigen::MatrixXcd> C;
    if (o.drop) {
      // The drop happens where the object's pose puts it on the floor (the simulation is at x = y = 0).
      const Eigen::Vector3d offset(o.spec->pose.position.x(), o.spec->pose.position.y(), 0.0);
      for (size_t k = 0; k < L; ++k) {
        Eigen::MatrixXcd ck(model.num_modes(), blocks + 1);
        Eigen::Vector3d closest = Eigen::Vector3d::Constant(HUGE_VAL);  // body frame
        for (int b = 0; b <= blocks; ++b) {
          const BodyPose pose = pose_at(*o.drop, double(b) * block / scene_.sample_rate);
          const Eigen::Vector3d x = pose.rotation.transpose() * (scene_.listeners[k] - pose.translation - offset);
          ck.col(b) = transfer_at(x);
          if (maps && opt.transfer == TransferModel::ffat && (x - maps->center).norm() < (closest - maps->center).norm()) closest = x;
        }
        if (maps && opt.transfer == TransferModel::ffat) warn_if_listener_inside_maps(*maps, closest);  // once, at the closest approach
        C.push_back(ck);
      }
    } else {
      for (size_t k = 0; k < L; ++k) {
        const Eigen::Vector3d x = o.spec->pose.to_body(scene_.listeners[k]);
        c.push_back(transfer_at(x));
        if (maps && opt.transfer == TransferModel::ffat) warn_if_listener_inside_maps(*maps, x);
      }
    }
    // Linear synthesis of modes [first, first + count) into every channel.
    auto add_linear = [&](int first, int count) {
      ModalOscillators part;
      part.sample_rate = osc.sample_rate;
      part.lambda = osc.lambda.segment(first, count);
      part.damping = osc.damping.segment(first, count);
      std::vector<ModalImpulse> imp = impulses;
      for (auto& m : imp) m.modal = Eigen::VectorXd(m.modal.segment(first, count));
      for (size_t k = 0; k < L; ++k) {
        const std::vector<double> y = o.drop ? synthesize_linear_varying(part, imp, C[k].middleRows(first, count), block, n)
                                             : synthesize_linear(part, imp, c[k].segment(first, count), n);
        if (channels.size() <= k) channels.emplace_back(size_t(n), 0.0);
        for (int s = 0; s < n; ++s) channels[k][size_t(s)] += y[size_t(s)];
      }
    };
    if (!o.nonlinear || !o.cubature) {
      add_linear(0, model.num_modes());
      return channels;
    }

    // Nonlinear: the rule's r modes coupled through the cubature (integrated once for all
    // listeners); the modes above r stay linear.
    const int r = o.nonlinear_modes, rest = model.num_modes() - r;
    ModalModel low = full;
    truncate_modes(low, r);
    ObjectDynamics dn;
    dn.oscillators.lambda = osc.lambda.head(r);
    dn.oscillators.damping = osc.damping.head(r);
    dn.oscillators.sample_rate = osc.sample_rate;
    dn.transfer = o.drop ? Eigen::VectorXcd(C[0].col(0).head(r)) : Eigen::VectorXcd(c[0].head(r));
    for (const auto& imp : impulses) dn.impulses.push_back({imp.time, Eigen::VectorXd(imp.modal.head(r))});
    attach_nonlinear_remainder(low, *o.cubature, dn);  // grows everything by the derivative coordinates
    const int aug = int(dn.transfer.size()) - r;
    for (size_t k = 1; k < L; ++k) {
      Eigen::VectorXcd ck = Eigen::VectorXcd::Zero(r + aug);
      ck.head(r) = o.drop ? Eigen::VectorXcd(C[k].col(0).head(r)) : Eigen::VectorXcd(c[k].head(r));
      dn.nonlinear_options.extra_transfers.push_back(ck);
    }
    if (o.drop) {
      dn.nonlinear_options.transfer_block = block;
      for (size_t k = 0; k < L; ++k) {
        Eigen::MatrixXcd ck = Eigen::MatrixXcd::Zero(r + aug, blocks + 1);  // derivative coordinates are silent
        ck.topRows(r) = C[k].topRows(r);
        dn.nonlinear_options.varying_transfers.push_back(ck);
      }
    }
    NonlinearSynthesisResult res =
        synthesize_nonlinear(dn.oscillators, dn.impulses, dn.transfer, n, dn.remainder, dn.nonlinear_options);
    sum->substeps = res.substeps;
    sum->derivative_coordinates = aug;
    channels.push_back(std::move(res.samples));
    for (auto& e : res.extra_samples) channels.push_back(std::move(e));
    if (rest > 0) add_linear(r, rest);
    return channels;
  }

  const Scene& scene_;
  PipelineOptions opt_;
  PlannerSettings set_;
  ArtifactCache cache_;
  std::vector<ObjectState> objects_;
  Plan plan_;
  SceneResult result_;
};

}  // namespace

double Plan::estimated_seconds() const {
  double t = 0;
  for (const auto& s : steps) t += s.estimated_seconds;
  return t;
}

std::string Plan::describe() const {
  std::string out;
  char line[1200];
  for (const auto& s : steps) {
    std::snprintf(line, sizeof line, "  %-10s %-10s %-8s %s\n  %-10s %-10s %-8s   because %s%s\n", s.object.c_str(),
                  s.stage.c_str(), s.action.c_str(), s.detail.c_str(), "", "", "", s.reason.c_str(),
                  s.estimated_seconds > 0 ? (" (about " + fmt("%.0f", s.estimated_seconds) + " s)").c_str() : "");
    out += line;
  }
  for (const auto& w : warnings) out += "  warning: " + w + "\n";
  std::snprintf(line, sizeof line, "  estimated time: about %.0f s\n", estimated_seconds());
  out += line;
  return out;
}

SceneResult run_scene(const Scene& scene, const PipelineOptions& options) { return Pipeline(scene, options).run(); }

}  // namespace shellsound
