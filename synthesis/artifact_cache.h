#pragma once
// The artifact cache behind `shellsound synth` and `plan`: every precomputed artifact (mesh,
// modal model, FFAT maps, cubature, drop) is a file named by a key, the SHA-256 of everything it
// depends on (its inputs as canonical JSON, the keys of the artifacts it is computed from, and the
// code version of its stage). A rerun with nothing changed finds every file (hits only); a changed
// input changes its key and the keys of everything downstream, so exactly those are recomputed.
// Random generators (Spectra's start vector, cubature candidates, Bullet's solver order) are
// seeded from the key, so a recomputed artifact is the same file.
//
// Files are written atomically; a file that does not read back (corrupt, truncated, another
// schema) is reported, recomputed and replaced, never used.
#include <nlohmann/json.hpp>

#include "common/log.h"

#include <functional>
#include <string>
#include <vector>

namespace shellsound {

struct CacheEvent {
  std::string object, stage, key, path;
  bool hit = false;
  double seconds = 0;    // load time on a hit, compute + write time on a miss
  std::string note;      // e.g. "unreadable cached file replaced: ..."
};

class ArtifactCache {
 public:
  // `directory` is created when the first artifact is written.
  explicit ArtifactCache(std::string directory);
  const std::string& directory() const { return directory_; }

  // dir/<stage>-<first 16 hex of key>.<extension>
  std::string path(const std::string& stage, const std::string& key, const std::string& extension) const;
  bool contains(const std::string& stage, const std::string& key, const std::string& extension) const;

  // Loads the artifact when its file exists and reads back (a hit), else computes it, stores it
  // atomically (store writes to the path it is given) and returns it as loaded back (a miss).
  template <class T>
  T get(const std::string& object, const std::string& stage, const std::string& key, const std::string& extension,
        const std::function<T(const std::string& path)>& load, const std::function<T()>& compute,
        const std::function<void(const T&, const std::string& path)>& store);

  const std::vector<CacheEvent>& events() const { return events_; }
  int hits() const;
  int misses() const;

 private:
  void record(CacheEvent e) { events_.push_back(std::move(e)); }
  bool try_load_impl(const std::string& path, const std::function<void(const std::string&)>& load, std::string* note);
  void ensure_directory() const;
  std::string directory_;
  std::vector<CacheEvent> events_;
};

// The key: SHA-256 of {"stage", "code", "inputs"} dumped canonically (sorted keys).
std::string artifact_key(const std::string& stage, const nlohmann::json& inputs);
// A 32-bit seed from a key (its first 8 hex digits).
unsigned seed_from_key(const std::string& key);
// SHA-256 of a file's bytes (mesh files, material files); InputError when unreadable.
std::string file_sha256(const std::string& path);
// The code version that keys carry: the project version and each stage's algorithm revision.
std::string stage_code_version(const std::string& stage);
// Where a scene's cache lives by default: SHELLSOUND_CACHE if set, else <scene dir>/.shellsound-cache.
std::string default_cache_directory(const std::string& scene_directory);

// ---- template ----
template <class T>
T ArtifactCache::get(const std::string& object, const std::string& stage, const std::string& key,
                     const std::string& extension, const std::function<T(const std::string& path)>& load,
                     const std::function<T()>& compute,
                     const std::function<void(const T&, const std::string& path)>& store) {
  CacheEvent e;
  e.object = object, e.stage = stage, e.key = key, e.path = path(stage, key, extension);
  const double t0 = wall_seconds();
  T value{};
  bool loaded = false;
  if (contains(stage, key, extension))
    loaded = try_load_impl(e.path, [&](const std::string& p) { value = load(p); }, &e.note);
  if (!loaded) {
    value = compute();
    ensure_directory();
    store(value, e.path);
    // What a rerun will load, so that the first run and every rerun use the same numbers.
    value = load(e.path);
  }
  e.hit = loaded;
  e.seconds = wall_seconds() - t0;
  record(e);
  return value;
}

}  // namespace shellsound
