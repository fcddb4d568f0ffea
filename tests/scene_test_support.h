#pragma once
// Helpers shared by the scene tests: a fresh temporary directory and a scene written into it.
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "synthesis/scene.h"

namespace shellsound_test {

inline std::filesystem::path fresh_dir(const std::string& name) {
  const std::filesystem::path d =
      std::filesystem::temp_directory_path() / ("shellsound_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

// Writes `text` as dir/scene.json and reads it back as a scene (relative paths from dir).
inline shellsound::Scene scene_in(const std::filesystem::path& dir, const std::string& text) {
  std::ofstream(dir / "scene.json") << text;
  return shellsound::read_scene((dir / "scene.json").string());
}

}  // namespace shellsound_test
