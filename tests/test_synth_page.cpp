// `shellsound synth` end to end through the real command line: a small v2 scene (a steel plate
// struck twice, heard in stereo) rendered with --compare into its WAVs, spectrograms, report and
// page, the page played in headless Chromium; a rerun that must come entirely from the cache and
// be bit-identical; and a broken scene that must leave nothing behind.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <sys/wait.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <vector>

#include "synthesis/audio_file.h"
#include "tests/chromium_page.h"

using namespace shellsound;
using namespace shellsound_test;
namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

constexpr int kRate = 44100;
constexpr double kDuration = 0.4;

// A 12 × 9 cm, 1 mm steel plate in z = 0 (centred on the origin), linear with the monopole
// model, struck at a vertex with an impulse vector and at a point by a ball at 1.5 m/s; two
// listeners above it, 0.37 m and 0.41 m from the centre, on opposite sides.
const char* const kScene = R"({
  "schema_version": 2,
  "sample_rate": 44100,
  "duration": 0.4,
  "objects": [
    {"name": "plate", "mesh": {"generator": "plate", "a": 0.12, "b": 0.09, "triangles": 1200},
     "material": "steel", "thickness": 1e-3,
     "effects": {"nonlinear": "off", "transfer": "monopole", "band": [20, 6000], "max_modes": 30}}
  ],
  "impacts": [
    {"object": "plate", "time": 0.02, "position": [0.01, -0.01, 0], "impulse": [0, 0, -0.004]},
    {"object": "plate", "time": 0.15, "position": [0.03, 0.02, 0], "speed": 1.5}
  ],
  "listeners": [{"position": [-0.2, -0.1, 0.3]}, {"position": [0.25, 0.1, 0.3]}]
}
)";

struct RunResult {
  int exit_code = -1;
  std::string output;  // stdout and stderr together
  double seconds = 0;
};

// Runs the shellsound binary with `args` in `dir`'s log file, capturing everything it prints.
RunResult run_shellsound(const TempDir& dir, const std::string& args, const std::string& log_name) {
  const std::string log = dir / log_name;
  const std::string cmd = std::string(SHELLSOUND_BINARY) + " " + args + " >'" + log + "' 2>&1";
  const auto t0 = std::chrono::steady_clock::now();
  const int status = std::system(cmd.c_str());
  RunResult r;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.output = slurp(log);
  std::printf("shellsound %s: exit %d in %.2f s\n", args.c_str(), r.exit_code, r.seconds);
  return r;
}

std::string synth_args(const TempDir& dir, const std::string& out_wav) {
  return "synth '" + (dir / "scene.json") + "' -o '" + (dir / out_wav) + "' --compare --cache '" + (dir / "cache") + "'";
}

void write_file(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary);
  f << text;
}

// Checks one rendered WAV: two channels of 0.4 s at 44.1 kHz, finite, not silent, and the two
// listeners hear different signals.
void expect_stereo_render(const std::string& path) {
  SCOPED_TRACE(path);
  ASSERT_TRUE(fs::exists(path));
  const WavData w = read_wav(path);
  EXPECT_EQ(w.sample_rate, kRate);
  ASSERT_EQ(w.channels, 2);
  ASSERT_EQ(w.channel_samples.size(), 2u);
  const size_t n = size_t(std::lround(kDuration * kRate));
  double peak[2] = {0, 0}, diff = 0;
  for (int c = 0; c < 2; ++c) {
    ASSERT_EQ(w.channel_samples[c].size(), n) << "channel " << c;
    for (double x : w.channel_samples[c]) {
      ASSERT_TRUE(std::isfinite(x)) << "channel " << c;
      peak[c] = std::max(peak[c], std::abs(x));
    }
    EXPECT_GT(peak[c], 0.0) << "channel " << c << " is silent";
  }
  EXPECT_EQ(w.samples, w.channel_samples[0]);
  for (size_t i = 0; i < n; ++i) diff = std::max(diff, std::abs(w.channel_samples[0][i] - w.channel_samples[1][i]));
  EXPECT_GT(diff, 1e-3 * std::max(peak[0], peak[1])) << "the two listeners hear the same signal";
  std::printf("%s: %d ch, %zu samples (%.4f s), peak %.4g / %.4g Pa, max |L-R| %.4g Pa\n",
              fs::path(path).filename().c_str(), w.channels, w.channel_samples[0].size(),
              double(w.channel_samples[0].size()) / w.sample_rate, peak[0], peak[1], diff);
}

// The id of the RIFF chunk holding byte `offset` of a WAV file ("RIFF" for the 12-byte file
// header, "?" past the chunks).
std::string riff_chunk_at(const std::string& wav, size_t offset) {
  if (offset < 12) return "RIFF";
  for (size_t at = 12; at + 8 <= wav.size();) {
    const auto byte = [&](size_t i) { return uint32_t(uint8_t(wav[at + 4 + i])); };
    const size_t size = byte(0) | byte(1) << 8 | byte(2) << 16 | byte(3) << 24;
    const size_t end = at + 8 + size + (size & 1);
    if (offset < end) return wav.substr(at, 4);
    at = end;
  }
  return "?";
}

bool is_png(const std::string& path) {
  const std::string bytes = slurp(path);
  return bytes.size() > 8 && bytes.compare(0, 8, "\x89PNG\r\n\x1a\n") == 0;
}

std::optional<json> read_report(const std::string& path) {
  try {
    return json::parse(slurp(path));
  } catch (const json::exception& e) {
    ADD_FAILURE() << path << ": " << e.what();
    return std::nullopt;
  }
}

TEST(SynthPage, CompareRendersThreeStereoVariantsAndAPageThatPlaysThem) {
  TempDir dir("shellsound_synth_page");
  write_file(dir / "scene.json", kScene);
  const RunResult r = run_shellsound(dir, synth_args(dir, "out.wav"), "synth.log");
  ASSERT_EQ(r.exit_code, 0) << r.output;

  for (const char* wav : {"out.wav", "out_linear.wav", "out_linear_monopole.wav"}) expect_stereo_render(dir / wav);
  for (const char* png : {"out.png", "out_linear.png", "out_linear_monopole.png"})
    EXPECT_TRUE(is_png(dir / png)) << png << "\n" << r.output;
  EXPECT_TRUE(fs::exists(dir / "out.report.md"));

  const std::optional<json> report = read_report(dir / "out.report.json");
  ASSERT_TRUE(report);
  ASSERT_TRUE(report->contains("variants") && (*report)["variants"].is_array()) << report->dump(2);
  const json& variants = (*report)["variants"];
  ASSERT_EQ(variants.size(), 3u) << report->dump(2);
  int misses = 0;
  for (const json& v : variants) {
    for (const char* key : {"plan", "cache", "stages", "objects"})
      EXPECT_TRUE(v.contains(key)) << "variant " << v.value("name", "?") << " lacks \"" << key << "\"";
    misses += v.value("cache_misses", 0);
  }
  EXPECT_EQ(variants[0].value("name", ""), "scene");
  EXPECT_EQ(variants[1].value("name", ""), "linear");
  EXPECT_EQ(variants[2].value("name", ""), "linear_monopole");
  EXPECT_GT(misses, 0) << "a fresh cache cannot only hit";

  ASSERT_TRUE(fs::exists(dir / "out.html")) << r.output;
  const std::optional<AudioStatus> s = play_in_chromium(dir, dir / "out.html");
  ASSERT_TRUE(s);
  EXPECT_TRUE(s->done);
  EXPECT_EQ(s->total, 3);
  EXPECT_EQ(s->loaded, 3);
  EXPECT_EQ(s->failed, 0);
  ASSERT_EQ(s->durations.size(), 3u);
  for (size_t i = 0; i < s->durations.size(); ++i) {
    const double got = std::atof(s->durations[i].c_str());
    EXPECT_NEAR(got, kDuration, 0.01 * kDuration) << "player " << i << ": '" << s->durations[i] << "'";
    std::printf("player %zu: browser %.6f s (expected %.6f s)\n", i, got, kDuration);
  }
}

TEST(SynthPage, RerunComesFromTheCacheAndIsBitIdentical) {
  TempDir dir("shellsound_synth_page");
  write_file(dir / "scene.json", kScene);
  const RunResult first = run_shellsound(dir, synth_args(dir, "out.wav"), "synth.log");
  ASSERT_EQ(first.exit_code, 0) << first.output;
  const RunResult second = run_shellsound(dir, synth_args(dir, "out2.wav"), "synth2.log");
  ASSERT_EQ(second.exit_code, 0) << second.output;

  const std::optional<json> report = read_report(dir / "out2.report.json");
  ASSERT_TRUE(report);
  ASSERT_TRUE(report->contains("variants")) << report->dump(2);
  const json& variants = (*report)["variants"];
  ASSERT_EQ(variants.size(), 3u) << report->dump(2);
  for (const json& v : variants) {
    SCOPED_TRACE(v.value("name", "?"));
    ASSERT_TRUE(v.contains("cache") && v["cache"].is_array());
    EXPECT_FALSE(v["cache"].empty()) << "no cache entries recorded";
    EXPECT_EQ(v.value("cache_misses", -1), 0) << v["cache"].dump(2) << "\n" << second.output;
    EXPECT_EQ(v.value("cache_hits", -1), int(v["cache"].size()));
    for (const json& e : v["cache"]) EXPECT_TRUE(e.value("hit", false)) << e.dump();
  }
  std::printf("first run %.2f s, cached rerun %.2f s\n", first.seconds, second.seconds);

  // The files, byte for byte (header included), then the decoded samples, so that a failure
  // says whether the sound itself or only the file around it changed.
  for (const char* suffix : {".wav", "_linear.wav", "_linear_monopole.wav"}) {
    const std::string first_wav = dir / (std::string("out") + suffix), second_wav = dir / (std::string("out2") + suffix);
    SCOPED_TRACE(second_wav);
    const std::string a = slurp(first_wav), b = slurp(second_wav);
    ASSERT_FALSE(a.empty());
    EXPECT_EQ(a.size(), b.size());
    if (a != b) {
      size_t at = 0;
      while (at < a.size() && at < b.size() && a[at] == b[at]) ++at;
      size_t differing = 0;
      for (size_t i = 0; i < std::min(a.size(), b.size()); ++i) differing += a[i] != b[i];
      ADD_FAILURE() << "the rerun's WAV is not bit-identical: " << differing << " byte(s) differ, the first at byte "
                    << at << " (0-based), in the RIFF chunk '" << riff_chunk_at(a, at) << "'";
    }
    EXPECT_TRUE(read_wav(first_wav).channel_samples == read_wav(second_wav).channel_samples) << "the samples differ";
  }
}

TEST(SynthPage, BrokenSceneNamesTheJsonPathAndWritesNothing) {
  TempDir dir("shellsound_synth_page");
  std::string scene = kScene;
  const std::string good = R"("impulse": [0, 0, -0.004]})";
  const size_t at = scene.find(good);
  ASSERT_NE(at, std::string::npos);
  scene.replace(at, good.size(), R"("impulse": [0, 0, -0.004], "colour": "red"})");
  write_file(dir / "scene.json", scene);
  const RunResult r = run_shellsound(dir, synth_args(dir, "out.wav"), "synth.log");
  EXPECT_NE(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("/impacts/0"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("colour"), std::string::npos) << r.output;
  std::printf("message: %s", r.output.c_str());
  EXPECT_FALSE(fs::exists(dir / "cache")) << r.output;
  // Nothing but the scene and the captured output: no WAV, PNG, report, page or temporary.
  for (const auto& entry : fs::directory_iterator(dir.path())) {
    const std::string name = entry.path().filename().string();
    EXPECT_TRUE(name == "scene.json" || name == "synth.log") << "left behind: " << name;
  }
}

}  // namespace
