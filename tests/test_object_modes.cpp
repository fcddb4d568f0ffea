// The one way to compute modes (modal/object_modes.h): a mesh in two pieces gets the same modes
// and no warning whether `shellsound modes` or a scene computes them (six rigid modes a piece).
#include <gtest/gtest.h>
#include <spdlog/sinks/ostream_sink.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "common/error.h"
#include "meshes/generators.h"
#include "meshes/mesh_io.h"
#include "modal/modal_model.h"
#include "modal/object_modes.h"
#include "synthesis/scene_pipeline.h"
#include "tests/scene_test_support.h"

namespace fs = std::filesystem;
using namespace shellsound;

namespace {

// Two steel plates of different sizes 0.3 m apart: one mesh, two connected pieces, no
// degenerate pair between them (their frequencies differ).
TriMesh two_plates() {
  MeshSize size;
  size.triangles = 500;
  const TriMesh a = make_plate(0.12, 0.09, size), b = make_plate(0.10, 0.07, size);
  TriMesh m;
  m.vertices.resize(a.num_vertices() + b.num_vertices(), 3);
  m.vertices << a.vertices, b.vertices.rowwise() + Eigen::RowVector3d(0.3, 0, 0);
  m.triangles.resize(a.num_triangles() + b.num_triangles(), 3);
  m.triangles << a.triangles, b.triangles.array() + a.num_vertices();
  return m;
}

std::string read_text(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

}  // namespace

TEST(ObjectModes, TwoPiecesGetTheSameModesAndNoWarningInASceneAsOnTheCommandLine) {
  const fs::path dir = shellsound_test::fresh_dir("object_modes_two_pieces");
  write_mesh(two_plates(), (dir / "plates.obj").string());

  // The scene's modes, with every log line captured.
  std::ostringstream log;
  const auto previous = spdlog::default_logger();
  spdlog::set_default_logger(std::make_shared<spdlog::logger>("capture", std::make_shared<spdlog::sinks::ostream_sink_mt>(log)));
  const Scene scene = shellsound_test::scene_in(dir, R"({"duration": 0.05,
    "objects": [{"name": "plates", "mesh": "plates.obj", "kind": "shell", "material": "steel", "thickness": 1e-3,
                 "effects": {"nonlinear": "off", "transfer": "monopole", "band": [20, 3000], "max_modes": 40}}],
    "impacts": [{"object": "plates", "time": 0.01, "vertex": 5, "impulse": [0, 0, -0.001]}],
    "listeners": [{"position": [0.2, 0.05, 0.5]}]})");
  PipelineOptions opt;
  opt.cache_directory = (dir / "cache").string();
  const SceneResult result = run_scene(scene, opt);
  spdlog::set_default_logger(previous);
  const std::string scene_log = log.str();
  std::string modes_file;
  for (const auto& e : fs::directory_iterator(dir / "cache"))
    if (e.path().filename().string().rfind("modes-", 0) == 0) modes_file = e.path().string();
  ASSERT_FALSE(modes_file.empty());
  const ModalModel in_scene = read_modal_model(modes_file);

  // The command line's, for as many modes.
  const fs::path out = dir / "plates.modes.h5", err = dir / "modes.stderr";
  const std::string cmd = std::string(SHELLSOUND_BINARY) + " modes " + (dir / "plates.obj").string() +
                          " --material steel --thickness 1e-3 --modes " + std::to_string(in_scene.num_modes()) +
                          " -o " + out.string() + " > /dev/null 2> " + err.string();
  ASSERT_EQ(std::system(cmd.c_str()), 0) << read_text(err);
  const std::string cli_log = read_text(err);
  const ModalModel on_command_line = read_modal_model(out.string());

  std::printf("two pieces: %d modes, %d and %d rigid modes removed; lowest %.2f Hz\n", in_scene.num_modes(),
              in_scene.rigid_modes_removed, on_command_line.rigid_modes_removed, in_scene.frequency_hz(0));
  EXPECT_EQ(in_scene.rigid_modes_removed, 12);
  EXPECT_EQ(on_command_line.rigid_modes_removed, 12);
  ASSERT_GT(in_scene.num_modes(), 5);
  ASSERT_EQ(on_command_line.num_modes(), in_scene.num_modes());
  for (int i = 0; i < in_scene.num_modes(); ++i)
    EXPECT_NEAR(in_scene.frequency_hz(i), on_command_line.frequency_hz(i), 1e-7 * on_command_line.frequency_hz(i)) << i;
  EXPECT_EQ(scene_log.find("[warning]"), std::string::npos) << scene_log;
  EXPECT_EQ(cli_log.find("[warning]"), std::string::npos) << cli_log;
  EXPECT_TRUE(result.warnings.empty());
  fs::remove_all(dir);
}

// A solid needs a closed surface: the one way refuses an open one by name, with the fix.
TEST(ObjectModes, ASolidOfAnOpenSurfaceIsRefused) {
  MeshSize size;
  size.triangles = 200;
  const TriMesh plate = make_plate(0.1, 0.1, size);
  ObjectModesOptions o;
  o.solid = true;
  o.source = "the plate";
  const Material steel = object_material("steel", 0, false);
  try {
    compute_object_modes(plate, false, steel, o);
    FAIL() << "an open surface's solid was computed";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.problem()).find("the plate: a solid needs a closed surface"), std::string::npos) << e.problem();
  }
}
