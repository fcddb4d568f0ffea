#include "meshes/mesh_io.h"

#include <gmsh.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string_view>
#include <unordered_map>

#include "common/atomic_file.h"
#include "common/error.h"
#include "common/log.h"

namespace shellsound {
namespace fs = std::filesystem;

// ---- gmsh session ----

namespace {
int gmsh_session_count = 0;
}

GmshSession::GmshSession(const std::string& model_name) {
  if (gmsh_session_count == 0) {
    gmsh::initialize(0, nullptr, /*readConfigFiles=*/false);
    gmsh::option::setNumber("General.Terminal", 0);
  }
  ++gmsh_session_count;
  gmsh::model::add(model_name);
}

void GmshOptionGuard::set(const std::string& name, double value) {
  double old = 0;
  gmsh::option::getNumber(name, old);
  saved_.emplace_back(name, old);
  gmsh::option::setNumber(name, value);
}

GmshOptionGuard::~GmshOptionGuard() {
  for (auto it = saved_.rbegin(); it != saved_.rend(); ++it) {
    try {
      gmsh::option::setNumber(it->first, it->second);
    } catch (...) {  // a destructor must not throw; the option stays as the caller left it
    }
  }
}

GmshSession::~GmshSession() {
  try {
    gmsh::model::remove();  // gmsh::open may have made a new current model: that is the one to go
  } catch (...) {
  }
  if (--gmsh_session_count == 0) gmsh::finalize();
}

namespace {

const char* const kSupportedRead = ".obj, .stl, .ply, .msh";

std::string lower_extension(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return ext;
}

[[noreturn]] void fail_at(const std::string& path, long line, const std::string& what, const std::string& fix) {
  throw InputError(path + ":" + std::to_string(line) + ": " + what, fix);
}

std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in || fs::is_directory(path))
    throw InputError(path + ": cannot open the mesh file", "check the path and its permissions");
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

TriMesh make_mesh(const std::vector<double>& xyz, const std::vector<int>& tri, const std::string& path) {
  if (tri.empty())
    throw InputError(path + ": no triangles found", "give a surface mesh with faces (not only points)");
  TriMesh m;
  m.vertices = Eigen::Map<const RowMatrixX3d>(xyz.data(), Eigen::Index(xyz.size() / 3), 3);
  m.triangles = Eigen::Map<const RowMatrixX3i>(tri.data(), Eigen::Index(tri.size() / 3), 3);
  return m;
}

// Whitespace-separated tokens with the line each came from (for error messages).
class Tokens {
 public:
  Tokens(std::string_view text, long first_line = 1) : p_(text.data()), end_(text.data() + text.size()), line_(first_line) {}
  // Next token on the current line; empty at the end of the line (does not move past '\n').
  std::string_view next_on_line() {
    while (p_ < end_ && (*p_ == ' ' || *p_ == '\t' || *p_ == '\r')) ++p_;
    const char* start = p_;
    while (p_ < end_ && !std::isspace(static_cast<unsigned char>(*p_))) ++p_;
    return {start, size_t(p_ - start)};
  }
  // Next token anywhere, crossing line ends; empty at the end of the text.
  std::string_view next() {
    while (p_ < end_ && std::isspace(static_cast<unsigned char>(*p_))) {
      if (*p_ == '\n') ++line_;
      ++p_;
    }
    return next_on_line();
  }
  // Moves to the start of the next line; false at the end of the text.
  bool next_line() {
    while (p_ < end_ && *p_ != '\n') ++p_;
    if (p_ == end_) return false;
    ++p_;
    ++line_;
    return true;
  }
  bool at_end() const { return p_ >= end_; }
  long line() const { return line_; }

 private:
  const char* p_;
  const char* end_;
  long line_;
};

bool parse_double(std::string_view s, double& x) {
  if (!s.empty() && s[0] == '+') s.remove_prefix(1);  // from_chars rejects a leading '+'
  const auto r = std::from_chars(s.data(), s.data() + s.size(), x);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

bool parse_long(std::string_view s, long& x) {
  if (!s.empty() && s[0] == '+') s.remove_prefix(1);
  const auto r = std::from_chars(s.data(), s.data() + s.size(), x);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

void fan_triangulate(const std::vector<int>& poly, std::vector<int>& tri) {
  for (size_t k = 1; k + 1 < poly.size(); ++k) tri.insert(tri.end(), {poly[0], poly[k], poly[k + 1]});
}

// ---- OBJ ----

TriMesh read_obj(const std::string& path) {
  const std::string text = read_bytes(path);
  std::vector<double> xyz;
  std::vector<int> tri;
  std::vector<long> tri_line;  // positive indices can only be range-checked once all v are read
  std::vector<int> poly;
  Tokens tok(text);
  do {
    const std::string_view key = tok.next_on_line();
    if (key == "v") {
      for (int k = 0; k < 3; ++k) {
        double x;
        if (!parse_double(tok.next_on_line(), x))
          fail_at(path, tok.line(), "a 'v' line needs three numbers x y z", "repair or re-export the file");
        xyz.push_back(x);
      }
    } else if (key == "f") {
      poly.clear();
      for (std::string_view t = tok.next_on_line(); !t.empty(); t = tok.next_on_line()) {
        long i;
        const std::string_view head = t.substr(0, t.find('/'));  // v, v/vt, v//vn, v/vt/vn
        if (!parse_long(head, i) || i == 0)
          fail_at(path, tok.line(), "bad vertex reference '" + std::string(t) + "' (OBJ indices start at 1)",
                  "repair or re-export the file");
        if (i < 0) {  // relative: -1 is the latest vertex
          i += long(xyz.size() / 3);
          if (i < 0)
            fail_at(path, tok.line(), "relative index '" + std::string(head) + "' points before the first vertex",
                    "repair or re-export the file");
        } else {
          --i;
        }
        poly.push_back(int(i));
      }
      if (poly.size() < 3)
        fail_at(path, tok.line(), "a face needs at least three vertices", "repair or re-export the file");
      fan_triangulate(poly, tri);
      tri_line.resize(tri.size() / 3, tok.line());
    }
    // vt, vn, g, o, s, usemtl, mtllib, l, p, comments: not geometry a shell needs.
  } while (tok.next_line());
  const long n = long(xyz.size() / 3);
  for (size_t k = 0; k < tri.size(); ++k)
    if (tri[k] >= n)
      fail_at(path, tri_line[k / 3], "face refers to vertex " + std::to_string(tri[k] + 1) + " but the file has " +
                                         std::to_string(n) + " vertices",
              "repair or re-export the file");
  return make_mesh(xyz, tri, path);
}

// ---- STL ----

// Welds vertices with bitwise-equal coordinates (STL stores every triangle's corners separately).
class Welder {
 public:
  int index(double x, double y, double z) {
    // + 0.0 turns -0.0 into +0.0, so that the two zeros weld.
    const std::array<double, 3> p{x + 0.0, y + 0.0, z + 0.0};
    Key key;
    std::memcpy(key.data(), p.data(), sizeof key);
    const auto [it, inserted] = map_.emplace(key, int(xyz.size() / 3));
    if (inserted) xyz.insert(xyz.end(), p.begin(), p.end());
    return it->second;
  }
  std::vector<double> xyz;

 private:
  using Key = std::array<uint64_t, 3>;
  struct Hash {
    size_t operator()(const Key& k) const {
      return size_t(k[0] * 0x9E3779B97F4A7C15ull ^ (k[1] + 0x7F4A7C15ull) * 0xBF58476D1CE4E5B9ull ^
                    k[2] * 0x94D049BB133111EBull);
    }
  };
  std::unordered_map<Key, int, Hash> map_;
};

TriMesh read_stl(const std::string& path) {
  const std::string data = read_bytes(path);
  Welder weld;
  std::vector<int> tri;
  uint32_t n = 0;
  if (data.size() >= 84) std::memcpy(&n, data.data() + 80, 4);  // little-endian host assumed
  const bool binary = data.size() >= 84 && data.size() == 84 + 50 * uint64_t(n);
  if (binary) {
    // Header 80 bytes, count, then per triangle: normal, 3 vertices (float32 each), 2-byte attribute.
    for (uint32_t t = 0; t < n; ++t) {
      const char* rec = data.data() + 84 + 50 * size_t(t);
      float f[9];
      std::memcpy(f, rec + 12, sizeof f);
      for (int c = 0; c < 3; ++c) tri.push_back(weld.index(f[3 * c], f[3 * c + 1], f[3 * c + 2]));
    }
    return make_mesh(weld.xyz, tri, path);
  }
  const size_t first = data.find_first_not_of(" \t\r\n");
  if (first == std::string::npos || data.compare(first, 5, "solid") != 0)
    throw InputError(path + ": neither an ascii STL (starting with 'solid') nor a binary one (size " +
                         std::to_string(data.size()) + " bytes, not 84 + 50 x " + std::to_string(n) + ")",
                     "re-export the file; it may be truncated");
  Tokens tok(data);
  int corners = 0;
  do {
    const std::string_view key = tok.next_on_line();
    if (key == "vertex") {
      double p[3];
      for (double& x : p)
        if (!parse_double(tok.next_on_line(), x))
          fail_at(path, tok.line(), "a 'vertex' line needs three numbers", "repair or re-export the file");
      if (++corners > 3) fail_at(path, tok.line(), "a facet with more than three vertices", "export triangles only");
      tri.push_back(weld.index(p[0], p[1], p[2]));
    } else if (key == "outer") {
      corners = 0;
    } else if (key == "endloop") {
      if (corners != 3)
        fail_at(path, tok.line(), "a facet with " + std::to_string(corners) + " vertices (3 expected)",
                "repair or re-export the file");
    }
  } while (tok.next_line());
  if (tri.size() % 3 != 0) fail_at(path, tok.line(), "the file ends inside a facet", "re-export the file");
  if (tri.empty())  // binary files may start with "solid" too; this one then has the wrong size
    throw InputError(path + ": no ascii facets, and the size (" + std::to_string(data.size()) +
                         " bytes) does not fit a binary STL of the " + std::to_string(n) +
                         " triangles its header announces (84 + 50 x n bytes)",
                     "re-export the file; it may be truncated");
  return make_mesh(weld.xyz, tri, path);
}

// ---- PLY ----

enum class PlyType { i8, u8, i16, u16, i32, u32, f32, f64 };

bool parse_ply_type(std::string_view s, PlyType& t) {
  static const std::pair<const char*, PlyType> names[] = {
      {"char", PlyType::i8},     {"int8", PlyType::i8},     {"uchar", PlyType::u8},    {"uint8", PlyType::u8},
      {"short", PlyType::i16},   {"int16", PlyType::i16},   {"ushort", PlyType::u16},  {"uint16", PlyType::u16},
      {"int", PlyType::i32},     {"int32", PlyType::i32},   {"uint", PlyType::u32},    {"uint32", PlyType::u32},
      {"float", PlyType::f32},   {"float32", PlyType::f32}, {"double", PlyType::f64},  {"float64", PlyType::f64}};
  for (const auto& [name, type] : names)
    if (s == name) {
      t = type;
      return true;
    }
  return false;
}

size_t ply_size(PlyType t) {
  switch (t) {
    case PlyType::i8: case PlyType::u8: return 1;
    case PlyType::i16: case PlyType::u16: return 2;
    case PlyType::i32: case PlyType::u32: case PlyType::f32: return 4;
    default: return 8;
  }
}

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::f32;
  bool is_list = false;
  PlyType count_type = PlyType::u8;
};
struct PlyElement {
  std::string name;
  long count = 0;
  std::vector<PlyProperty> properties;
};

// Reads one binary PLY scalar of type t at p (byte-swapped when the file's endianness differs).
double read_ply_binary(const char* p, PlyType t, bool swap) {
  unsigned char b[8];
  const size_t n = ply_size(t);
  std::memcpy(b, p, n);
  if (swap) std::reverse(b, b + n);
  switch (t) {
    case PlyType::i8: { int8_t v; std::memcpy(&v, b, 1); return v; }
    case PlyType::u8: { uint8_t v; std::memcpy(&v, b, 1); return v; }
    case PlyType::i16: { int16_t v; std::memcpy(&v, b, 2); return v; }
    case PlyType::u16: { uint16_t v; std::memcpy(&v, b, 2); return v; }
    case PlyType::i32: { int32_t v; std::memcpy(&v, b, 4); return v; }
    case PlyType::u32: { uint32_t v; std::memcpy(&v, b, 4); return v; }
    case PlyType::f32: { float v; std::memcpy(&v, b, 4); return v; }
    default: { double v; std::memcpy(&v, b, 8); return v; }
  }
}

TriMesh read_ply(const std::string& path) {
  const std::string data = read_bytes(path);
  // Header: text lines up to "end_header".
  Tokens header(data);
  if (header.next_on_line() != "ply")
    throw InputError(path + ": not a PLY file (the first line is not 'ply')", "check the file");
  enum class Format { ascii, little, big } format = Format::ascii;
  bool have_format = false;
  std::vector<PlyElement> elements;
  size_t body = std::string::npos;
  while (header.next_line()) {
    const std::string_view key = header.next_on_line();
    if (key == "format") {
      const std::string_view f = header.next_on_line();
      if (f == "ascii") format = Format::ascii;
      else if (f == "binary_little_endian") format = Format::little;
      else if (f == "binary_big_endian") format = Format::big;
      else fail_at(path, header.line(), "unknown PLY format '" + std::string(f) + "'", "re-export as ascii or binary PLY");
      have_format = true;
    } else if (key == "element") {
      PlyElement e;
      e.name = std::string(header.next_on_line());
      if (!parse_long(header.next_on_line(), e.count) || e.count < 0)
        fail_at(path, header.line(), "bad element count", "repair or re-export the file");
      elements.push_back(e);
    } else if (key == "property") {
      if (elements.empty()) fail_at(path, header.line(), "a property before any element", "repair the header");
      PlyProperty p;
      std::string_view t = header.next_on_line();
      if (t == "list") {
        p.is_list = true;
        if (!parse_ply_type(header.next_on_line(), p.count_type))
          fail_at(path, header.line(), "unknown list count type", "repair the header");
        t = header.next_on_line();
      }
      if (!parse_ply_type(t, p.type)) fail_at(path, header.line(), "unknown property type '" + std::string(t) + "'", "repair the header");
      p.name = std::string(header.next_on_line());
      elements.back().properties.push_back(p);
    } else if (key == "end_header") {
      const size_t nl = data.find('\n', size_t(&key[0] - data.data()));
      body = nl == std::string::npos ? data.size() : nl + 1;
      break;
    }
    // comment, obj_info: ignored
  }
  if (body == std::string::npos || !have_format)
    throw InputError(path + ": incomplete PLY header (no 'format' or 'end_header')", "repair or re-export the file");

  const PlyElement* vertex_el = nullptr;
  for (const auto& e : elements)
    if (e.name == "vertex") vertex_el = &e;
  if (!vertex_el) throw InputError(path + ": PLY has no 'vertex' element", "re-export the file with vertices");
  const long nv = vertex_el->count;
  int xyz_prop[3] = {-1, -1, -1};
  for (size_t k = 0; k < vertex_el->properties.size(); ++k)
    for (int c = 0; c < 3; ++c)
      if (vertex_el->properties[k].name == std::string(1, char('x' + c)) && !vertex_el->properties[k].is_list)
        xyz_prop[c] = int(k);
  if (std::min({xyz_prop[0], xyz_prop[1], xyz_prop[2]}) < 0)
    throw InputError(path + ": PLY vertices lack an x, y or z property", "re-export the file with positions");

  std::vector<double> xyz;
  xyz.reserve(3 * size_t(nv));
  std::vector<int> tri, poly;
  const bool swap = format == Format::big;  // little-endian host assumed
  Tokens tok(std::string_view(data).substr(body), header.line() + 1);
  size_t pos = body;
  std::vector<double> values;
  for (const PlyElement& el : elements) {
    const bool is_vertex = &el == vertex_el, is_face = el.name == "face";
    for (long r = 0; r < el.count; ++r) {
      double position[3] = {0, 0, 0};  // x, y, z may come in any order among other properties
      // Ascii rows have lines to name; binary ones only their position.
      auto fail_row = [&](const std::string& what) {
        if (format == Format::ascii) fail_at(path, tok.line(), what, "repair or re-export the file");
        throw InputError(path + ": " + what, "repair or re-export the file");
      };
      for (size_t k = 0; k < el.properties.size(); ++k) {
        const PlyProperty& p = el.properties[k];
        // Read one scalar (ascii token or binary value), failing with a precise location.
        auto scalar = [&](PlyType t) {
          double v;
          if (format == Format::ascii) {
            if (!parse_double(tok.next(), v))
              fail_at(path, tok.line(), "expected a number for '" + el.name + "." + p.name + "'", "repair the file");
          } else {
            if (pos + ply_size(t) > data.size())
              throw InputError(path + ": the file ends inside element '" + el.name + "' " + std::to_string(r),
                               "re-export the file; it is truncated");
            v = read_ply_binary(data.data() + pos, t, swap);
            pos += ply_size(t);
          }
          return v;
        };
        values.clear();
        const long count = p.is_list ? long(scalar(p.count_type)) : 1;
        for (long j = 0; j < count; ++j) values.push_back(scalar(p.type));
        if (is_vertex) {
          for (int c = 0; c < 3; ++c)
            if (int(k) == xyz_prop[c]) position[c] = values[0];
        } else if (is_face && p.is_list && (p.name == "vertex_indices" || p.name == "vertex_index")) {
          if (count < 3) fail_row("face " + std::to_string(r) + " has fewer than three vertices");
          poly.clear();
          for (double v : values) {
            if (v < 0 || v >= double(nv))
              fail_row("face " + std::to_string(r) + " refers to vertex " + std::to_string(long(v)) +
                       " but the file has " + std::to_string(nv) + " vertices");
            poly.push_back(int(v));
          }
          fan_triangulate(poly, tri);
        }
      }
      if (is_vertex) xyz.insert(xyz.end(), position, position + 3);
    }
  }
  return make_mesh(xyz, tri, path);
}

// ---- MSH (through gmsh) ----

std::string gmsh_message(const std::string& thrown) {
  std::string last;
  gmsh::logger::getLastError(last);
  return thrown.empty() ? last : thrown;
}

TriMesh read_msh(const std::string& path) {
  if (!fs::is_regular_file(path))  // gmsh::open silently ignores a missing file
    throw InputError(path + ": cannot open the mesh file", "check the path and its permissions");
  GmshSession session("shellsound_read");
  try {
    gmsh::open(path);
  } catch (const std::string& e) {  // gmsh 4.8 throws the message as a std::string
    throw InputError(path + ": gmsh could not read it: " + gmsh_message(e), "check that it is a gmsh MSH file");
  } catch (const std::exception& e) {
    throw InputError(path + ": gmsh could not read it: " + gmsh_message(e.what()), "check that it is a gmsh MSH file");
  }
  std::vector<std::size_t> node_tags;
  std::vector<double> coord, param;
  gmsh::model::mesh::getNodes(node_tags, coord, param, -1, -1, false, false);
  // Index nodes in tag order, so that a file shellsound wrote (tags 1..N) reads back unchanged.
  std::vector<size_t> order(node_tags.size());
  for (size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return node_tags[a] < node_tags[b]; });
  std::vector<double> xyz(3 * order.size());
  std::unordered_map<std::size_t, int> index_of_tag;
  index_of_tag.reserve(order.size());
  for (size_t k = 0; k < order.size(); ++k) {
    index_of_tag[node_tags[order[k]]] = int(k);
    for (int c = 0; c < 3; ++c) xyz[3 * k + size_t(c)] = coord[3 * order[k] + size_t(c)];
  }

  std::vector<int> types;
  std::vector<std::vector<std::size_t>> elem_tags, elem_nodes;
  gmsh::model::mesh::getElements(types, elem_tags, elem_nodes, 2, -1);
  std::vector<int> tri;
  for (size_t k = 0; k < types.size(); ++k) {
    const auto& nodes = elem_nodes[k];
    auto idx = [&](size_t j) { return index_of_tag.at(nodes[j]); };
    if (types[k] == 2) {  // 3-node triangle
      for (size_t j = 0; j < nodes.size(); ++j) tri.push_back(idx(j));
    } else if (types[k] == 3) {  // 4-node quadrangle: split along its 0-2 diagonal
      for (size_t j = 0; j + 3 < nodes.size(); j += 4) tri.insert(tri.end(), {idx(j), idx(j + 1), idx(j + 2), idx(j), idx(j + 2), idx(j + 3)});
    } else {
      std::string name;
      int dim, order_, num_nodes, num_primary;
      std::vector<double> local;
      gmsh::model::mesh::getElementProperties(types[k], name, dim, order_, num_nodes, local, num_primary);
      throw InputError(path + ": holds surface elements of type '" + name + "', not 3-node triangles",
                       "export first-order triangles (gmsh: Mesh.ElementOrder = 1, no recombination)");
    }
  }
  if (tri.empty())
    throw InputError(path + ": no surface triangles (2D elements) in the file",
                     "mesh the surfaces (gmsh -2) or export the boundary of a volume mesh");
  return make_mesh(xyz, tri, path);
}

void write_obj(const TriMesh& mesh, const std::string& tmp) {
  std::FILE* f = std::fopen(tmp.c_str(), "w");
  if (!f) throw InputError("output " + tmp + ": cannot create the file", "check the directory's permissions");
  std::fprintf(f, "# shellsound mesh, metres: %d vertices, %d triangles\n", mesh.num_vertices(), mesh.num_triangles());
  for (int v = 0; v < mesh.num_vertices(); ++v)
    std::fprintf(f, "v %.17g %.17g %.17g\n", mesh.vertices(v, 0), mesh.vertices(v, 1), mesh.vertices(v, 2));
  for (int t = 0; t < mesh.num_triangles(); ++t)
    std::fprintf(f, "f %d %d %d\n", mesh.triangles(t, 0) + 1, mesh.triangles(t, 1) + 1, mesh.triangles(t, 2) + 1);
  const bool failed = std::ferror(f) != 0;
  if (std::fclose(f) != 0 || failed)
    throw InputError("output " + tmp + ": writing failed", "check free disk space");
}

void write_msh(const TriMesh& mesh, const std::string& tmp) {
  GmshSession session("shellsound_write");
  try {
    const int surface = gmsh::model::addDiscreteEntity(2);
    std::vector<std::size_t> node_tags(size_t(mesh.num_vertices()));
    std::vector<double> coord(3 * node_tags.size());
    for (size_t v = 0; v < node_tags.size(); ++v) {
      node_tags[v] = v + 1;
      for (int c = 0; c < 3; ++c) coord[3 * v + size_t(c)] = mesh.vertices(Eigen::Index(v), c);
    }
    gmsh::model::mesh::addNodes(2, surface, node_tags, coord);
    std::vector<std::size_t> tri_nodes(3 * size_t(mesh.num_triangles()));
    for (int t = 0; t < mesh.num_triangles(); ++t)
      for (int i = 0; i < 3; ++i) tri_nodes[3 * size_t(t) + size_t(i)] = std::size_t(mesh.triangles(t, i)) + 1;
    gmsh::model::mesh::addElementsByType(surface, 2, {}, tri_nodes);
    // gmsh picks the format from the extension, and the temporary name has none it knows.
    const std::string with_ext = tmp + ".msh";
    gmsh::write(with_ext);
    fs::rename(with_ext, tmp);
  } catch (const std::string& e) {
    std::error_code ec;
    fs::remove(tmp + ".msh", ec);
    throw InputError("output " + tmp + ": gmsh could not write the mesh: " + e, "check free disk space");
  }
}

}  // namespace

TriMesh read_mesh(const std::string& path) {
  const std::string ext = lower_extension(path);
  if (ext == ".obj") return read_obj(path);
  if (ext == ".stl") return read_stl(path);
  if (ext == ".ply") return read_ply(path);
  if (ext == ".msh") return read_msh(path);
  throw InputError(path + ": unknown mesh format '" + ext + "'", std::string("use one of ") + kSupportedRead);
}

void write_mesh(const TriMesh& mesh, const std::string& path) {
  const std::string ext = lower_extension(path);
  if (ext != ".obj" && ext != ".msh")
    throw InputError("output " + path + ": cannot write mesh format '" + ext + "'", "use -o NAME.obj or NAME.msh");
  write_atomically(path, [&](const std::string& tmp) { ext == ".obj" ? write_obj(mesh, tmp) : write_msh(mesh, tmp); });
}

}  // namespace shellsound
