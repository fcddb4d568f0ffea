#include "synthesis/scene.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "common/error.h"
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
    if (!value.is_object()) fail("expected an object", "write {...} here (see README, \"Scene file\")");
    for (auto it = value.begin(); it != value.end(); ++it)
      if (!allowed.count(it.key())) {
        std::string list;
        for (const auto& k : allowed) list += (list.empty() ? "" : ", ") + k;
        fail("unknown key '" + it.key() + "'", "use only " + list);
      }
    for (const auto& k : required)
      if (!value.contains(k)) fail("missing key '" + k + "'", "add \"" + k + "\" (see README, \"Scene file\")");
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

const SceneObject& Scene::object(const std::string& name) const {
  for (const auto& o : objects)
    if (o.name == name) return o;
  throw std::logic_error("scene: no object " + name);
}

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
  root.require_object({"sample_rate", "duration", "objects", "impacts", "listener", "sum", "gain", "schema_version"},
                      {"objects", "impacts", "listener"});
  if (root.has("schema_version") && root.at("schema_version").integer() != 1)
    root.at("schema_version").fail("this is scene schema v1", "set \"schema_version\": 1 or leave it out");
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
    o.require_object({"name", "modes", "ffat", "cubature", "nonlinear", "transfer", "radiation_damping", "max_modes"},
                     {"name", "modes"});
    SceneObject obj;
    obj.name = o.at("name").string();
    if (obj.name.empty() || !names.insert(obj.name).second)
      o.at("name").fail("object names must be non-empty and unique", "give every object its own name");
    obj.modes = resolve(o.at("modes").string(), directory);
    if (o.has("ffat")) obj.ffat = resolve(o.at("ffat").string(), directory);
    if (o.has("cubature")) obj.cubature = resolve(o.at("cubature").string(), directory);
    if (o.has("nonlinear")) obj.nonlinear = o.at("nonlinear").boolean();
    if (o.has("radiation_damping")) obj.radiation_damping = o.at("radiation_damping").boolean();
    if (o.has("max_modes")) {
      const long long m = o.at("max_modes").integer();
      if (m < 0) o.at("max_modes").fail("max_modes must be >= 0", "give a count, or 0 for all modes");
      obj.max_modes = int(m);
    }
    obj.transfer = obj.ffat.empty() ? "monopole" : "ffat";
    if (o.has("transfer")) {
      obj.transfer = o.at("transfer").string();
      if (obj.transfer != "ffat" && obj.transfer != "monopole" && obj.transfer != "volume_monopole")
        o.at("transfer").fail("unknown transfer model '" + obj.transfer + "'", "use ffat, monopole or volume_monopole");
      if (obj.transfer == "ffat" && obj.ffat.empty())
        o.at("transfer").fail("transfer \"ffat\" needs the object's \"ffat\" file",
                              "add \"ffat\": \"obj.ffat.h5\" (shellsound transfer) or use \"monopole\"");
    }
    if (obj.nonlinear && obj.cubature.empty())
      o.at("nonlinear").fail("nonlinear synthesis needs a cubature file",
                             "add \"cubature\": \"obj.cubature.h5\" (shellsound cubature obj.modes.h5 -o obj.cubature.h5)");
    s.objects.push_back(obj);
  }

  const Node impacts = root.at("impacts");
  impacts.array();
  for (size_t i = 0; i < impacts.value.size(); ++i) {
    const Node m = impacts.at(i);
    m.require_object({"object", "time", "vertex", "impulse"}, {"object", "time", "vertex", "impulse"});
    SceneImpact imp;
    imp.object = m.at("object").string();
    if (!names.count(imp.object)) m.at("object").fail("no object named '" + imp.object + "'", "name one of the scene's objects");
    imp.time = m.at("time").number();
    if (!(imp.time >= 0) || !(imp.time < s.duration))
      m.at("time").fail("impact time " + std::to_string(imp.time) + " s is outside the sound [0, " +
                            std::to_string(s.duration) + ") s",
                        "strike within the duration, or lengthen \"duration\"");
    const long long v = m.at("vertex").integer();
    if (v < 0) m.at("vertex").fail("vertex must be >= 0", "give a 0-based vertex index of the object's mesh");
    imp.vertex = int(v);
    imp.impulse = m.at("impulse").vec3();
    s.impacts.push_back(imp);
  }

  const Node listener = root.at("listener");
  listener.require_object({"position"}, {"position"});
  s.listener = listener.at("position").vec3();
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
