#pragma once
// The artifact cache's drop file (synthesis/artifact_cache.h): a simulated drop as JSON, every
// field of DropResult; doubles are written so that they read back exactly.
#include <string>

#include "synthesis/drop_simulation.h"

namespace shellsound {

// Writes `drop` to `path`, atomically.
void write_cached_drop(const DropResult& drop, const std::string& path);

// Reads a file written by write_cached_drop. Throws (std::runtime_error, or the JSON parser's
// exception) for a file that cannot be read or is not one; the cache then recomputes and replaces it.
DropResult read_cached_drop(const std::string& path);

}  // namespace shellsound
