#pragma once
// Scene file (JSON; docs/scene-format.md, the schema docs/scene.schema.json). Version 2 describes
// objects by their mesh (a file or a `shellsound mesh` generator), material and thickness, and asks
// for effects; the planner (synthesis/planner.h) decides what must be computed for them. Version 1
// scenes, whose objects name precomputed artifacts ("modes", "ffat", "cubature"), stay valid:
// `"nonlinear": true` means effects.nonlinear "on", `listener` means listeners[0].
//
// Every key is checked: an unknown key, a wrong type or a value out of range is an InputError
// naming its JSON path (e.g. "/impacts/0/vertex"). Relative paths are taken relative to the scene
// file's directory. Parsing reads no artifact: it is fast and happens before any computation.
#include <Eigen/Core>
#include <map>
#include <string>
#include <vector>

namespace shellsound {

// Where an object's surface comes from: a mesh file, or a generator with its parameters
// (metres; "triangles" or "edge_length" set the resolution).
struct SceneMesh {
  std::string file;                            // .obj .stl .ply .msh, or
  std::string generator;                       // sphere icosphere plate disc can bowl cymbal
  std::map<std::string, double> parameters;    // generator parameters, e.g. radius, height, triangles
  std::string units;                           // the file's length unit: "" (metres, checked), m, cm, mm
  bool given() const { return !file.empty() || !generator.empty(); }
};

// x_world = rotation · x_body + position.
struct ScenePose {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d to_body(const Eigen::Vector3d& x_world) const { return rotation.transpose() * (x_world - position); }
};

// A measured decay time replaces a mode's damping: amplitude e^{-d t/2} falls 60 dB in T60, so
// d = 2 ln(1000) / T60.
struct ModeDampingOverride {
  int mode = 0;
  double t60 = 0;  // s
};

struct ObjectEffects {
  std::string nonlinear = "auto";  // "on" | "off" | "auto" (planner: peak deflection over thickness)
  // "auto" (maps for the modes the budget buys, the estimate for the rest) | "ffat" (every mode
  // mapped) | "estimate" (the fallback alone) | "monopole" | "volume_monopole"
  std::string transfer = "auto";
  double transfer_budget = -1;     // s of FFAT maps "auto" may spend; < 0: the planner's default
  double band_lo = 0, band_hi = 0; // Hz; band_hi 0: up to Nyquist (and the planner's mode cap)
  int max_modes = 0;               // 0: the planner's default cap
};

struct SceneObject {
  std::string name;
  // v1: precomputed artifacts (ffat and cubature optional "").
  std::string modes, ffat, cubature;
  // v2: what the artifacts are computed from.
  SceneMesh mesh;
  std::string kind = "shell";         // "shell" | "solid"
  std::string material;               // built-in name or JSON path
  double thickness = 0;               // m (shells)
  ScenePose pose;
  std::vector<ModeDampingOverride> damping;
  ObjectEffects effects;
  bool radiation_damping = true;      // add the maps' d_rad,i to the material damping
  int max_modes = 0;                  // v1: use the first max_modes modes (0: all)
  // v1 compatibility, derived from effects.
  bool nonlinear = false;             // effects.nonlinear == "on"
  std::string transfer;               // the v1 resolved transfer model
  bool from_artifacts() const { return !modes.empty(); }
};

// What strikes: a ball of this mass, radius and material (default a 10 mm steel ball).
struct Impactor {
  double mass = 0;          // kg; 0: from radius and material density
  double radius = 0.005;    // m
  std::string material = "steel";
};

struct SceneImpact {
  std::string object;
  double time = 0;                    // s, in [0, duration)
  int vertex = -1;                    // 0-based vertex of the object's mesh, or
  bool has_position = false;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();   // body frame: the nearest vertex is struck
  // The impulse J (N·s): given as a vector, or as a magnitude along `direction` (default: against
  // the vertex normal), or from the impactor's relative `speed` (m/s).
  bool has_impulse_vector = false;
  Eigen::Vector3d impulse = Eigen::Vector3d::Zero();
  double impulse_magnitude = 0;
  bool has_direction = false;
  Eigen::Vector3d direction = Eigen::Vector3d::Zero();
  double speed = 0;
  Impactor impactor;
  double contact_duration = -1;       // s; < 0: from the contact model (synthesis/contact.h); 0: an ideal impulse
  std::string source = "scene";       // "scene" or "drop N" (impacts made by a drop)
};

struct SceneDrop {
  std::string object;
  double time = 0;                    // release time, s
  double height = 0.3;                // m: lowest point above the ground at release
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();  // initial pose (body -> world)
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero(), angular_velocity = Eigen::Vector3d::Zero();
  double restitution = 0.4, friction = 0.3;
};

struct Scene {
  std::string path, directory;        // the file and the directory relative paths refer to
  int schema_version = 2;
  int sample_rate = 44100;
  double duration = 2.0;              // s
  std::vector<SceneObject> objects;
  std::vector<SceneImpact> impacts;
  std::vector<SceneDrop> drops;
  std::vector<Eigen::Vector3d> listeners;  // 1 or 2 (channels), world frame, m
  std::string sum = "phase";          // "phase" | "magnitude"
  double gain = 1.0;                  // output = gain × pressure (Pa); recorded when != 1
  int num_samples() const;
  const SceneObject& object(const std::string& name) const;
  int object_index(const std::string& name) const;
};

Scene read_scene(const std::string& path);
Scene parse_scene(const std::string& json_text, const std::string& path_for_messages, const std::string& directory);

// R from an axis (any length > 0) and an angle in degrees.
Eigen::Matrix3d rotation_from_axis_angle(const Eigen::Vector3d& axis, double angle_deg);

}  // namespace shellsound
