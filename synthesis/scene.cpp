#include "synthesis/scene.h"

#include <nlohmann/json.hpp>

#include <Eigen/Geometry>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "common/error.h"
#include "meshes/generators.h"
#include "modal/material.h"
#include "synthesis/audio_file.h"

namespace shellsound {
namespace {

using json = nlohmann::json;

// A cursor into the document that knows its JSON path, so every message can name it.
struct Node {
  const json& value;
  std::string path;
  const std::string& file;

  [[noreturn]] void fail(const std::string& problem, const std::string& fix) const {
    throw InputError(file + ": " + (path.empty() ? "/" : path) + ": " + problem, fix);
  }
  Node at(const std::string& key) const { return {value.at(key), path + "/" + key, file}; }
  Node at(size_t i) const { return {value.at(i), path + "/" + std::to_string(i), file}; }
  bool has(const std::string& key) const { return value.contains(key); }

  void require_object(const std::set<std::string>& allowed, const std::set<std::string>& required) const {
    if (!value.is_object()) fail("expected an object", "write {...} here (see docs/scene-format.md, \"Every key\")");
    for (auto it = value.begin(); it != value.end(); ++it)
      if (!allowed.count(it.key())) {
        std::string list;
        for (const auto& k : allowed) list += (list.empty() ? "" : ", ") + k;
        fail("unknown key '" + it.key() + "'", "use only " + list);
      }
    for (const auto& k : required)
      if (!value.contains(k)) fail("missing key '" + k + "'", "add \"" + k + "\" (see docs/scene-format.md, \"Every key\")");
  }
  double number() const {
    if (!value.is_number()) fail("expected a number", "write a number (SI units)");
    const double x = value.get<double>();
    if (!std::isfinite(x)) fail("not a finite number", "write a finite number");
    return x;
  }
  long long integer() const {
    if (!value.is_number_integer()) fail("expected an integer", "write a whole number");
    return value.get<long long>();
  }
  bool boolean() const {
    if (!value.is_boolean()) fail("expected true or false", "write true or false");
    return value.get<bool>();
  }
  std::string string() const {
    if (!value.is_string()) fail("expected a string", "write a quoted string");
    return value.get<std::string>();
  }
  Eigen::Vector3d vec3() const {
    if (!value.is_array() || value.size() != 3) fail("expected [x, y, z]", "write three numbers");
    return {at(size_t(0)).number(), at(size_t(1)).number(), at(size_t(2)).number()};
  }
  const json& array() const {
    if (!value.is_array()) fail("expected an array", "write [...] here");
    return value;
  }
};

std::string resolve(const std::string& p, const std::string& directory) {
  if (p.empty() || std::filesystem::path(p).is_absolute() || directory.empty()) return p;
  return (std::filesystem::path(directory) / p).string();
}

}  // namespace


int Scene::num_samples() const { return int(std::llround(duration * sample_rate)); }

int Scene::object_index(const std::string& name) const {
  for (size_t i = 0; i < objects.size(); ++i)
    if (objects[i].name == name) return int(i);
  return -1;
}

const SceneObject& Scene::object(const std::string& name) const {
  const int i = object_index(name);
  if (i < 0) throw std::logic_error("scene: no object " + name);
  return objects[size_t(i)];
}

Eigen::Matrix3d rotation_from_axis_angle(const Eigen::Vector3d& axis, double angle_deg) {
  return Eigen::AngleAxisd(angle_deg * M_PI / 180.0, axis.normalized()).toRotationMatrix();
}

namespace {

const char* kSchemaHint = "see docs/scene-format.md, \"Every key\"";

// {"axis": [x, y, z], "angle_deg": a}
Eigen::Matrix3d parse_rotation(const Node& n) {
  n.require_object({"axis", "angle_deg"}, {"axis", "angle_deg"});
  const Eigen::Vector3d axis = n.at("axis").vec3();
  if (!(axis.norm() > 0)) n.at("axis").fail("the rotation axis is zero", "give a non-zero axis, e.g. [1, 0, 0]");
  return rotation_from_axis_angle(axis, n.at("angle_deg").number());
}

std::string one_of(const Node& n, const std::set<std::string>& allowed) {
  const std::string v = n.string();
  if (!allowed.count(v)) {
    std::string list;
    for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
    n.fail("unknown value '" + v + "'", "use " + list);
  }
  return v;
}

double positive(const Node& n, const std::string& what_fix) {
  const double x = n.number();
  if (!(x > 0)) n.fail("must be > 0 (got " + std::to_string(x) + ")", what_fix);
  return x;
}

SceneMesh parse_mesh(const Node& n, const std::string& directory) {
  SceneMesh m;
  if (n.value.is_string()) {
    m.file = resolve(n.string(), directory);
    return m;
  }
  if (!n.value.is_object()) n.fail("expected a file name or {\"generator\": ...}", kSchemaHint);
  if (n.has("file")) {
    n.require_object({"file", "units"}, {"file"});
    m.file = resolve(n.at("file").string(), directory);
    if (n.has("units")) m.units = one_of(n.at("units"), {"m", "cm", "mm"});
    return m;
  }
  if (!n.has("generator")) n.fail("missing key 'generator' (or 'file')", "name a file or a generator: " + std::string(kSchemaHint));
  const Node g = n.at("generator");
  std::set<std::string> shapes(shape_names().begin(), shape_names().end());
  m.generator = one_of(g, shapes);
  std::set<std::string> allowed = {"generator"};
  for (const auto& p : shape_parameter_names(m.generator)) allowed.insert(p);
  n.require_object(allowed, {"generator"});
  ShapeSpec probe;
  probe.shape = m.generator;
  for (auto it = n.value.begin(); it != n.value.end(); ++it) {
    if (it.key() == "generator") continue;
    const Node p = n.at(it.key());
    const double x = p.number();
    try {
      set_shape_parameter(probe, it.key(), x);
    } catch (const InputError& e) {
      p.fail(e.problem(), e.fix());
    }
    m.parameters[it.key()] = x;
  }
  return m;
}

ObjectEffects parse_effects(const Node& n, int sample_rate) {
  ObjectEffects e;
  n.require_object({"nonlinear", "transfer", "transfer_budget", "band", "max_modes"}, {});
  if (n.has("nonlinear")) e.nonlinear = one_of(n.at("nonlinear"), {"on", "off", "auto"});
  if (n.has("transfer")) e.transfer = one_of(n.at("transfer"), {"ffat", "estimate", "monopole", "volume_monopole", "auto"});
  if (n.has("transfer_budget")) {
    e.transfer_budget = n.at("transfer_budget").number();
    if (!(e.transfer_budget >= 0) || !std::isfinite(e.transfer_budget))
      n.at("transfer_budget").fail("transfer_budget must be a finite number of seconds >= 0",
                                   "give the seconds of FFAT maps the planner may spend (0: the estimate alone), or leave it out");
  }
  if (n.has("band")) {
    const Node b = n.at("band");
    if (!b.value.is_array() || b.value.size() != 2) b.fail("expected [f_low, f_high] in Hz", "give two frequencies");
    e.band_lo = b.at(size_t(0)).number();
    e.band_hi = b.at(size_t(1)).number();
    if (!(e.band_lo >= 0) || !(e.band_hi > e.band_lo))
      b.fail("the band must satisfy 0 <= f_low < f_high", "give [f_low, f_high] in Hz");
    if (e.band_hi > 0.5 * sample_rate)
      b.at(size_t(1)).fail("the band's top, " + std::to_string(e.band_hi) + " Hz, is above Nyquist (" +
                               std::to_string(0.5 * sample_rate) + " Hz at " + std::to_string(sample_rate) + " Hz)",
                           "lower it to at most sample_rate / 2, or raise \"sample_rate\"");
  }
  if (n.has("max_modes")) {
    const long long m = n.at("max_modes").integer();
    if (m < 1) n.at("max_modes").fail("max_modes must be >= 1", "give a mode count, or leave it out for the planner's cap");
    e.max_modes = int(m);
  }
  return e;
}

SceneObject parse_object(const Node& o, const std::string& directory, int sample_rate) {
  o.require_object({"name", "modes", "ffat", "cubature", "nonlinear", "transfer", "radiation_damping", "max_modes", "mesh",
                    "kind", "material", "thickness", "pose", "damping", "effects"},
                   {"name"});
  SceneObject obj;
  obj.name = o.at("name").string();
  if (o.has("modes") == o.has("mesh"))
    o.fail(o.has("modes") ? "give either \"modes\" (precomputed) or \"mesh\" (computed), not both"
                          : "missing key 'mesh' (or 'modes')",
           "describe the object by \"mesh\", \"material\" and \"thickness\", or name its *.modes.h5 in \"modes\"");
  if (o.has("modes")) {
    // v1: precomputed artifacts.
    for (const char* k : {"kind", "material", "thickness", "pose", "effects"})
      if (o.has(k))
        o.at(k).fail(std::string("'") + k + "' describes an object to compute, but \"modes\" names a precomputed one",
                     "leave it out, or replace \"modes\" by \"mesh\"");
    obj.modes = resolve(o.at("modes").string(), directory);
    if (o.has("ffat")) obj.ffat = resolve(o.at("ffat").string(), directory);
    if (o.has("cubature")) obj.cubature = resolve(o.at("cubature").string(), directory);
    obj.effects.nonlinear = "off";
    if (o.has("nonlinear")) obj.effects.nonlinear = o.at("nonlinear").boolean() ? "on" : "off";
    if (o.has("max_modes")) {
      const long long m = o.at("max_modes").integer();
      if (m < 0) o.at("max_modes").fail("max_modes must be >= 0", "give a count, or 0 for all modes");
      obj.max_modes = int(m);
    }
    obj.transfer = obj.ffat.empty() ? "monopole" : "ffat";
    if (o.has("transfer")) {
      obj.transfer = one_of(o.at("transfer"), {"ffat", "monopole", "volume_monopole"});
      if (obj.transfer == "ffat" && obj.ffat.empty())
        o.at("transfer").fail("transfer \"ffat\" needs the object's \"ffat\" file",
                              "add \"ffat\": \"obj.ffat.h5\" (shellsound transfer) or use \"monopole\"");
    }
    obj.effects.transfer = obj.transfer;
    if (obj.effects.nonlinear == "on" && obj.cubature.empty())
      o.at("nonlinear").fail("nonlinear synthesis needs a cubature file",
                             "add \"cubature\": \"obj.cubature.h5\" (shellsound cubature obj.modes.h5 -o obj.cubature.h5)");
  } else {
    for (const char* k : {"ffat", "cubature", "max_modes", "transfer"})
      if (o.has(k))
        o.at(k).fail(std::string("'") + k + "' belongs to objects given by \"modes\"",
                     std::string("computed objects are asked for through \"effects\" (") + kSchemaHint + ")");
    obj.mesh = parse_mesh(o.at("mesh"), directory);
    if (o.has("kind")) obj.kind = one_of(o.at("kind"), {"shell", "solid"});
    if (!o.has("material")) o.fail("missing key 'material'", "add \"material\": \"steel\" (or another built-in, or a JSON file)");
    obj.material = o.at("material").string();
    if (obj.material.find(".json") != std::string::npos) obj.material = resolve(obj.material, directory);
    if (obj.kind == "shell") {
      if (!o.has("thickness")) o.fail("missing key 'thickness' (a shell's wall, m)", "add \"thickness\": 5e-4");
      obj.thickness = positive(o.at("thickness"), "give the wall thickness in metres");
      if (obj.thickness > 0.05)
        o.at("thickness").fail("a " + std::to_string(obj.thickness) + " m wall is not a thin shell (is it in mm?)",
                               "give the thickness in metres, e.g. 5e-4 for 0.5 mm");
    } else if (o.has("thickness")) {
      o.at("thickness").fail("a solid has no wall thickness", "leave \"thickness\" out for kind \"solid\"");
    }
    if (o.has("effects")) obj.effects = parse_effects(o.at("effects"), sample_rate);
    if (o.has("nonlinear")) {
      const bool on = o.at("nonlinear").boolean();
      if (o.has("effects") && o.at("effects").has("nonlinear"))
        o.at("nonlinear").fail("given twice (here and in effects.nonlinear)", "keep effects.nonlinear only");
      obj.effects.nonlinear = on ? "on" : "off";
    }
    if (obj.kind == "solid" && obj.effects.nonlinear == "on")
      o.at("kind").fail("nonlinear synthesis is for thin shells", "set effects.nonlinear to \"off\" or \"auto\" for a solid");
  }
  if (o.has("pose")) {
    const Node p = o.at("pose");
    p.require_object({"position", "rotation"}, {});
    if (p.has("position")) obj.pose.position = p.at("position").vec3();
    if (p.has("rotation")) obj.pose.rotation = parse_rotation(p.at("rotation"));
  }
  if (o.has("damping")) {
    const Node d = o.at("damping");
    d.array();
    std::set<int> seen;
    for (size_t j = 0; j < d.value.size(); ++j) {
      const Node e = d.at(j);
      e.require_object({"mode", "t60"}, {"mode", "t60"});
      ModeDampingOverride m;
      const long long mode = e.at("mode").integer();
      if (mode < 0 || !seen.insert(int(mode)).second)
        e.at("mode").fail("mode indices must be >= 0 and appear once", "give each elastic mode's 0-based index once");
      m.mode = int(mode);
      m.t60 = positive(e.at("t60"), "give the measured 60 dB decay time in seconds");
      obj.damping.push_back(m);
    }
  }
  if (o.has("radiation_damping")) obj.radiation_damping = o.at("radiation_damping").boolean();
  obj.nonlinear = obj.effects.nonlinear == "on";
  return obj;
}

SceneImpact parse_impact(const Node& m, const std::set<std::string>& names, double duration, const std::string& directory) {
  m.require_object({"object", "time", "vertex", "position", "impulse", "direction", "speed", "impactor", "contact_duration"},
                   {"object", "time"});
  SceneImpact imp;
  imp.object = m.at("object").string();
  if (!names.count(imp.object)) m.at("object").fail("no object named '" + imp.object + "'", "name one of the scene's objects");
  imp.time = m.at("time").number();
  if (!(imp.time >= 0) || !(imp.time < duration))
    m.at("time").fail("impact time " + std::to_string(imp.time) + " s is outside the sound [0, " + std::to_string(duration) +
                          ") s",
                      "strike within the duration, or lengthen \"duration\"");
  if (m.has("vertex") == m.has("position"))
    m.fail(m.has("vertex") ? "give \"vertex\" or \"position\", not both" : "missing key 'vertex' (or 'position')",
           "say where the object is struck: a 0-based vertex, or a body-frame point [x, y, z] (m)");
  if (m.has("vertex")) {
    const long long v = m.at("vertex").integer();
    if (v < 0) m.at("vertex").fail("vertex must be >= 0", "give a 0-based vertex index of the object's mesh");
    imp.vertex = int(v);
  } else {
    imp.has_position = true;
    imp.position = m.at("position").vec3();
  }
  const int ways = int(m.has("speed")) + int(m.has("impulse"));
  if (ways != 1)
    m.fail(ways ? "give \"impulse\" or \"speed\", not both" : "missing key 'impulse' (or 'speed')",
           "give an impulse (N·s: a vector, or a magnitude with \"direction\") or the impactor's relative speed (m/s)");
  if (m.has("direction")) {
    imp.has_direction = true;
    imp.direction = m.at("direction").vec3();
    if (!(imp.direction.norm() > 0)) m.at("direction").fail("the direction is zero", "give a non-zero vector");
    imp.direction.normalize();
  }
  if (m.has("impulse")) {
    const Node j = m.at("impulse");
    if (j.value.is_array()) {
      if (imp.has_direction) m.at("direction").fail("a vector impulse already has a direction", "leave \"direction\" out, or give the impulse as a number");
      imp.has_impulse_vector = true;
      imp.impulse = j.vec3();
    } else {
      imp.impulse_magnitude = j.number();
      if (!(imp.impulse_magnitude > 0)) j.fail("the impulse magnitude must be > 0", "give N·s, e.g. 0.01");
    }
  } else {
    imp.speed = positive(m.at("speed"), "give the impactor's speed towards the surface in m/s");
    if (imp.speed > 100) m.at("speed").fail("a relative speed of " + std::to_string(imp.speed) + " m/s is beyond the contact model",
                                            "give at most 100 m/s");
  }
  if (m.has("impactor")) {
    const Node b = m.at("impactor");
    b.require_object({"mass", "radius", "material"}, {});
    if (b.has("mass")) imp.impactor.mass = positive(b.at("mass"), "give the ball's mass in kg");
    if (b.has("radius")) imp.impactor.radius = positive(b.at("radius"), "give the ball's radius in m");
    if (b.has("material")) {
      imp.impactor.material = b.at("material").string();
      if (imp.impactor.material.find(".json") != std::string::npos) imp.impactor.material = resolve(imp.impactor.material, directory);
      try {
        validate_material(load_material(imp.impactor.material), false);
      } catch (const InputError& e) {
        b.at("material").fail(e.problem(), e.fix());
      }
    }
  }
  if (m.has("contact_duration")) {
    imp.contact_duration = m.at("contact_duration").number();
    if (!(imp.contact_duration >= 0) || imp.contact_duration > 0.05)
      m.at("contact_duration").fail("the contact duration must be in [0, 0.05] s", "give seconds (0: an ideal impulse)");
  }
  return imp;
}

SceneDrop parse_drop(const Node& d, const Scene& s, const std::set<std::string>& names) {
  d.require_object({"object", "time", "height", "rotation", "velocity", "angular_velocity", "ground"}, {"object"});
  SceneDrop drop;
  drop.object = d.at("object").string();
  if (!names.count(drop.object)) d.at("object").fail("no object named '" + drop.object + "'", "name one of the scene's objects");
  if (d.has("time")) {
    drop.time = d.at("time").number();
    if (!(drop.time >= 0) || !(drop.time < s.duration))
      d.at("time").fail("the release time is outside the sound [0, " + std::to_string(s.duration) + ") s",
                        "release within the duration");
  }
  if (d.has("height")) {
    drop.height = d.at("height").number();
    if (!(drop.height >= 0) || drop.height > 100) d.at("height").fail("the height must be in [0, 100] m", "give metres above the ground");
  }
  if (d.has("rotation")) drop.rotation = parse_rotation(d.at("rotation"));
  if (d.has("velocity")) drop.velocity = d.at("velocity").vec3();
  if (d.has("angular_velocity")) drop.angular_velocity = d.at("angular_velocity").vec3();
  if (d.has("ground")) {
    const Node g = d.at("ground");
    g.require_object({"restitution", "friction"}, {});
    if (g.has("restitution")) {
      drop.restitution = g.at("restitution").number();
      if (!(drop.restitution >= 0 && drop.restitution <= 1)) g.at("restitution").fail("must be in [0, 1]", "give a coefficient of restitution");
    }
    if (g.has("friction")) {
      drop.friction = g.at("friction").number();
      if (!(drop.friction >= 0 && drop.friction <= 2)) g.at("friction").fail("must be in [0, 2]", "give a friction coefficient");
    }
  }
  return drop;
}

}  // namespace

Scene parse_scene(const std::string& text, const std::string& file, const std::string& directory) {
  json doc;
  try {
    doc = json::parse(text);
  } catch (const json::parse_error& e) {
    throw InputError(file + ": not valid JSON (" + std::string(e.what()) + ")", "fix the JSON syntax at that byte");
  }
  Scene s;
  s.path = file;
  s.directory = directory;
  const Node root{doc, "", file};
  root.require_object({"sample_rate", "duration", "objects", "impacts", "drops", "listener", "listeners", "sum", "gain",
                       "schema_version"},
                      {"objects"});
  if (root.has("schema_version")) {
    const long long v = root.at("schema_version").integer();
    if (v != 1 && v != 2) root.at("schema_version").fail("unknown scene schema " + std::to_string(v), "use 2 (or 1), or leave it out");
    s.schema_version = int(v);
  }
  if (root.has("sample_rate")) {
    const long long rate = root.at("sample_rate").integer();
    if (!supported_sample_rate(int(rate)))
      root.at("sample_rate").fail("sample rate " + std::to_string(rate) + " Hz is not supported", "use 44100, 48000 or 96000");
    s.sample_rate = int(rate);
  }
  if (root.has("duration")) {
    s.duration = root.at("duration").number();
    if (!(s.duration > 0) || s.duration > 3600)
      root.at("duration").fail("duration must be in (0, 3600] s", "give the length of the sound in seconds");
  }
  if (root.has("sum")) {
    s.sum = root.at("sum").string();
    if (s.sum != "phase" && s.sum != "magnitude")
      root.at("sum").fail("unknown sum '" + s.sum + "'", "use \"phase\" (default) or \"magnitude\" (Harmonic Shells)");
  }
  if (root.has("gain")) {
    s.gain = root.at("gain").number();
    if (!(s.gain > 0)) root.at("gain").fail("gain must be > 0", "give a positive factor (1: pascals)");
  }

  const Node objects = root.at("objects");
  if (objects.array().empty()) objects.fail("no objects", "list at least one object");
  std::set<std::string> names;
  for (size_t i = 0; i < objects.value.size(); ++i) {
    const Node o = objects.at(i);
    SceneObject obj = parse_object(o, directory, s.sample_rate);
    if (obj.name.empty() || !names.insert(obj.name).second)
      o.at("name").fail("object names must be non-empty and unique", "give every object its own name");
    s.objects.push_back(obj);
  }

  if (!root.has("impacts") && !root.has("drops"))
    root.fail("nothing strikes: neither 'impacts' nor 'drops'", "add \"impacts\": [...] or \"drops\": [...]");
  if (root.has("impacts")) {
    const Node impacts = root.at("impacts");
    impacts.array();
    for (size_t i = 0; i < impacts.value.size(); ++i) s.impacts.push_back(parse_impact(impacts.at(i), names, s.duration, directory));
  }
  if (root.has("drops")) {
    const Node drops = root.at("drops");
    drops.array();
    std::set<std::string> dropped;
    for (size_t i = 0; i < drops.value.size(); ++i) {
      s.drops.push_back(parse_drop(drops.at(i), s, names));
      if (!dropped.insert(s.drops.back().object).second)
        drops.at(i).at("object").fail("this object is already dropped", "drop each object once");
    }
  }
  // Objects from precomputed artifacts keep v1's vector impulses at vertices.
  for (size_t i = 0; i < s.impacts.size(); ++i) {
    const SceneImpact& imp = s.impacts[i];
    const Node m = root.at("impacts").at(i);
    if (s.object(imp.object).from_artifacts() && (imp.has_position || imp.speed > 0))
      m.fail("object '" + imp.object + "' is given by precomputed \"modes\": strike it at a \"vertex\" with an \"impulse\"",
             "use \"vertex\" and \"impulse\", or describe the object by \"mesh\"");
  }
  // gmsh numbers a generated mesh's vertices its own way (not a stable name for a point; and
  // checking the index would mean meshing before any error could be reported): generated
  // objects are struck at positions. The icosphere is numbered by shellsound itself.
  for (size_t i = 0; i < s.impacts.size(); ++i) {
    const SceneObject& o = s.object(s.impacts[i].object);
    if (!s.impacts[i].has_position && !o.mesh.generator.empty() && o.mesh.generator != "icosphere")
      root.at("impacts").at(i).at("vertex").fail(
          "object '" + o.name + "' is generated by gmsh (" + o.mesh.generator + "), whose vertex numbering is its own",
          "strike it at a body-frame \"position\" [x, y, z] (m), or write the mesh with shellsound mesh ... -o " + o.name +
              ".obj and give that file as \"mesh\"");
  }
  for (const auto& d : s.drops)
    if (s.object(d.object).from_artifacts())
      root.at("drops").fail("object '" + d.object + "' is given by precomputed \"modes\": drops need its mesh and material",
                            "describe the object by \"mesh\", \"material\" and \"thickness\"");

  if (root.has("listener") == root.has("listeners"))
    root.fail(root.has("listener") ? "give \"listener\" or \"listeners\", not both" : "missing key 'listeners' (or 'listener')",
              "add \"listeners\": [{\"position\": [x, y, z]}] (one or two: mono or stereo)");
  if (root.has("listener")) {
    const Node listener = root.at("listener");
    listener.require_object({"position"}, {"position"});
    s.listeners.push_back(listener.at("position").vec3());
  } else {
    const Node ls = root.at("listeners");
    if (ls.array().empty() || ls.value.size() > 2) ls.fail("expected one or two listeners", "give [{\"position\": [...]}] or two of them");
    for (size_t i = 0; i < ls.value.size(); ++i) {
      const Node l = ls.at(i);
      l.require_object({"position"}, {"position"});
      s.listeners.push_back(l.at("position").vec3());
    }
  }
  return s;
}

Scene read_scene(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot read the scene file", "check the path");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_scene(ss.str(), path, std::filesystem::path(path).parent_path().string());
}

}  // namespace shellsound
