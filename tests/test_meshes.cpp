// meshes/: generators (sizes, areas, closedness, orientation), importers and exporters, and the
// checks, each of whose errors must name the problem.
#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <numeric>

#include "common/error.h"
#include "meshes/generators.h"
#include "meshes/gmsh_surface.h"
#include "meshes/mesh_checks.h"
#include "meshes/mesh_io.h"
#include "meshes/tri_mesh.h"

namespace fs = std::filesystem;
using namespace shellsound;

namespace {

const double kPi = 3.141592653589793238462643383279502884;

fs::path temp_dir() {
  static const fs::path dir = [] {
    fs::path d = fs::temp_directory_path() / ("shellsound_test_meshes_" + std::to_string(::getpid()));
    fs::create_directories(d);
    return d;
  }();
  return dir;
}

// Removes this process's temporary directory after the last test.
class TempDirCleanup : public ::testing::Environment {
 public:
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(temp_dir(), ec);
  }
};
const auto* const kTempDirCleanup = ::testing::AddGlobalTestEnvironment(new TempDirCleanup);

void write_text(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }

// The InputError message f throws; fails the test if it throws nothing or something else.
std::string input_error(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "expected InputError, got: " << e.what();
    return "";
  }
  ADD_FAILURE() << "expected InputError, nothing thrown";
  return "";
}

TriMesh mesh_of(const std::vector<Eigen::RowVector3d>& v, const std::vector<Eigen::RowVector3i>& t) {
  TriMesh m;
  m.vertices.resize(Eigen::Index(v.size()), 3);
  m.triangles.resize(Eigen::Index(t.size()), 3);
  for (size_t k = 0; k < v.size(); ++k) m.vertices.row(Eigen::Index(k)) = v[k];
  for (size_t k = 0; k < t.size(); ++k) m.triangles.row(Eigen::Index(k)) = t[k];
  return m;
}

// Outward tetrahedron surface, 0.1 m edges.
TriMesh tetrahedron() {
  return mesh_of({{0, 0, 0}, {0.1, 0, 0}, {0, 0.1, 0}, {0, 0, 0.1}}, {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}});
}

MeshReport check(TriMesh& m, bool require_closed = false, LengthUnit units = LengthUnit::unspecified) {
  MeshCheckOptions o;
  o.require_closed = require_closed;
  o.units = units;
  o.source = "test.obj";
  return check_and_prepare_mesh(m, o);
}

struct Boundary {
  int edges = 0, loops = 0;
  double length = 0;
};

Boundary boundary_of(const TriMesh& m) {
  const EdgeTopology topo = build_edge_topology(m);
  std::vector<int> parent(size_t(m.num_vertices()));
  std::iota(parent.begin(), parent.end(), 0);
  std::function<int(int)> find = [&](int x) { return parent[size_t(x)] == x ? x : parent[size_t(x)] = find(parent[size_t(x)]); };
  std::vector<char> on_boundary(parent.size(), 0);
  Boundary b;
  for (const auto& e : topo.edges)
    if (e.tri[1] < 0) {
      ++b.edges;
      b.length += (m.vertices.row(e.v0) - m.vertices.row(e.v1)).norm();
      on_boundary[size_t(e.v0)] = on_boundary[size_t(e.v1)] = 1;
      parent[size_t(find(e.v0))] = find(e.v1);
    }
  for (size_t v = 0; v < parent.size(); ++v)
    if (on_boundary[v] && find(int(v)) == int(v)) ++b.loops;
  return b;
}

// Σ_t (n_t A_t)·(c_t − p): positive when the normals face away from p on average.
double flux_from(const TriMesh& m, const Eigen::Vector3d& p) {
  double flux = 0;
  for (int t = 0; t < m.num_triangles(); ++t) {
    const Eigen::Vector3d a = m.vertices.row(m.triangles(t, 0)), b = m.vertices.row(m.triangles(t, 1)),
                          c = m.vertices.row(m.triangles(t, 2));
    flux += 0.5 * (b - a).cross(c - a).dot((a + b + c) / 3 - p);
  }
  return flux;
}

}  // namespace

// ---------------------------------------------------------------- topology and the icosphere

TEST(GeodesicSphere, CountsClosedOutwardAndArea) {
  for (int k : {1, 3, 31}) {
    TriMesh m = make_geodesic_sphere(0.1, k);
    EXPECT_EQ(m.num_triangles(), 20 * k * k);
    EXPECT_EQ(m.num_vertices(), 10 * k * k + 2);  // Euler, shared edge and corner points merged
    const MeshReport r = check(m, /*require_closed=*/true);
    EXPECT_TRUE(r.closed);
    EXPECT_EQ(r.components, 1);
    EXPECT_FALSE(r.orientation_flipped);
    EXPECT_GT(signed_volume(m), 0);
    if (k == 31) {
      EXPECT_NEAR(surface_area(m) / (4 * M_PI * 0.01), 1.0, 2e-3);
    }
  }
}

TEST(Icosphere, CountsClosedOutward) {
  for (int s = 0; s <= 3; ++s) {
    TriMesh m = make_icosphere(0.1, s);
    const int T = 20 * (1 << (2 * s));
    EXPECT_EQ(m.num_triangles(), T);
    EXPECT_EQ(m.num_vertices(), T / 2 + 2);  // Euler: V - E + F = 2, E = 3F/2
    for (int v = 0; v < m.num_vertices(); ++v) EXPECT_NEAR(m.vertices.row(v).norm(), 0.1, 1e-15);
    const MeshReport r = check(m, /*require_closed=*/true);
    EXPECT_TRUE(r.closed);
    EXPECT_EQ(r.boundary_edges, 0);
    EXPECT_EQ(r.components, 1);
    EXPECT_FALSE(r.orientation_flipped);  // generated outward already
    EXPECT_GT(signed_volume(m), 0);
  }
  // The inscribed polyhedron converges to the sphere.
  const TriMesh fine = make_icosphere(0.1, 5);
  EXPECT_NEAR(surface_area(fine), 4 * kPi * 0.01, 0.002 * 4 * kPi * 0.01);
  EXPECT_NEAR(signed_volume(fine), 4.0 / 3 * kPi * 1e-3, 0.003 * 4.0 / 3 * kPi * 1e-3);
}

TEST(EdgeTopology, ConventionsHold) {
  const TriMesh m = make_icosphere(1.0, 2);
  const EdgeTopology topo = build_edge_topology(m);
  EXPECT_EQ(int(topo.edges.size()), 3 * m.num_triangles() / 2);
  EXPECT_EQ(topo.num_boundary_edges, 0);
  for (size_t id = 0; id < topo.edges.size(); ++id) {
    const auto& e = topo.edges[id];
    EXPECT_LT(e.v0, e.v1);
    for (int k = 0; k < 2; ++k) {
      ASSERT_GE(e.tri[k], 0);
      EXPECT_EQ(topo.triangle_edges[size_t(e.tri[k])][size_t(e.local[k])], int(id));
      // The opposite vertex is not on the edge; the other two are its end points.
      const int opp = m.triangles(e.tri[k], e.local[k]);
      EXPECT_TRUE(opp != e.v0 && opp != e.v1);
      const int a = m.triangles(e.tri[k], (e.local[k] + 1) % 3), b = m.triangles(e.tri[k], (e.local[k] + 2) % 3);
      EXPECT_EQ(std::min(a, b), e.v0);
      EXPECT_EQ(std::max(a, b), e.v1);
    }
  }
  TriMesh single = mesh_of({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{0, 1, 2}});
  EXPECT_EQ(build_edge_topology(single).num_boundary_edges, 3);
  EXPECT_EQ(build_edge_topology(single).edges[0].tri[1], -1);
}

TEST(TriMesh, AreaVolumeDiagonal) {
  const TriMesh t = tetrahedron();
  EXPECT_NEAR(signed_volume(t), 1e-3 / 6, 1e-18);
  EXPECT_NEAR(surface_area(t), 3 * 0.005 + std::sqrt(3.0) / 4 * 0.02, 1e-15);
  EXPECT_NEAR(bounding_box_diagonal(t), std::sqrt(0.03), 1e-15);
}

// ---------------------------------------------------------------- gmsh generators

struct GeneratorCase {
  const char* name;
  std::function<TriMesh(const MeshSize&)> make;
  double area;  // exact surface area
  bool closed;
  int loops;             // boundary loops
  double loop_length;    // their total length
  Eigen::Vector3d away;  // normals face away from this point
};

class Generators : public ::testing::TestWithParam<int> {};

std::vector<GeneratorCase> generator_cases() {
  const double R = 0.08, H = 0.2, a = 0.15, d = 0.06;
  const double Rb = (a * a + d * d) / (2 * d);  // bowl sphere
  const double rc = 0.2, hc = 0.02, hole = 0.007, Rc = (rc * rc + hc * hc) / (2 * hc);
  return {
      {"sphere", [](const MeshSize& s) { return make_sphere(0.1, s); }, 4 * kPi * 0.01, true, 0, 0, {0, 0, 0}},
      {"plate", [](const MeshSize& s) { return make_plate(0.3, 0.2, s); }, 0.06, false, 1, 1.0, {0, 0, -1}},
      {"disc", [](const MeshSize& s) { return make_disc(0.12, s); }, kPi * 0.0144, false, 1, 2 * kPi * 0.12, {0, 0, -1}},
      {"can", [=](const MeshSize& s) { return make_can(R, H, s); }, 2 * kPi * R * H + kPi * R * R, false, 1,
       2 * kPi * R, {0, 0, H / 2}},
      {"bowl", [=](const MeshSize& s) { return make_bowl(a, d, s); }, 2 * kPi * Rb * d, false, 1, 2 * kPi * a,
       {0, 0, Rb}},
      {"cymbal", [=](const MeshSize& s) { return make_cymbal(rc, hc, hole, s); },
       2 * kPi * Rc * (std::sqrt(Rc * Rc - hole * hole) - (Rc - hc)), false, 2, 2 * kPi * (rc + hole),
       {0, 0, hc - Rc}},
  };
}

TEST_P(Generators, CountAreaTopologyOrientation) {
  const GeneratorCase c = generator_cases()[size_t(GetParam())];
  SCOPED_TRACE(c.name);
  MeshSize size;
  size.triangles = 3000;
  TriMesh m = c.make(size);
  EXPECT_NEAR(m.num_triangles(), 3000, 0.3 * 3000);
  EXPECT_NEAR(surface_area(m), c.area, 0.01 * c.area);

  const EdgeTopology topo = build_edge_topology(m);  // throws if non-manifold
  EXPECT_EQ(topo.num_boundary_edges == 0, c.closed);
  const Boundary b = boundary_of(m);
  EXPECT_EQ(b.loops, c.loops);
  EXPECT_NEAR(b.length, c.loop_length, 0.02 * c.loop_length);

  // Consistent orientation: every interior edge is traversed once each way.
  for (const auto& e : topo.edges) {
    if (e.tri[1] < 0) continue;
    EXPECT_NE(m.triangles(e.tri[0], (e.local[0] + 1) % 3), m.triangles(e.tri[1], (e.local[1] + 1) % 3));
  }
  EXPECT_GT(flux_from(m, c.away), 0);
  if (c.closed) {
    EXPECT_GT(signed_volume(m), 0);
  }

  const MeshReport r = check(m, c.closed);
  EXPECT_EQ(r.closed, c.closed);
  EXPECT_EQ(r.components, 1);
  EXPECT_EQ(r.unreferenced_vertices_removed, 0);
  EXPECT_FALSE(r.orientation_flipped);
  EXPECT_EQ(r.triangles, m.num_triangles());
}

INSTANTIATE_TEST_SUITE_P(AllShapes, Generators, ::testing::Range(0, 6), [](const auto& info) {
  return std::string(generator_cases()[size_t(info.param)].name);
});

TEST(GeneratorsMore, DefaultCanAndEdgeLength) {
  MeshSize size;
  size.triangles = 20000;  // the default object (docs/theory.md §0)
  const TriMesh can = make_can(0.08, 0.2, size);
  EXPECT_NEAR(can.num_triangles(), 20000, 0.3 * 20000);

  MeshSize by_length;
  by_length.edge_length = 0.01;
  by_length.algorithm = 5;
  const TriMesh plate = make_plate(0.2, 0.1, by_length);
  const double expected = 0.02 / (std::sqrt(3.0) / 4 * 1e-4);
  EXPECT_NEAR(plate.num_triangles(), expected, 0.3 * expected);
  for (int v = 0; v < plate.num_vertices(); ++v) {
    EXPECT_EQ(plate.vertices(v, 2), 0.0);
    EXPECT_LE(std::abs(plate.vertices(v, 0)), 0.1 + 1e-12);
    EXPECT_LE(std::abs(plate.vertices(v, 1)), 0.05 + 1e-12);
  }
  // The bowl's bottom touches z = 0 and the rim is at z = depth; the hemisphere is allowed.
  MeshSize coarse;
  coarse.triangles = 800;
  const TriMesh hemi = make_bowl(0.1, 0.1, coarse);
  EXPECT_NEAR(hemi.vertices.col(2).minCoeff(), 0.0, 1e-9);
  EXPECT_NEAR(hemi.vertices.col(2).maxCoeff(), 0.1, 1e-9);
}

TEST(GeneratorsMore, ParametersValidated) {
  MeshSize s;
  s.triangles = 500;
  EXPECT_NE(input_error([&] { make_sphere(-1, s); }).find("radius"), std::string::npos);
  EXPECT_NE(input_error([&] { make_plate(0.1, 0, s); }).find("side b"), std::string::npos);
  EXPECT_NE(input_error([&] { make_can(0.1, std::nan(""), s); }).find("height"), std::string::npos);
  EXPECT_NE(input_error([&] { make_bowl(0.1, 0.2, s); }).find("depth"), std::string::npos);
  EXPECT_NE(input_error([&] { make_cymbal(0.2, 0.02, 0.2, s); }).find("hole radius"), std::string::npos);
  EXPECT_NE(input_error([&] { make_cymbal(0.2, 0.3, 0.01, s); }).find("dome height"), std::string::npos);
  EXPECT_NE(input_error([&] { make_disc(0.1, MeshSize{}); }).find("no mesh size"), std::string::npos);
  MeshSize quads = s;
  quads.algorithm = 8;
  EXPECT_NE(input_error([&] { make_disc(0.1, quads); }).find("algorithm"), std::string::npos);
  MeshSize tiny;
  tiny.edge_length = 1e-6;
  EXPECT_NE(input_error([&] { make_plate(1, 1, tiny); }).find("triangles"), std::string::npos);
  EXPECT_NE(input_error([&] { make_icosphere(1, 12); }).find("subdivisions"), std::string::npos);
}

// ---------------------------------------------------------------- import and export

// A coarser triangulation of the same surface (for the acoustic domain): the default-size can
// (open top, crease at the bottom) from 20k triangles to edges of about 2 cm keeps its area, its
// free edge (one rim), lies on the input surface, and faces the same way; a closed sphere stays
// closed and outward.
TEST(RemeshSurface, CoarserSameSurfaceSameOrientation) {
  MeshSize size;
  size.triangles = 20000;
  const TriMesh can = make_can(0.08, 0.2, size);
  const TriMesh coarse = remesh_surface(can, 0.02);
  std::printf("can remeshed: %d -> %d triangles\n", can.num_triangles(), coarse.num_triangles());
  EXPECT_LT(coarse.num_triangles(), can.num_triangles() / 10);
  EXPECT_GT(coarse.num_triangles(), 100);
  EXPECT_NEAR(surface_area(coarse), surface_area(can), 0.01 * surface_area(can));
  const EdgeTopology topo = build_edge_topology(coarse);
  double rim = 0;
  for (const auto& e : topo.edges)
    if (e.tri[1] < 0) {
      rim += (coarse.vertices.row(e.v0) - coarse.vertices.row(e.v1)).norm();
      EXPECT_NEAR(coarse.vertices(e.v0, 2), 0.2, 1e-9);  // the free edge is the rim at the top
    }
  EXPECT_NEAR(rim, 2 * M_PI * 0.08, 0.01 * 2 * M_PI * 0.08);
  for (int v = 0; v < coarse.num_vertices(); ++v) {  // on the cylinder or on the bottom disc
    const double x = coarse.vertices(v, 0), y = coarse.vertices(v, 1), z = coarse.vertices(v, 2);
    const double off_wall = std::abs(std::hypot(x, y) - 0.08), off_bottom = std::abs(z);
    EXPECT_LT(std::min(off_wall, off_bottom), 1e-4) << "vertex " << v;
  }
  // Same orientation: the wall's normals point the way the input's do (outward, or inward).
  auto mean_radial = [](const TriMesh& m) {
    double s = 0;
    for (int t = 0; t < m.num_triangles(); ++t) {
      const Eigen::Vector3d a = m.vertices.row(m.triangles(t, 0)), b = m.vertices.row(m.triangles(t, 1)),
                            d = m.vertices.row(m.triangles(t, 2));
      const Eigen::Vector3d c = (a + b + d) / 3, n = (b - a).cross(d - a);
      s += n.dot(Eigen::Vector3d(c.x(), c.y(), 0));
    }
    return s;
  };
  EXPECT_GT(mean_radial(coarse) * mean_radial(can), 0);
  const TriMesh sphere = remesh_surface(make_geodesic_sphere(0.1, 16), 0.03);
  EXPECT_EQ(build_edge_topology(sphere).num_boundary_edges, 0);
  EXPECT_GT(signed_volume(sphere), 0.95 * 4.0 / 3.0 * M_PI * 1e-3);  // outward; flat facets of 3 cm lose about 3 %
}

TEST(MeshIO, ObjAndMshRoundTrip) {
  TriMesh m = make_icosphere(0.1, 2);
  m.vertices.row(3) *= 1.0 / 3.0;  // digits that need all 17
  for (const char* name : {"round.obj", "round.msh", "ROUND.OBJ"}) {
    SCOPED_TRACE(name);
    const std::string path = (temp_dir() / name).string();
    write_mesh(m, path);
    const TriMesh back = read_mesh(path);
    ASSERT_EQ(back.num_vertices(), m.num_vertices());
    ASSERT_EQ(back.num_triangles(), m.num_triangles());
    EXPECT_EQ(back.triangles, m.triangles);
    EXPECT_LE((back.vertices - m.vertices).cwiseAbs().maxCoeff(), 1e-16);
  }
  // Atomic: no temporary file is left beside the outputs.
  for (const auto& entry : fs::directory_iterator(temp_dir()))
    EXPECT_EQ(entry.path().filename().string().find(".tmp"), std::string::npos) << entry.path();
  EXPECT_NE(input_error([&] { write_mesh(m, (temp_dir() / "x.stl").string()); }).find(".obj"), std::string::npos);
  EXPECT_NE(input_error([&] { write_mesh(m, "/nonexistent_dir_xyz/x.obj"); }).find("does not exist"),
            std::string::npos);
}

TEST(MeshIO, ObjForms) {
  const fs::path p = temp_dir() / "forms.obj";
  write_text(p,
             "# comment\nmtllib x.mtl\no thing\n"
             "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0.5 0.5 1\n"
             "vt 0 0\nvn 0 0 1\ng top\nusemtl m\ns off\n"
             "f 1/1/1 2/1/1 3/1/1\n"  // v/vt/vn
             "f 1//1 3//1 4//1\n"     // v//vn
             "f -5/1 -4/1 -1/1\n"     // relative v/vt: 1 2 5
             "f 2 3 5 4\n"            // quad: fan (2,3,5), (2,5,4)
             "l 1 2\n");
  const TriMesh m = read_mesh(p.string());
  EXPECT_EQ(m.num_vertices(), 5);
  ASSERT_EQ(m.num_triangles(), 5);
  EXPECT_EQ(m.triangles.row(0), Eigen::RowVector3i(0, 1, 2));
  EXPECT_EQ(m.triangles.row(1), Eigen::RowVector3i(0, 2, 3));
  EXPECT_EQ(m.triangles.row(2), Eigen::RowVector3i(0, 1, 4));
  EXPECT_EQ(m.triangles.row(3), Eigen::RowVector3i(1, 2, 4));
  EXPECT_EQ(m.triangles.row(4), Eigen::RowVector3i(1, 4, 3));
  EXPECT_EQ(m.vertices.row(4), Eigen::RowVector3d(0.5, 0.5, 1));
}

TEST(MeshIO, ObjErrorsNameTheLine) {
  const fs::path p = temp_dir() / "bad.obj";
  write_text(p, "v 0 0 0\nv 1 0 0\nf 1 2 x\n");
  std::string e = input_error([&] { read_mesh(p.string()); });
  EXPECT_NE(e.find("bad.obj:3:"), std::string::npos) << e;
  write_text(p, "v 0 0 0\nv 1 0\n");
  e = input_error([&] { read_mesh(p.string()); });
  EXPECT_NE(e.find("bad.obj:2:"), std::string::npos) << e;
  write_text(p, "v 0 0 0\nv 1 0 0\nv 0 1 0\n\nf 1 2 7\n");
  e = input_error([&] { read_mesh(p.string()); });
  EXPECT_NE(e.find("bad.obj:5:"), std::string::npos) << e;
  EXPECT_NE(e.find("vertex 7"), std::string::npos) << e;
  write_text(p, "v 0 0 0\nf 1 0 1\n");
  EXPECT_NE(input_error([&] { read_mesh(p.string()); }).find("bad.obj:2:"), std::string::npos);
  write_text(p, "v 0 0 0\n");
  EXPECT_NE(input_error([&] { read_mesh(p.string()); }).find("no triangles"), std::string::npos);
  EXPECT_NE(input_error([&] { read_mesh((temp_dir() / "missing.obj").string()); }).find("cannot open"),
            std::string::npos);
  e = input_error([&] { read_mesh("mesh.3ds"); });
  EXPECT_NE(e.find(".obj, .stl, .ply, .msh"), std::string::npos) << e;
}

TEST(MeshIO, StlAsciiAndBinaryWeld) {
  const TriMesh tet = tetrahedron();
  // ascii, with a negative zero that must weld with +0
  std::string ascii = "solid tet\n";
  for (int t = 0; t < 4; ++t) {
    ascii += "  facet normal 0 0 0\n    outer loop\n";
    for (int i = 0; i < 3; ++i) {
      const Eigen::RowVector3d p = tet.vertices.row(tet.triangles(t, i));
      ascii += "      vertex " + std::string(t == 2 && p.x() == 0 ? "-0" : std::to_string(p.x())) + " " +
               std::to_string(p.y()) + " " + std::to_string(p.z()) + "\n";
    }
    ascii += "    endloop\n  endfacet\n";
  }
  ascii += "endsolid tet\n";
  write_text(temp_dir() / "tet_ascii.stl", ascii);
  // binary, whose 80-byte header starts with "solid" (as some exporters write)
  std::string bin(84, '\0');
  std::memcpy(&bin[0], "solid binary", 12);
  const uint32_t n = 4;
  std::memcpy(&bin[80], &n, 4);
  for (int t = 0; t < 4; ++t) {
    float rec[12] = {0};
    for (int i = 0; i < 3; ++i)
      for (int c = 0; c < 3; ++c) rec[3 + 3 * i + c] = float(tet.vertices(tet.triangles(t, i), c));
    bin.append(reinterpret_cast<const char*>(rec), sizeof rec);
    bin.append(2, '\0');
  }
  write_text(temp_dir() / "tet_binary.STL", bin);

  for (const char* name : {"tet_ascii.stl", "tet_binary.STL"}) {
    SCOPED_TRACE(name);
    TriMesh m = read_mesh((temp_dir() / name).string());
    EXPECT_EQ(m.num_vertices(), 4);
    EXPECT_EQ(m.num_triangles(), 4);
    EXPECT_NEAR(signed_volume(m), 1e-3 / 6, 1e-9);
    EXPECT_TRUE(check(m, true).closed);
  }
  write_text(temp_dir() / "trunc.stl", bin.substr(0, bin.size() - 10));
  EXPECT_NE(input_error([&] { read_mesh((temp_dir() / "trunc.stl").string()); }).find("binary"), std::string::npos);
  write_text(temp_dir() / "bad.stl", "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nendloop\n");
  EXPECT_NE(input_error([&] { read_mesh((temp_dir() / "bad.stl").string()); }).find("bad.stl:6:"), std::string::npos);
}

namespace {
template <class T>
void put(std::string& s, T v, bool big_endian = false) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  if (big_endian) std::reverse(b, b + sizeof(T));
  s.append(b, sizeof(T));
}
}  // namespace

TEST(MeshIO, PlyAsciiAndBinary) {
  // A unit square pyramid's four sides and a quad base: 5 vertices, 4 + 2 triangles.
  const double xyz[5][3] = {{0, 0, 0}, {0.1, 0, 0}, {0.1, 0.1, 0}, {0, 0.1, 0}, {0.05, 0.05, 0.1}};
  const std::vector<std::vector<int>> faces = {{0, 1, 4}, {1, 2, 4}, {2, 3, 4}, {3, 0, 4}, {0, 3, 2, 1}};
  std::string ascii =
      "ply\nformat ascii 1.0\ncomment made by hand\nelement vertex 5\nproperty float x\nproperty float y\n"
      "property float z\nproperty uchar red\nelement face 5\nproperty list uchar int vertex_indices\n"
      "element edge 1\nproperty int vertex1\nproperty int vertex2\nend_header\n";
  for (const auto& p : xyz) ascii += std::to_string(p[0]) + " " + std::to_string(p[1]) + " " + std::to_string(p[2]) + " 255\n";
  for (const auto& f : faces) {
    ascii += std::to_string(f.size());
    for (int i : f) ascii += " " + std::to_string(i);
    ascii += "\n";
  }
  ascii += "0 1\n";
  write_text(temp_dir() / "pyr_ascii.ply", ascii);

  for (bool big : {false, true}) {
    std::string bin = std::string("ply\nformat ") + (big ? "binary_big_endian" : "binary_little_endian") +
                      " 1.0\nelement vertex 5\nproperty double y\nproperty float confidence\nproperty double x\n"
                      "property double z\nelement face 5\nproperty uchar flags\n"
                      "property list int uint vertex_index\nend_header\n";
    for (const auto& p : xyz) {  // y before x, as the header says
      put(bin, p[1], big);
      put(bin, 0.5f, big);
      put(bin, p[0], big);
      put(bin, p[2], big);
    }
    for (const auto& f : faces) {
      put(bin, uint8_t(7), big);
      put(bin, int32_t(f.size()), big);
      for (int i : f) put(bin, uint32_t(i), big);
    }
    write_text(temp_dir() / (big ? "pyr_be.ply" : "pyr_le.ply"), bin);
  }

  for (const char* name : {"pyr_ascii.ply", "pyr_le.ply", "pyr_be.ply"}) {
    SCOPED_TRACE(name);
    TriMesh m = read_mesh((temp_dir() / name).string());
    ASSERT_EQ(m.num_vertices(), 5);
    ASSERT_EQ(m.num_triangles(), 6);
    EXPECT_NEAR(m.vertices(4, 2), 0.1, 1e-7);
    EXPECT_NEAR(m.vertices(1, 0), 0.1, 1e-7);
    EXPECT_NEAR(m.vertices(1, 1), 0.0, 1e-7);
    EXPECT_EQ(m.triangles.row(4), Eigen::RowVector3i(0, 3, 2));
    EXPECT_EQ(m.triangles.row(5), Eigen::RowVector3i(0, 2, 1));
    EXPECT_NEAR(signed_volume(m), 0.01 * 0.1 / 3, 1e-9);
    EXPECT_TRUE(check(m, true).closed);
  }
  write_text(temp_dir() / "bad.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                                     "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
                                     "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 9\n");
  const std::string e = input_error([&] { read_mesh((temp_dir() / "bad.ply").string()); });
  EXPECT_NE(e.find("bad.ply:13:"), std::string::npos) << e;
  EXPECT_NE(e.find("vertex 9"), std::string::npos) << e;
}

TEST(MeshIO, MshWithSeveralEntitiesAndSparseTags) {
  // MSH 2.2: two triangles on two surfaces, node tags not 1..N (gmsh drops node 20, which no
  // element uses).
  write_text(temp_dir() / "two.msh",
             "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n5\n"
             "7 0 0 0\n3 0.1 0 0\n9 0.1 0.1 0\n4 0 0.1 0\n20 0 0 0.5\n$EndNodes\n"
             "$Elements\n2\n1 2 2 0 1 7 3 9\n2 2 2 0 2 7 9 4\n$EndElements\n");
  TriMesh m = read_mesh((temp_dir() / "two.msh").string());
  ASSERT_EQ(m.num_vertices(), 4);
  ASSERT_EQ(m.num_triangles(), 2);
  // Vertices are indexed in tag order: 3, 4, 7, 9.
  EXPECT_EQ(m.vertices.row(2), Eigen::RowVector3d(0, 0, 0));
  std::vector<Eigen::RowVector3i> rows = {m.triangles.row(0), m.triangles.row(1)};
  std::sort(rows.begin(), rows.end(), [](const auto& a, const auto& b) { return a(1) < b(1); });
  EXPECT_EQ(rows[0], Eigen::RowVector3i(2, 0, 3));
  EXPECT_EQ(rows[1], Eigen::RowVector3i(2, 3, 1));
  const MeshReport r = check(m);
  EXPECT_EQ(r.vertices, 4);
  EXPECT_FALSE(r.closed);

  write_text(temp_dir() / "garbage.msh", "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\n1 3 1 3\n2 1 0 3\n1\n");
  EXPECT_NE(input_error([&] { read_mesh((temp_dir() / "garbage.msh").string()); }).find("garbage.msh"),
            std::string::npos);
  write_text(temp_dir() / "points.msh",
             "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n1\n1 0 0 0\n$EndNodes\n$Elements\n1\n1 15 2 0 1 1\n"
             "$EndElements\n");
  EXPECT_NE(input_error([&] { read_mesh((temp_dir() / "points.msh").string()); }).find("no surface triangles"),
            std::string::npos);
  EXPECT_NE(input_error([&] { read_mesh((temp_dir() / "missing.msh").string()); }).find("cannot open"),
            std::string::npos);
}

// ---------------------------------------------------------------- checks

TEST(MeshChecks, Units) {
  EXPECT_EQ(parse_length_unit("mm"), LengthUnit::mm);
  EXPECT_EQ(parse_length_unit("cm"), LengthUnit::cm);
  EXPECT_EQ(parse_length_unit("m"), LengthUnit::m);
  EXPECT_NE(input_error([] { parse_length_unit("km"); }).find("m, cm, mm"), std::string::npos);
  EXPECT_EQ(metres_per_unit(LengthUnit::unspecified), 1.0);
  EXPECT_EQ(metres_per_unit(LengthUnit::mm), 1e-3);
  EXPECT_EQ(metres_per_unit(LengthUnit::cm), 1e-2);
}

TEST(MeshChecks, ScaleNeedsUnits) {
  // A sphere of radius 80 (millimetres, really): diagonal 277 "m" is refused without units.
  TriMesh mm = make_icosphere(80, 2);
  std::string e = input_error([&] { check(mm); });
  EXPECT_NE(e.find("implausible"), std::string::npos) << e;
  EXPECT_NE(e.find("--units mm"), std::string::npos) << e;
  EXPECT_NE(e.find("test.obj"), std::string::npos) << e;
  const RowMatrixX3d original = mm.vertices;
  const MeshReport r = check(mm, true, LengthUnit::mm);
  EXPECT_LE((mm.vertices - 1e-3 * original).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_NEAR(r.bbox_diagonal, 1e-3 * bounding_box_diagonal(TriMesh{original, mm.triangles}), 1e-12);
  EXPECT_NEAR(r.area, surface_area(mm), 1e-15);

  TriMesh giant = make_icosphere(100, 1);  // 100 m: a giant, or the wrong unit
  EXPECT_NE(input_error([&] { check(giant); }).find("implausible"), std::string::npos);
  TriMesh tiny = make_icosphere(1e-4, 1);
  e = input_error([&] { check(tiny); });
  EXPECT_NE(e.find("implausible"), std::string::npos) << e;
  TriMesh tiny_m = tiny;
  EXPECT_NO_THROW(check(tiny_m, true, LengthUnit::m));  // the user says it really is that small
  TriMesh cm = make_icosphere(8, 1);
  check(cm, true, LengthUnit::cm);
  EXPECT_NEAR(cm.vertices.row(0).norm(), 0.08, 1e-15);
}

TEST(MeshChecks, NonFiniteAndOutOfRange) {
  TriMesh m = tetrahedron();
  m.vertices(2, 1) = std::nan("");
  std::string e = input_error([&] { check(m); });
  EXPECT_NE(e.find("non-finite"), std::string::npos) << e;
  EXPECT_NE(e.find("vertex 2"), std::string::npos) << e;
  m = tetrahedron();
  m.vertices(1, 0) = INFINITY;
  EXPECT_NE(input_error([&] { check(m); }).find("vertex 1"), std::string::npos);
  m = tetrahedron();
  m.triangles(3, 2) = 4;
  e = input_error([&] { check(m); });
  EXPECT_NE(e.find("refers to vertex 4"), std::string::npos) << e;
  EXPECT_NE(e.find("triangle 3"), std::string::npos) << e;
  m.triangles(3, 2) = -1;
  EXPECT_NE(input_error([&] { check(m); }).find("refers to vertex -1"), std::string::npos);
  TriMesh empty;
  EXPECT_NE(input_error([&] { check(empty); }).find("no triangles"), std::string::npos);
}

TEST(MeshChecks, DegenerateAndDuplicate) {
  TriMesh m = tetrahedron();
  m.vertices.conservativeResize(5, 3);
  m.vertices.row(4) = 0.5 * (m.vertices.row(1) + m.vertices.row(2));  // on edge 1-2: zero area
  m.triangles.conservativeResize(5, 3);
  m.triangles.row(4) << 1, 4, 2;
  std::string e = input_error([&] { check(m); });
  EXPECT_NE(e.find("1 degenerate"), std::string::npos) << e;
  EXPECT_NE(e.find("triangle 4"), std::string::npos) << e;
  m = tetrahedron();
  m.triangles(0, 2) = m.triangles(0, 0);  // repeated index
  EXPECT_NE(input_error([&] { check(m); }).find("degenerate"), std::string::npos);

  m = tetrahedron();
  m.triangles.conservativeResize(6, 3);
  m.triangles.row(4) << 2, 3, 1;  // a rotation of triangle 3
  m.triangles.row(5) << 0, 1, 2;  // triangle 0 the other way round
  e = input_error([&] { check(m); });
  EXPECT_NE(e.find("2 duplicate triangles"), std::string::npos) << e;
  EXPECT_NE(e.find("triangle 4"), std::string::npos) << e;
}

TEST(MeshChecks, NonManifoldEdgeAndVertex) {
  // Three fins on the edge 0-1.
  TriMesh fins = mesh_of({{0, 0, 0}, {0.1, 0, 0}, {0.05, 0.1, 0}, {0.05, -0.1, 0}, {0.05, 0, 0.1}},
                         {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}});
  std::string e = input_error([&] { check(fins); });
  EXPECT_NE(e.find("1 non-manifold edges"), std::string::npos) << e;
  EXPECT_NE(e.find("vertices 0-1"), std::string::npos) << e;
  EXPECT_NE(input_error([&] { build_edge_topology(fins); }).find("non-manifold"), std::string::npos);

  // Two cones tip to tip: two tetrahedra sharing only vertex 0.
  TriMesh pinch = mesh_of({{0, 0, 0}, {0.1, 0, 0}, {0, 0.1, 0}, {0.03, 0.03, 0.1}, {-0.1, 0, 0}, {0, -0.1, 0},
                           {-0.03, -0.03, -0.1}},
                          {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}, {0, 5, 4}, {0, 4, 6}, {0, 6, 5}, {4, 5, 6}});
  e = input_error([&] { check(pinch); });
  EXPECT_NE(e.find("non-manifold vertices"), std::string::npos) << e;
  EXPECT_NE(e.find("vertex 0"), std::string::npos) << e;
}

TEST(MeshChecks, OrientationRepairedOrRefused) {
  // One triangle flipped: re-oriented, no error.
  TriMesh m = make_icosphere(0.1, 2);
  std::swap(m.triangles(7, 0), m.triangles(7, 1));
  MeshReport r = check(m, true);
  EXPECT_FALSE(r.orientation_flipped);  // the majority was outward already
  EXPECT_NEAR(signed_volume(m), signed_volume(make_icosphere(0.1, 2)), 1e-15);
  EXPECT_EQ(build_edge_topology(m).num_boundary_edges, 0);

  // All inward: turned outward and reported.
  TriMesh inward = make_icosphere(0.1, 1);
  inward.triangles.col(1).swap(inward.triangles.col(2));
  r = check(inward, true);
  EXPECT_TRUE(r.orientation_flipped);
  EXPECT_GT(signed_volume(inward), 0);

  // Two separate spheres, one inward: each component is turned outward on its own.
  TriMesh a = make_icosphere(0.05, 1), b = make_icosphere(0.05, 1);
  b.triangles.col(1).swap(b.triangles.col(2));
  TriMesh two;
  two.vertices.resize(2 * a.num_vertices(), 3);
  two.vertices << a.vertices, (b.vertices.rowwise() + Eigen::RowVector3d(0.2, 0, 0));
  two.triangles.resize(2 * a.num_triangles(), 3);
  two.triangles << a.triangles, (b.triangles.array() + a.num_vertices()).matrix();
  r = check(two, true);
  EXPECT_EQ(r.components, 2);
  EXPECT_TRUE(r.orientation_flipped);
  EXPECT_NEAR(signed_volume(two), 2 * signed_volume(a), 1e-15);

  // A Moebius strip cannot be oriented.
  const int n = 16;
  TriMesh strip;
  strip.vertices.resize(2 * n, 3);
  for (int i = 0; i < n; ++i) {
    const double th = 2 * kPi * i / n;
    const Eigen::RowVector3d centre(0.1 * std::cos(th), 0.1 * std::sin(th), 0);
    const Eigen::RowVector3d width =
        0.02 * (std::cos(th / 2) * Eigen::RowVector3d(std::cos(th), std::sin(th), 0) +
                std::sin(th / 2) * Eigen::RowVector3d(0, 0, 1));
    strip.vertices.row(2 * i) = centre - width;
    strip.vertices.row(2 * i + 1) = centre + width;
  }
  strip.triangles.resize(2 * n, 3);
  for (int i = 0; i < n; ++i) {
    const int a0 = 2 * i, a1 = 2 * i + 1;
    // After a full turn the width has turned by π: the ends join with the sides swapped.
    const int b0 = i + 1 < n ? 2 * (i + 1) : 1, b1 = i + 1 < n ? 2 * (i + 1) + 1 : 0;
    strip.triangles.row(2 * i) << a0, b0, b1;
    strip.triangles.row(2 * i + 1) << a0, b1, a1;
  }
  const std::string e = input_error([&] { check(strip); });
  EXPECT_NE(e.find("non-orientable"), std::string::npos) << e;
}

TEST(MeshChecks, OpenWhereClosedRequiredAndUnreferenced) {
  TriMesh m = tetrahedron();
  m.triangles.conservativeResize(3, 3);  // drop a face: 3 boundary edges
  const std::string e = input_error([&] { check(m, true); });
  EXPECT_NE(e.find("open"), std::string::npos) << e;
  EXPECT_NE(e.find("3 boundary edges"), std::string::npos) << e;
  TriMesh open = m;
  const MeshReport r = check(open, false);
  EXPECT_FALSE(r.closed);
  EXPECT_EQ(r.boundary_edges, 3);

  TriMesh extra = tetrahedron();
  extra.vertices.conservativeResize(6, 3);
  // Move vertex 2 to slot 5, leaving slots 2 and 4 unused (and far off: the scale check must
  // not count them).
  extra.vertices.row(4) << 9, 9, 9;
  extra.vertices.row(5) = extra.vertices.row(2);
  extra.vertices.row(2) << -9, 9, 9;
  for (int t = 0; t < extra.num_triangles(); ++t)
    for (int i = 0; i < 3; ++i)
      if (extra.triangles(t, i) == 2) extra.triangles(t, i) = 5;
  const MeshReport rx = check(extra, true);
  EXPECT_EQ(rx.unreferenced_vertices_removed, 2);
  EXPECT_EQ(rx.vertices, 4);
  EXPECT_NEAR(signed_volume(extra), 1e-3 / 6, 1e-18);
  EXPECT_EQ(extra.vertices.row(3), Eigen::RowVector3d(0, 0.1, 0));  // kept in order: 0 1 3 5
}
