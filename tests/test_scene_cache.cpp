// The artifact cache behind scenes (issue "Scenes"): a rerun with nothing changed computes
// nothing and gives a bit-identical sound; moving only the listener recomputes nothing but the
// synthesis; changing the material recomputes the modes and everything after them; a corrupt
// cached file is replaced, never used. Drops (Bullet) become impacts in a scene.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include "synthesis/scene.h"
#include "synthesis/scene_pipeline.h"
#include "tests/scene_test_support.h"

namespace fs = std::filesystem;
using namespace shellsound;
using shellsound_test::fresh_dir;
using shellsound_test::scene_in;

namespace {

// A nonlinear plate (generated mesh, so every stage is cached: mesh, modes, cubature), struck
// hard, heard by one listener.
std::string plate_scene(const std::string& material, const std::string& listener) {
  return R"({"duration": 0.15, "objects": [{"name": "plate",
      "mesh": {"generator": "plate", "a": 0.12, "b": 0.09, "triangles": 1000},
      "material": ")" + material + R"(", "thickness": 1e-3,
      "effects": {"nonlinear": "on", "transfer": "monopole", "max_modes": 20}}],
    "impacts": [{"object": "plate", "time": 0.01, "position": [0.03, 0.02, 0], "impulse": 0.02, "direction": [0, 0, -1]}],
    "listeners": [{"position": )" + listener + "}]}";
}

// A small reduced model so that the test trains its cubature in seconds.
PipelineOptions small_options(const fs::path& cache) {
  PipelineOptions o;
  o.cache_directory = cache.string();
  o.settings.nonlinear_modes = 8;
  o.settings.derivative_sources = 2;
  o.settings.cubature_max_points = 60;
  o.settings.cubature_poses = 40;
  o.settings.cubature_tolerance = 0.2;
  return o;
}

std::map<std::string, bool> hit_by_stage(const SceneResult& r) {
  std::map<std::string, bool> m;
  for (const auto& e : r.cache) m[e.stage] = e.hit;
  return m;
}

bool identical(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

}  // namespace

TEST(SceneCache, RerunHitsOnlyMovingTheListenerRecomputesNothingMaterialRecomputesModesAndAfter) {
  const fs::path dir = fresh_dir("scene_cache");
  const PipelineOptions opt = small_options(dir / "cache");
  const std::string here = "[0.06, 0.045, 0.4]", there = "[-0.3, 0.2, 0.25]";

  const SceneResult first = run_scene(scene_in(dir, plate_scene("steel", here)), opt);
  auto hits = hit_by_stage(first);
  ASSERT_EQ(first.cache.size(), 3u);  // mesh, modes, cubature
  EXPECT_FALSE(hits["mesh"]);
  EXPECT_FALSE(hits["modes"]);
  EXPECT_FALSE(hits["cubature"]);
  ASSERT_TRUE(first.objects.at(0).nonlinear);

  const SceneResult again = run_scene(scene_in(dir, plate_scene("steel", here)), opt);
  for (const auto& e : again.cache) EXPECT_TRUE(e.hit) << e.stage << " recomputed on an unchanged rerun";
  EXPECT_TRUE(identical(first.channels[0], again.channels[0])) << "the rerun's sound is not bit-identical";

  const SceneResult moved = run_scene(scene_in(dir, plate_scene("steel", there)), opt);
  for (const auto& e : moved.cache) EXPECT_TRUE(e.hit) << e.stage << " recomputed for a moved listener";
  EXPECT_FALSE(identical(first.channels[0], moved.channels[0]));

  const SceneResult brass = run_scene(scene_in(dir, plate_scene("brass", here)), opt);
  hits = hit_by_stage(brass);
  EXPECT_TRUE(hits["mesh"]);
  EXPECT_FALSE(hits["modes"]);
  EXPECT_FALSE(hits["cubature"]);
  std::printf("first run %.2f s, rerun %.2f s (hits only), moved listener %.2f s, new material %.2f s\n", first.seconds,
              again.seconds, moved.seconds, brass.seconds);
  fs::remove_all(dir);
}

TEST(SceneCache, ACorruptCachedFileIsReplacedNotUsed) {
  const fs::path dir = fresh_dir("scene_cache_corrupt");
  const PipelineOptions opt = small_options(dir / "cache");
  const std::string text = plate_scene("steel", "[0.06, 0.045, 0.4]");
  const SceneResult first = run_scene(scene_in(dir, text), opt);
  std::string modes;
  for (const auto& e : first.cache)
    if (e.stage == "modes") modes = e.path;
  ASSERT_TRUE(fs::exists(modes));
  // Truncate it to garbage.
  std::ofstream(modes, std::ios::binary | std::ios::trunc) << "not an HDF5 file";
  const SceneResult again = run_scene(scene_in(dir, text), opt);
  bool replaced = false;
  for (const auto& e : again.cache)
    if (e.stage == "modes") {
      replaced = !e.hit && e.note.find("unreadable") != std::string::npos;
      std::printf("modes: %s (%s)\n", e.hit ? "hit" : "miss", e.note.c_str());
    }
  EXPECT_TRUE(replaced);
  EXPECT_TRUE(identical(first.channels[0], again.channels[0]));  // recomputed with the same seed: same sound

  // One flipped byte in the cached mesh fails its checksum: the mesh is made again.
  std::string mesh;
  for (const auto& e : first.cache)
    if (e.stage == "mesh") mesh = e.path;
  {
    std::fstream f(mesh, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(100);
    f.put('\x7f');
  }
  const SceneResult third = run_scene(scene_in(dir, text), opt);
  for (const auto& e : third.cache)
    if (e.stage == "mesh") {
      std::printf("mesh: %s (%s)\n", e.hit ? "hit" : "miss", e.note.c_str());
      EXPECT_FALSE(e.hit);
      EXPECT_NE(e.note.find("checksum"), std::string::npos);
    } else {
      EXPECT_TRUE(e.hit) << e.stage;  // the same mesh again: everything downstream is still valid
    }
  EXPECT_TRUE(identical(first.channels[0], third.channels[0]));
  fs::remove_all(dir);
}

// A dropped bowl: Bullet's contacts become impacts in the body frame; silence until the first
// contact, sound after it, and the listener direction follows the bowl (two listeners differ).
TEST(SceneDrop, ADroppedBowlSoundsOnlyAfterItLands) {
  const fs::path dir = fresh_dir("scene_drop");
  const std::string text = R"({"duration": 0.6, "objects": [{"name": "bowl",
      "mesh": {"generator": "bowl", "rim_radius": 0.06, "depth": 0.04, "triangles": 1500},
      "material": "steel", "thickness": 1e-3, "effects": {"nonlinear": "off", "transfer": "monopole", "max_modes": 20}}],
    "drops": [{"object": "bowl", "time": 0.05, "height": 0.1, "rotation": {"axis": [1, 0, 0], "angle_deg": 15}}],
    "listeners": [{"position": [0.4, 0, 0.2]}, {"position": [-0.4, 0, 0.2]}]})";
  PipelineOptions opt;
  opt.cache_directory = (dir / "cache").string();
  const SceneResult r = run_scene(scene_in(dir, text), opt);
  ASSERT_EQ(r.objects.size(), 1u);
  ASSERT_GT(r.objects[0].impacts, 0);
  // Free fall from 0.1 m (lowest point) after release at 0.05 s: contact at 0.05 + sqrt(2h/g).
  const double landing = 0.05 + std::sqrt(2 * 0.1 / 9.81);
  const int n_land = int(landing * r.sample_rate);
  double before = 0, after = 0;
  for (int n = 0; n < int(r.channels[0].size()); ++n)
    (n < n_land - 200 ? before : after) = std::max(n < n_land - 200 ? before : after, std::abs(r.channels[0][size_t(n)]));
  std::printf("%d impacts; peak before landing (%.3f s) %.3g Pa, after %.3g Pa\n", r.objects[0].impacts, landing, before, after);
  EXPECT_EQ(before, 0.0);
  EXPECT_GT(after, 0.0);
  EXPECT_FALSE(identical(r.channels[0], r.channels[1]));
  // The drop is cached like every precomputation: a rerun hits only and sounds the same.
  const SceneResult again = run_scene(scene_in(dir, text), opt);
  bool drop_cached = false;
  for (const auto& e : again.cache) {
    EXPECT_TRUE(e.hit) << e.stage;
    drop_cached |= e.stage == "drop" && e.hit;
  }
  EXPECT_TRUE(drop_cached);
  EXPECT_TRUE(identical(r.channels[0], again.channels[0]));
  EXPECT_TRUE(identical(r.channels[1], again.channels[1]));
  fs::remove_all(dir);
}

// kind "solid": quadratic tetrahedra (deal.II) from the closed surface, synthesized linearly.
TEST(SceneSolid, ASolidObjectIsMeshedSolvedAndHeard) {
  const fs::path dir = fresh_dir("scene_solid");
  const std::string text = R"({"duration": 0.2, "objects": [{"name": "ball",
      "mesh": {"generator": "icosphere", "radius": 0.15, "subdivisions": 2},
      "kind": "solid", "material": "glass", "effects": {"nonlinear": "auto", "transfer": "monopole", "max_modes": 8}}],
    "impacts": [{"object": "ball", "time": 0.01, "vertex": 0, "speed": 1.0}],
    "listeners": [{"position": [0.5, 0.1, 0.2]}]})";
  PipelineOptions opt;
  opt.cache_directory = (dir / "cache").string();
  const SceneResult r = run_scene(scene_in(dir, text), opt);
  ASSERT_EQ(r.objects.size(), 1u);
  EXPECT_EQ(r.objects[0].kind, "solid");
  EXPECT_FALSE(r.objects[0].nonlinear);
  EXPECT_EQ(r.objects[0].modes, 8);
  ASSERT_EQ(r.objects[0].contacts.size(), 1u);
  std::printf("%s\n", r.objects[0].contacts[0].c_str());
  EXPECT_NE(r.objects[0].contacts[0].find("Hertz"), std::string::npos);  // a solid is a half-space for the ball
  EXPECT_GT(r.peak_pascal, 0);
  fs::remove_all(dir);
}

// A measured T60 replaces a mode's damping: one mode, struck once, decays 60 dB in T60.
TEST(SceneDamping, AT60OverrideSetsTheModesDecay) {
  const fs::path dir = fresh_dir("scene_t60");
  const double t60 = 0.4;
  char text[1200];
  std::snprintf(text, sizeof text, R"({"duration": 0.6, "objects": [{"name": "plate",
      "mesh": {"generator": "plate", "a": 0.12, "b": 0.09, "triangles": 800},
      "material": "steel", "thickness": 1e-3, "damping": [{"mode": 0, "t60": %g}],
      "effects": {"nonlinear": "off", "transfer": "monopole", "max_modes": 1}}],
    "impacts": [{"object": "plate", "time": 0.0, "position": [0.0, 0.0, 0], "impulse": 0.001, "direction": [0, 0, -1],
                 "contact_duration": 0}],
    "listeners": [{"position": [0.06, 0.045, 0.5]}]})",
                t60);
  PipelineOptions opt;
  opt.cache_directory = (dir / "cache").string();
  const SceneResult r = run_scene(scene_in(dir, text), opt);
  ASSERT_EQ(r.objects.at(0).modes, 1);
  // Envelope: the peak |p| in two windows 0.2 s apart falls by 60 dB × 0.2 / T60.
  const std::vector<double>& p = r.channels[0];
  auto peak = [&](double t0) {
    double m = 0;
    for (int n = int(t0 * r.sample_rate); n < int((t0 + 0.02) * r.sample_rate); ++n) m = std::max(m, std::abs(p[size_t(n)]));
    return m;
  };
  const double drop_db = 20 * std::log10(peak(0.1) / peak(0.3));
  std::printf("T60 %.2f s: %.2f dB over 0.2 s (expected %.2f dB)\n", t60, drop_db, 60 * 0.2 / t60);
  EXPECT_NEAR(drop_db, 60 * 0.2 / t60, 0.3);
  fs::remove_all(dir);
}
