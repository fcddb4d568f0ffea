#pragma once
// The artifact cache's mesh file (synthesis/artifact_cache.h): a generated mesh after its checks,
// with whether it is closed, so that a rerun reads it back in milliseconds without checking it
// again. The format ("SSMESH01") is described in mesh_cache.cpp.
#include <string>

#include "meshes/tri_mesh.h"

namespace shellsound {

// Writes `mesh` and `closed` to `path`, atomically.
void write_cached_mesh(const TriMesh& mesh, bool closed, const std::string& path);

// Reads a file written by write_cached_mesh; *closed receives its flag. Throws std::runtime_error
// naming `path` for a file that is not one, truncated, fails its checksum, or holds triangle
// indices out of range (the cache then recomputes and replaces it).
TriMesh read_cached_mesh(const std::string& path, bool* closed);

}  // namespace shellsound
