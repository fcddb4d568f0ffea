// The example scenes of docs/examples: every one is read by the scene reader (the schema test,
// tests/check_scene_schema.py, checks them against docs/scene.schema.json), and
// default.scene.json is the built-in default scene that `shellsound demo` renders.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <string>

#include "synthesis/scene.h"
#include "synthesis/synth.h"

namespace fs = std::filesystem;
using namespace shellsound;

TEST(SceneExamples, EveryExampleIsAValidScene) {
  const fs::path examples = fs::path(SHELLSOUND_SOURCE_DIR) / "docs" / "examples";
  int read = 0;
  for (const auto& e : fs::directory_iterator(examples)) {
    const std::string name = e.path().filename().string();
    if (name.size() < 11 || name.substr(name.size() - 11) != ".scene.json") continue;
    EXPECT_NO_THROW(read_scene(e.path().string())) << name;
    ++read;
  }
  EXPECT_GE(read, 2);
}

TEST(SceneExamples, TheDefaultExampleIsTheBuiltInDefaultScene) {
  std::ifstream f(fs::path(SHELLSOUND_SOURCE_DIR) / "docs" / "examples" / "default.scene.json");
  ASSERT_TRUE(f) << "docs/examples/default.scene.json is missing";
  const nlohmann::json example = nlohmann::json::parse(f);
  EXPECT_EQ(example, nlohmann::json::parse(default_scene_json()))
      << "regenerate it: write default_scene_json() (synthesis/synth.cpp) to docs/examples/default.scene.json";
}
