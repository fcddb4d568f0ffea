#include "synthesis/drop_cache.h"

#include <nlohmann/json.hpp>

#include <fstream>
#include <stdexcept>
#include <vector>

#include "common/atomic_file.h"

namespace shellsound {
namespace {

using json = nlohmann::json;

json drop_json(const DropResult& r) {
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

DropResult drop_from_json(const json& j) {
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

}  // namespace

void write_cached_drop(const DropResult& drop, const std::string& path) {
  write_text_atomically(path, drop_json(drop).dump());  // doubles round-trip exactly
}

DropResult read_cached_drop(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot read");
  return drop_from_json(json::parse(in));
}

}  // namespace shellsound
