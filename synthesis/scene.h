#pragma once
// Scene file v1 (JSON; the schema is published in README.md, "Scene file"): objects that name
// precomputed artifacts, impacts, one listener. Every key is checked: an unknown key, a wrong type
// or a value out of range is an InputError naming its JSON path (e.g. "/impacts/0/vertex").
// Relative paths are taken relative to the scene file's directory.
#include <Eigen/Core>
#include <string>
#include <vector>

namespace shellsound {

struct SceneObject {
  std::string name;
  std::string modes, ffat, cubature;  // paths; ffat and cubature optional ("")
  bool nonlinear = false;
  std::string transfer;               // "ffat" (default when ffat is given) | "monopole" | "volume_monopole"
  bool radiation_damping = true;      // add the maps' d_rad,i to the material damping
  int max_modes = 0;                  // use the first max_modes modes (0: all)
};

struct SceneImpact {
  std::string object;
  double time = 0;                    // s, in [0, duration)
  int vertex = -1;                    // 0-based vertex of the object's mesh
  Eigen::Vector3d impulse = Eigen::Vector3d::Zero();  // N·s, applied to that vertex
};

struct Scene {
  std::string path, directory;        // the file and the directory relative paths refer to
  int sample_rate = 44100;
  double duration = 2.0;              // s
  std::vector<SceneObject> objects;
  std::vector<SceneImpact> impacts;
  Eigen::Vector3d listener = Eigen::Vector3d::Zero();  // m, the objects' frame
  std::string sum = "phase";          // "phase" | "magnitude"
  double gain = 1.0;                  // output = gain × pressure (Pa); recorded when != 1
  int num_samples() const;
  const SceneObject& object(const std::string& name) const;
};

Scene read_scene(const std::string& path);
Scene parse_scene(const std::string& json_text, const std::string& path_for_messages, const std::string& directory);

}  // namespace shellsound
