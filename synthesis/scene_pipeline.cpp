#include "synthesis/scene_pipeline.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>

#include "acoustics/complex_symmetric_solver.h"
#include "acoustics/radiation_estimate.h"
#include "acoustics/source_hash.h"
#include "acoustics/transfer.h"
#include "acoustics/transfer_cost.h"
#include "common/error.h"
#include "common/format.h"
#include "common/log.h"
#include "meshes/generators.h"
#include "meshes/mesh_checks.h"
#include "meshes/mesh_io.h"
#include "modal/object_modes.h"
#include "modal/material.h"
#include "synthesis/cost_models.h"
#include "synthesis/drop_cache.h"
#include "synthesis/drop_simulation.h"
#include "synthesis/mesh_cache.h"
#include "synthesis/nonlinear/cubature.h"
#include "synthesis/nonlinear/modal_derivatives.h"
#include "synthesis/object_dynamics.h"
#include "synthesis/object_strikes.h"
#include "synthesis/planner_decisions.h"
#include "synthesis/scene_render.h"

namespace shellsound {
namespace {

using json = nlohmann::json;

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

// Everything about one object, filled in stage by stage: what its sound is rendered from
// (ObjectArtifacts), and what the pipeline needs to obtain it and to decide about it.
struct ObjectState : ObjectArtifacts {
  int index = 0;
  Material material;
  bool shell = true;
  std::string mesh_key, modes_key;
  TriMesh surface;              // body frame, checked
  bool closed = false;
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  double bounding_radius = 0;
  double band_top = 0;
  int mode_cap = 0;
  bool drops_done = false;
  // What the decisions read once the modes and every impact are known (decide_effects).
  bool impacts_known = false;
  std::vector<double> mode_energies;   // ½ Σ (J_i S(ω_i))² per mode
  double modal_peak_over_thickness = 0;  // shells: the linear modal response's peak w/h
  NonlinearDecision nonlinear_decision;  // its reason and estimate (`nonlinear` may be forced on)
  std::string transfer_reason;
  // The maps "auto" buys (select_maps), made once the modes and impacts are known.
  std::shared_ptr<const MapSelection> selection;
};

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
    stage("impacts", [&] { for (auto& o : objects_) obtain_strikes(o), decide_effects(o); });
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
      const ModeSelection modes = select_modes(facts_of(o), set_);
      o.band_lo = modes.band_lo_hz;
      o.band_top = modes.band_top_hz;
      o.mode_cap = modes.mode_cap;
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
      for (int i = 0; i < r; ++i) o.mapped.push_back(i);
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
    if (s.from_artifacts()) estimate_sound(o);  // its modes are loaded already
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
        plan_.steps.push_back(cached_if(plan_modes(facts_of(o), set_), cached));
        if (cached) load_cached_modes(o);
      }
      for (size_t j = 0; j < scene_.drops.size(); ++j)
        if (scene_.drops[j].object == s.name) {
          const bool cached = (o.model || !o.mesh_key.empty()) && o.shell &&
                              cache_.contains("drop", drop_key(o, j), "drop.json");
          plan_.steps.push_back({s.name, "drop", cached ? "cached" : "compute",
                                 "Bullet, from " + fmt("%.3g", scene_.drops[j].height) + " m",
                                 "the scene drops it: contacts become impacts",
                                 cached ? 0 : estimate_drop_seconds(scene_.duration)});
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
        obtain_strikes(o);
        decide_effects(o);
      } else {
        decide_effects_before_modes(o);
      }
      plan_nonlinear_and_transfer(o);
    }
    SynthesisFacts synthesis;
    synthesis.listeners = int(scene_.listeners.size());
    synthesis.sample_rate = scene_.sample_rate;
    synthesis.duration_s = scene_.duration;
    for (const auto& o : objects_)
      synthesis.objects.push_back({expected_modes(facts_of(o), set_), o.surface.num_triangles(), o.nonlinear});
    plan_.steps.push_back(plan_synthesis(synthesis, set_));
  }

  // A step whose artifact the cache holds costs nothing.
  static PlanStep cached_if(PlanStep step, bool cached) {
    if (cached) step.action = "cached", step.estimated_seconds = 0;
    return step;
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
      return;
    }
    estimate_sound(o);
  }

  // Once the modes exist: every mode's calibrated sound estimate and its radiation damping
  // (acoustics/radiation_estimate.h; the planner's ranking and synthesis's fallback), and for v2
  // objects the transfer's cost over every mode (the planner prices subsets on it).
  void estimate_sound(ObjectState& o) {
    if (o.estimate && o.estimate->num_modes() == o.model->num_modes()) return;
    const double t = wall_seconds();
    acoustics::RadiationEstimateOptions ro;  // the air of synthesis (listener_transfer.h, AirProperties)
    o.estimate = std::make_shared<acoustics::RadiationEstimate>(*o.model, o.center, ro);
    o.estimate_damping = o.estimate->radiation_dampings();
    spdlog::debug("{}: sound estimate of {} modes in {:.1f} s", o.spec->name, o.model->num_modes(), wall_seconds() - t);
  }

  // ---- the decisions (synthesis/planner_decisions.h) over what is known of the object so far ----
  ObjectFacts facts_of(const ObjectState& o) const {
    const SceneObject& s = *o.spec;
    ObjectFacts f;
    f.name = s.name;
    f.shell = o.shell;
    f.closed = o.closed;
    f.triangles = o.surface.num_triangles();
    f.from_artifacts = s.from_artifacts();
    f.artifacts_ffat = s.ffat;
    f.artifacts_cubature = s.cubature;
    f.artifacts_transfer = s.transfer;
    f.artifacts_nonlinear = s.nonlinear;
    f.has_cubature = o.cubature != nullptr;
    f.nonlinear = s.effects.nonlinear;
    f.transfer = s.effects.transfer;
    f.band_lo_hz = s.effects.band_lo;
    f.band_hi_hz = s.effects.band_hi;
    f.max_modes = s.effects.max_modes;
    f.sample_rate = scene_.sample_rate;
    f.dropped = has_drop(s.name);
    f.force_linear = opt_.force_linear;
    f.force_monopole = opt_.force_monopole;
    if (o.model) {
      f.modes_known = true;
      for (int i = 0; i < o.model->num_modes(); ++i) f.frequencies_hz.push_back(o.model->frequency_hz(i));
      if (!s.from_artifacts())
        f.transfer_cost = [model = o.model, preset = set_.transfer_preset](const std::vector<int>& modes) {
          acoustics::TransferOptions options;
          options.preset = acoustics::transfer_preset(preset);
          return acoustics::estimate_transfer_cost(modes_subset(*model, modes), options);
        };
      f.selection = o.selection;
      f.memory_bytes = 0.8 * acoustics::available_memory_bytes();
      if (o.estimate) f.estimated_radiation_damping.assign(o.estimate_damping.data(), o.estimate_damping.data() + o.estimate_damping.size());
      const Eigen::VectorXd d = modal_damping(*o.model, nullptr, false);
      f.material_damping.assign(d.data(), d.data() + d.size());
      for (const auto& ov : s.damping)
        if (ov.mode < int(f.material_damping.size())) f.material_damping[size_t(ov.mode)] = 2 * std::log(1000.0) / ov.t60;
    }
    f.transfer_budget_s = s.effects.transfer_budget;
    if (o.impacts_known) {
      f.impacts_known = true;
      f.mode_energies = o.mode_energies;
      f.peak_deflection_over_thickness = o.modal_peak_over_thickness;
    }
    return f;
  }

  void apply(ObjectState& o, const NonlinearDecision& d) {
    o.nonlinear = d.on;
    o.nonlinear_decision = d;
  }

  void apply(ObjectState& o, const TransferDecision& d) {
    o.transfer = d.model;
    o.transfer_reason = d.reason;
  }

  void decide_effects_before_modes(ObjectState& o) {
    ObjectFacts f = facts_of(o);
    if (reads_infinite_plate_estimate(f)) {
      double w = 0;
      for (const auto& imp : scene_.impacts)
        if (imp.object == o.spec->name)
          w = std::max(w, infinite_plate_deflection(o.material, estimated_impulse(imp, o.material, o.shell)));
      f.peak_deflection_over_thickness = w / o.material.thickness;
    }
    apply(o, decide_nonlinear(f, set_));
  }

  // The nonlinear and transfer decisions as the plan states them, with the cubature and the maps
  // they ask for (found in the cache only once the modes, and for the maps the impacts, are known).
  void plan_nonlinear_and_transfer(ObjectState& o) {
    const ObjectFacts f = facts_of(o);
    const NonlinearPlan nonlinear = plan_nonlinear(f, o.nonlinear_decision, set_);
    o.nonlinear = nonlinear.on;
    const bool cubature_cached = !f.from_artifacts && o.model && nonlinear.on &&
                                 cache_.contains("cubature", cubature_key(o, nonlinear.modes), "cubature.h5");
    plan_.steps.push_back(cached_if(nonlinear.step, cubature_cached));
    apply(o, decide_transfer(f, set_));
    const bool maps_cached = !f.from_artifacts && o.transfer == "ffat" && f.impacts_known &&
                             cache_.contains("ffat", ffat_key(o), "ffat.h5");
    plan_.steps.push_back(cached_if(plan_transfer(f, {o.transfer, o.transfer_reason}, set_), maps_cached));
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
    estimate_sound(o);
    const std::string cap_warning = mode_cap_warning(facts_of(o), set_);
    if (!cap_warning.empty()) result_.warnings.push_back(cap_warning);
  }

  // ---- drops (Bullet; cached like every other precomputation) ----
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

  void simulate_drops(ObjectState& o) {
    if (o.drops_done) return;
    o.drops_done = true;
    for (size_t j = 0; j < scene_.drops.size(); ++j) {
      const SceneDrop& d = scene_.drops[j];
      if (d.object != o.spec->name) continue;
      if (!o.shell) fail("/drops/" + std::to_string(j), "drops of solids are not supported yet", "drop a shell object");
      const std::string key = drop_key(o, j);
      std::function<std::shared_ptr<DropResult>(const std::string&)> load = [](const std::string& p) {
        return std::make_shared<DropResult>(read_cached_drop(p));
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
          [](const std::shared_ptr<DropResult>& r, const std::string& p) { write_cached_drop(*r, p); };
      const std::shared_ptr<DropResult> r = cache_.get<std::shared_ptr<DropResult>>(o.spec->name, "drop", key, "drop.json", load, compute, store);
      o.drop = *r;
      result_.warnings.push_back(o.spec->name + ": the drop gave " + std::to_string(r->impacts.size()) + " impacts from " +
                                 std::to_string(r->raw_contacts) + " contacts (" + std::to_string(r->resting_dropped) +
                                 " resting contacts dropped, " + std::to_string(r->merged) + " merged)");
    }
  }

  // ---- impacts, and the decisions that need them and the modes ----
  void obtain_strikes(ObjectState& o) {
    if (!o.strikes.empty()) return;
    o.strikes = resolve_strikes(scene_.impacts, o.spec->name, *o.model, o.surface, o.shell, o.spec->from_artifacts(),
                                o.drop ? &*o.drop : nullptr);
  }

  void decide_effects(ObjectState& o) {
    const ModalModel& m = *o.model;
    // Excitation: the modes' impulse energies ½ Σ (J_i S_i)², listener-independent.
    Eigen::VectorXd energy = Eigen::VectorXd::Zero(m.num_modes());
    for (const auto& imp : modal_impulses(o.strikes, m)) energy += 0.5 * imp.modal.array().square().matrix();
    o.mode_energies.assign(energy.data(), energy.data() + energy.size());
    if (o.shell && !o.spec->from_artifacts())
      o.modal_peak_over_thickness = linear_peak_deflection(m, o.strikes) / m.material.thickness;
    o.impacts_known = true;
    if (!o.selection) {
      const double t = wall_seconds();
      o.selection = std::make_shared<const MapSelection>(select_maps(facts_of(o), set_));
      spdlog::debug("{}: map selection in {:.1f} s ({} cost-model runs)", o.spec->name, wall_seconds() - t,
                    o.selection->evaluations);
    }
    const ObjectFacts f = facts_of(o);
    if (!o.spec->from_artifacts()) o.mapped = mapped_modes(f, set_);  // v1 objects: the maps they name
    apply(o, decide_nonlinear(f, set_));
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
    const int r = coupled_modes(facts_of(o), set_);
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
    apply(o, decide_transfer(facts_of(o), set_));
    if (s.from_artifacts()) return;  // loaded with the modes
    if (o.transfer != "ffat" || o.mapped.empty()) return;
    // The maps belong to a model holding exactly the mapped modes (their own file in the cache).
    auto sub = std::make_shared<ModalModel>(modes_subset(*o.model, o.mapped));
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

  // ---- synthesis (synthesis/scene_render.h) ----
  void synthesize() {
    std::vector<const ObjectArtifacts*> rendered;
    std::vector<ObjectSummary> summaries;
    for (const auto& o : objects_) {
      ObjectSummary sum;
      sum.name = o.spec->name;
      sum.kind = o.shell ? "shell" : "solid";
      sum.transfer = o.transfer;
      sum.transfer_reason = o.transfer_reason;
      sum.nonlinear = o.nonlinear;
      sum.nonlinear_reason = o.nonlinear_decision.reason;
      sum.peak_deflection_over_thickness = o.nonlinear_decision.peak_deflection_over_thickness;
      sum.band_top_hz = o.band_top;
      // The shares of the estimated radiated energy the maps and the estimate carry.
      const ObjectFacts f = facts_of(o);
      const std::vector<double> radiated = estimated_radiated_energy(f);
      double total = 0, mapped = 0;
      for (double e : radiated) total += e;
      for (int i : o.mapped)
        if (i < int(radiated.size())) mapped += radiated[size_t(i)];
      if (o.transfer == "ffat" && o.maps) {
        sum.mapped_modes = o.mapped;
        sum.mapped_energy_share = total > 0 ? mapped / total : 0;
        if (o.selection && f.transfer == "auto") sum.maps_estimated_seconds = o.selection->seconds;
      }
      if ((o.transfer == "ffat" || o.transfer == "estimate") && o.estimate) sum.estimate_energy_share = 1 - sum.mapped_energy_share;
      rendered.push_back(&o);
      summaries.push_back(sum);
    }
    render_scene(scene_, rendered, std::move(summaries), result_);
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

SceneResult run_scene(const Scene& scene, const PipelineOptions& options) { return Pipeline(scene, options).run(); }

}  // namespace shellsound
