#pragma once
// Test helpers for checking the self-contained report page (synthesis/report_page.h) in a real
// browser: a per-test temporary directory, file slurping, and a headless-Chromium run that dumps
// the page's DOM and reads back the #audio-status element its inline script fills in (how many
// players loaded or failed, and each one's duration). Shared by test_report_page.cpp and
// test_synth_page.cpp.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <random>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

namespace shellsound_test {

// A fresh directory per test, removed afterwards unless the test failed (kept to inspect).
class TempDir {
 public:
  explicit TempDir(const std::string& prefix = "shellsound_report") {
    std::random_device rd;
    path_ = std::filesystem::temp_directory_path() /
            (prefix + "_" + std::to_string(::getpid()) + "_" + std::to_string(rd()));
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    if (::testing::Test::HasFailure())
      std::fprintf(stderr, "kept %s\n", path_.c_str());
    else
      std::filesystem::remove_all(path_);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  std::string operator/(const std::string& name) const { return (path_ / name).string(); }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

// The whole file as bytes ("" when it cannot be read).
inline std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// What the page's script recorded in <div id="audio-status" ...>.
struct AudioStatus {
  int total = -1, loaded = -1, failed = -1;
  bool done = false;
  std::vector<std::string> durations;  // in entry order, "" for a failed player
};

// The value of name="..." in an HTML tag ("" when absent).
inline std::string attribute(const std::string& tag, const std::string& name) {
  std::smatch m;
  if (std::regex_search(tag, m, std::regex(name + "=\"([^\"]*)\""))) return m[1];
  return "";
}

// Opens the page in headless Chromium and reads #audio-status from the dumped DOM; fails the
// test (rather than skipping it) when Chromium is missing, because the page's players are then
// unchecked.
inline std::optional<AudioStatus> play_in_chromium(const TempDir& dir, const std::string& html_path) {
  if (std::system("command -v chromium >/dev/null 2>&1") != 0) {
    ADD_FAILURE() << "chromium is not installed, so the report page's players cannot be checked: "
                     "run scripts/setup.sh (it installs Debian's chromium)";
    return std::nullopt;
  }
  // Its own HOME and profile: Chromium writes both, and a shared one is locked by any other
  // instance. --no-sandbox: the tests run as root. The virtual time budget lets the page's
  // media loading and events finish before the DOM is dumped.
  const std::string home = dir / "chromium-home", dom = dir / "dom.html", log = dir / "chromium.log";
  std::filesystem::create_directories(home);
  const std::string cmd = "HOME='" + home + "' timeout 60 chromium --headless=new --no-sandbox --disable-gpu " +
                          "--user-data-dir='" + home + "/profile' --no-first-run " +
                          "--autoplay-policy=no-user-gesture-required --virtual-time-budget=15000 " +
                          "--dump-dom 'file://" + html_path + "' >'" + dom + "' 2>'" + log + "'";
  const auto t0 = std::chrono::steady_clock::now();
  const int rc = std::system(cmd.c_str());
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("chromium: %.2f s, exit %d\n", seconds, rc);
  if (rc != 0) {
    ADD_FAILURE() << "chromium failed (exit " << rc << "; 124 = timed out): " << slurp(log);
    return std::nullopt;
  }
  const std::string text = slurp(dom);
  std::smatch m;
  if (!std::regex_search(text, m, std::regex("<div id=\"audio-status\"[^>]*>"))) {
    ADD_FAILURE() << "no #audio-status in the dumped DOM (" << text.size() << " bytes): " << text.substr(0, 500);
    return std::nullopt;
  }
  const std::string tag = m[0];
  std::printf("%s\n", tag.c_str());
  AudioStatus s;
  s.total = std::atoi(attribute(tag, "data-total").c_str());
  s.loaded = std::atoi(attribute(tag, "data-loaded").c_str());
  s.failed = std::atoi(attribute(tag, "data-failed").c_str());
  s.done = attribute(tag, "data-done") == "true";
  // Split keeping empty fields: a failed last player leaves a trailing comma.
  const std::string list = attribute(tag, "data-durations");
  for (size_t start = 0;;) {
    const size_t comma = list.find(',', start);
    s.durations.push_back(list.substr(start, comma - start));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return s;
}

}  // namespace shellsound_test
