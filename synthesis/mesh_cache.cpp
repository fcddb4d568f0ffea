#include "synthesis/mesh_cache.h"

#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <stdexcept>

#include "acoustics/source_hash.h"
#include "common/atomic_file.h"

namespace shellsound {

// A cached mesh: "SSMESH01", int64 vertices, triangles, closed, the vertices (doubles), the
// triangles (int32), then the 64 hex digits of the SHA-256 of everything before them.
void write_cached_mesh(const TriMesh& m, bool closed, const std::string& path) {
  std::string bytes = "SSMESH01";
  auto put = [&](const void* p, size_t n) { bytes.append(static_cast<const char*>(p), n); };
  const std::int64_t head[3] = {m.num_vertices(), m.num_triangles(), closed ? 1 : 0};
  put(head, sizeof head);
  put(m.vertices.data(), sizeof(double) * size_t(m.vertices.size()));
  put(m.triangles.data(), sizeof(int) * size_t(m.triangles.size()));
  bytes += sha256_hex(bytes);
  write_text_atomically(path, bytes);  // the bytes as they are
}

TriMesh read_cached_mesh(const std::string& path, bool* closed) {
  std::ifstream in(path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const size_t head = 8 + 3 * sizeof(std::int64_t);
  if (bytes.size() < head + 64 || bytes.compare(0, 8, "SSMESH01") != 0)
    throw std::runtime_error(path + ": not a cached mesh");
  std::int64_t h[3];
  std::memcpy(h, bytes.data() + 8, sizeof h);
  if (h[0] < 0 || h[1] < 0 || bytes.size() != head + size_t(h[0]) * 3 * sizeof(double) + size_t(h[1]) * 3 * sizeof(int) + 64)
    throw std::runtime_error(path + ": truncated cached mesh");
  if (sha256_hex(bytes.substr(0, bytes.size() - 64)) != bytes.substr(bytes.size() - 64))
    throw std::runtime_error(path + ": cached mesh fails its checksum");
  TriMesh m;
  m.vertices.resize(Eigen::Index(h[0]), 3);
  m.triangles.resize(Eigen::Index(h[1]), 3);
  std::memcpy(m.vertices.data(), bytes.data() + head, size_t(h[0]) * 3 * sizeof(double));
  std::memcpy(m.triangles.data(), bytes.data() + head + size_t(h[0]) * 3 * sizeof(double), size_t(h[1]) * 3 * sizeof(int));
  if (m.triangles.size() && (m.triangles.minCoeff() < 0 || m.triangles.maxCoeff() >= m.num_vertices()))
    throw std::runtime_error(path + ": cached mesh has triangle indices out of range");
  *closed = h[2] != 0;
  return m;
}

}  // namespace shellsound
