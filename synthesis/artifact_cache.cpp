#include "synthesis/artifact_cache.h"

#include <cstdlib>
#include <map>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "acoustics/source_hash.h"
#include "common/error.h"

#ifndef SHELLSOUND_VERSION
#define SHELLSOUND_VERSION "unknown"
#endif

namespace shellsound {

ArtifactCache::ArtifactCache(std::string directory) : directory_(std::move(directory)) {}

std::string ArtifactCache::path(const std::string& stage, const std::string& key, const std::string& extension) const {
  return (std::filesystem::path(directory_) / (stage + "-" + key.substr(0, 16) + "." + extension)).string();
}

bool ArtifactCache::contains(const std::string& stage, const std::string& key, const std::string& extension) const {
  std::error_code ec;
  return std::filesystem::is_regular_file(path(stage, key, extension), ec);
}

void ArtifactCache::ensure_directory() const {
  std::error_code ec;
  std::filesystem::create_directories(directory_, ec);
  if (ec)
    throw InputError("cannot create the cache directory " + directory_ + " (" + ec.message() + ")",
                     "choose a writable cache with --cache DIR or SHELLSOUND_CACHE");
}

bool ArtifactCache::try_load_impl(const std::string& p, const std::function<void(const std::string&)>& load,
                                  std::string* note) {
  try {
    load(p);
    return true;
  } catch (const std::exception& e) {
    // A cached file that does not read back is never used: it is recomputed and replaced.
    *note = std::string("unreadable cached file replaced (") + e.what() + ")";
    return false;
  }
}

int ArtifactCache::hits() const {
  int n = 0;
  for (const auto& e : events_) n += e.hit;
  return n;
}

int ArtifactCache::misses() const { return int(events_.size()) - hits(); }

std::string stage_code_version(const std::string& stage) {
  // Bump a stage's revision whenever its output for the same inputs changes.
  static const std::map<std::string, int> revision = {{"mesh", 2}, {"modes", 1}, {"ffat", 1}, {"cubature", 1}, {"drop", 1}};
  const auto it = revision.find(stage);
  return std::string("shellsound ") + SHELLSOUND_VERSION + " " + stage + " r" +
         std::to_string(it == revision.end() ? 0 : it->second);
}

std::string artifact_key(const std::string& stage, const nlohmann::json& inputs) {
  const nlohmann::json doc = {{"stage", stage}, {"code", stage_code_version(stage)}, {"inputs", inputs}};
  return sha256_hex(doc.dump());  // nlohmann::json objects keep keys sorted: the dump is canonical
}

unsigned seed_from_key(const std::string& key) { return unsigned(std::stoul(key.substr(0, 8), nullptr, 16)); }

std::string file_sha256(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw InputError(p + ": cannot read", "check the path (relative paths are relative to the scene file)");
  std::stringstream ss;
  ss << in.rdbuf();
  return sha256_hex(ss.str());
}

std::string default_cache_directory(const std::string& scene_directory) {
  if (const char* env = std::getenv("SHELLSOUND_CACHE"); env && *env) return env;
  return (std::filesystem::path(scene_directory.empty() ? "." : scene_directory) / ".shellsound-cache").string();
}

}  // namespace shellsound
