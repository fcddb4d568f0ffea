// The `*.modes.h5` file (docs/file-formats.md#modesh5-a-modal-model): round trip, schema checks with errors that name
// the file, the field and the fix, files written by other programs, atomic writes, `info`, VTU.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <sstream>

#include "common/error.h"
#include "common/h5.h"
#include "modal/modal_model.h"
#include "modal/vtu_writer.h"
#include "cli/artifact_info.h"

namespace fs = std::filesystem;
using namespace shellsound;

namespace {

constexpr double kTwoPi = 6.283185307179586476925286766559;

// A closed tetrahedron surface, outward oriented: 4 vertices, 4 triangles, 6 edges.
TriMesh tetrahedron_surface() {
  TriMesh mesh;
  mesh.vertices.resize(4, 3);
  mesh.vertices << 0, 0, 0, 0.1, 0, 0, 0, 0.1, 0, 0, 0, 0.1;
  mesh.triangles.resize(4, 3);
  mesh.triangles << 0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3;
  return mesh;
}

ModalModel small_shell() {
  ModalModel m;
  m.mesh = tetrahedron_surface();
  m.material = {"steel", 2e11, 0.3, 7850, 1e-3, 5, 3e-8, "test values"};
  m.kind = "shell";
  m.closed = true;
  m.rigid_modes_removed = 6;
  m.bending_model = "midedge";
  const double f[3] = {100.0, 250.5, 612.25};
  m.eigenvalues.resize(3);
  for (int i = 0; i < 3; ++i) m.eigenvalues(i) = std::pow(kTwoPi * f[i], 2);
  m.residuals.resize(3);
  m.residuals << 1e-12, 3e-11, 2.5e-10;
  std::mt19937 rng(42);
  std::normal_distribution<double> normal;
  for (int i = 0; i < 3; ++i) {
    RowMatrixX3d phi(4, 3);
    for (int k = 0; k < 12; ++k) phi.data()[k] = normal(rng);
    m.shapes.push_back(phi);
  }
  m.edge_angles.resize(3, 6);
  for (int k = 0; k < 18; ++k) m.edge_angles.data()[k] = normal(rng);
  return m;
}

ModalModel small_solid() {
  ModalModel m = small_shell();
  m.kind = "solid";
  m.closed = true;
  m.bending_model.clear();
  m.edge_angles.resize(0, 0);
  m.material.thickness = 0;
  m.fe_degree = 2;
  m.tetrahedra.resize(1, 4);
  m.tetrahedra << 0, 1, 2, 3;
  return m;
}

void expect_same(const ModalModel& a, const ModalModel& b) {
  EXPECT_EQ(a.mesh.vertices, b.mesh.vertices);
  EXPECT_EQ(a.mesh.triangles, b.mesh.triangles);
  EXPECT_EQ(a.tetrahedra, b.tetrahedra);
  EXPECT_EQ(a.material.name, b.material.name);
  EXPECT_EQ(a.material.youngs_modulus, b.material.youngs_modulus);
  EXPECT_EQ(a.material.poisson_ratio, b.material.poisson_ratio);
  EXPECT_EQ(a.material.density, b.material.density);
  EXPECT_EQ(a.material.thickness, b.material.thickness);
  EXPECT_EQ(a.material.mass_damping, b.material.mass_damping);
  EXPECT_EQ(a.material.stiffness_damping, b.material.stiffness_damping);
  EXPECT_EQ(a.material.source, b.material.source);
  EXPECT_EQ(a.kind, b.kind);
  EXPECT_EQ(a.closed, b.closed);
  EXPECT_EQ(a.rigid_modes_removed, b.rigid_modes_removed);
  EXPECT_EQ(a.fe_degree, b.fe_degree);
  EXPECT_EQ(a.bending_model, b.bending_model);
  EXPECT_EQ(a.membrane_model, b.membrane_model);
  EXPECT_EQ(a.eigenvalues, b.eigenvalues);
  EXPECT_EQ(a.residuals, b.residuals);
  ASSERT_EQ(a.shapes.size(), b.shapes.size());
  for (size_t i = 0; i < a.shapes.size(); ++i) EXPECT_EQ(a.shapes[i], b.shapes[i]) << "mode " << i;
  EXPECT_EQ(a.edge_angles, b.edge_angles);
}

// Runs f, expects an InputError whose message contains every one of `parts`.
void expect_input_error(const std::function<void()>& f, const std::vector<std::string>& parts) {
  try {
    f();
    ADD_FAILURE() << "no InputError thrown";
  } catch (const InputError& e) {
    for (const std::string& p : parts) EXPECT_NE(std::string(e.what()).find(p), std::string::npos)
        << "message lacks '" << p << "':\n" << e.what();
    EXPECT_FALSE(e.fix().empty());
  }
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

size_t count(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (size_t pos = text.find(what); pos != std::string::npos; pos = text.find(what, pos + what.size())) ++n;
  return n;
}

// Writes a modes file by hand with the h5 wrapper, with one thing broken on request.
struct Breakage {
  std::string schema = "shellsound.modes";  // empty: leave the attribute out
  long long schema_version = 1;
  std::string kind = "shell";
  int extra_shape_vertices = 0;  // shapes [r, N + extra, 3]
  std::string skip_dataset;      // leave this dataset out
  bool nan_in_shapes = false;
  long long first_triangle_index = 0;
  double frequency_factor = 1;  // e.g. 2 pi: frequencies stored in rad/s
  double youngs_modulus = 2e11;
};

void hand_write(const std::string& path, const ModalModel& m, const Breakage& b) {
  h5::File f = h5::File::create(path);
  if (!b.schema.empty()) f.set_attr("/", "schema", b.schema);
  f.set_attr("/", "schema_version", b.schema_version);
  f.set_attr("/", "created_by", std::string("test hand writer"));
  f.set_attr("/", "kind", b.kind);
  f.set_attr("/", "closed", 1LL);
  f.set_attr("/", "rigid_modes_removed", 6LL);
  auto write = [&](const std::string& name, auto&& data) {
    if (name != b.skip_dataset) f.write(name, data);
  };
  write("/mesh/vertices", h5::RowMatrixXd(m.mesh.vertices));
  h5::RowMatrixXl tri = m.mesh.triangles.cast<long long>();
  tri(0, 0) = b.first_triangle_index;
  write("/mesh/triangles", tri);
  f.create_group("/material");
  f.set_attr("/material", "name", std::string("steel"));
  f.set_attr("/material", "youngs_modulus", b.youngs_modulus);
  f.set_attr("/material", "poisson_ratio", 0.3);
  f.set_attr("/material", "density", 7850.0);
  f.set_attr("/material", "thickness", 1e-3);
  f.set_attr("/material", "mass_damping", 5.0);
  f.set_attr("/material", "stiffness_damping", 3e-8);
  const int r = m.num_modes(), n = m.mesh.num_vertices() + b.extra_shape_vertices;
  std::vector<double> lambda(m.eigenvalues.data(), m.eigenvalues.data() + r), freq;
  for (int i = 0; i < r; ++i) freq.push_back(b.frequency_factor * m.frequency_hz(i));
  write("/modes/eigenvalues", lambda);
  write("/modes/frequencies", freq);
  std::vector<double> shapes(size_t(r) * n * 3, 0.25);
  if (b.nan_in_shapes) shapes[size_t(n) * 3 + 4] = std::nan("");
  if (b.skip_dataset != "/modes/shapes") f.write3("/modes/shapes", shapes, hsize_t(r), hsize_t(n), 3);
  write("/modes/residuals", std::vector<double>(size_t(r), 1e-12));
}

class ModalModelFile : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string name = ::testing::UnitTest::GetInstance()->current_test_info()->name();
    dir_ = fs::temp_directory_path() / ("shellsound_test_modes_" + name + "_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::permissions(dir_, fs::perms::owner_all, fs::perm_options::add, ec);
    if (!std::getenv("SHELLSOUND_KEEP_TEST_FILES")) fs::remove_all(dir_, ec);  // keep them to inspect
  }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

}  // namespace

TEST_F(ModalModelFile, FrequencyIsSqrtLambdaOverTwoPi) {
  ModalModel m = small_shell();
  EXPECT_NEAR(m.frequency_hz(0), 100.0, 1e-10);
  m.eigenvalues(0) = -1e-6;  // a rigid mode left in, rounded below zero
  EXPECT_EQ(m.frequency_hz(0), 0.0);
}

TEST_F(ModalModelFile, ShellRoundTripIsExact) {
  const ModalModel m = small_shell();
  write_modal_model(m, path("shell.modes.h5"));
  expect_same(m, read_modal_model(path("shell.modes.h5")));

  // The stored attributes and datasets follow docs/file-formats.md#modesh5-a-modal-model literally.
  const h5::File f = h5::File::open_read(path("shell.modes.h5"));
  EXPECT_EQ(f.attr_string("/", "schema"), "shellsound.modes");
  EXPECT_EQ(f.attr_int("/", "schema_version"), 1);
  EXPECT_EQ(f.attr_string("/", "created_by"), "shellsound " SHELLSOUND_VERSION);
  EXPECT_EQ(f.attr_int("/", "closed"), 1);
  EXPECT_EQ(f.shape("/mesh/triangles"), (std::vector<hsize_t>{4, 3}));
  EXPECT_EQ(f.shape("/modes/shapes"), (std::vector<hsize_t>{3, 4, 3}));
  EXPECT_EQ(f.shape("/modes/edge_angles"), (std::vector<hsize_t>{3, 6}));
  EXPECT_FALSE(f.exists("/mesh/tetrahedra"));
  const std::vector<double> freq = f.read_doubles("/modes/frequencies");
  EXPECT_NEAR(freq[1], 250.5, 1e-9);
}

// The membrane model is an optional attribute: absent (the constant-strain triangle), or named.
TEST_F(ModalModelFile, MembraneModelAttributeRoundTripsAndUnknownOnesAreRefused) {
  ModalModel m = small_shell();
  write_modal_model(m, path("cst.modes.h5"));
  EXPECT_FALSE(h5::File::open_read(path("cst.modes.h5")).has_attr("/", "membrane_model"));
  for (const char* membrane : {"smoothed", "curved"}) {
    m.membrane_model = membrane;
    write_modal_model(m, path(std::string(membrane) + ".modes.h5"));
    expect_same(m, read_modal_model(path(std::string(membrane) + ".modes.h5")));
  }
  m.membrane_model = "quadratic";
  write_modal_model(m, path("unknown.modes.h5"));
  expect_input_error([&] { read_modal_model(path("unknown.modes.h5")); },
                     {"membrane_model", "quadratic", "curved", "smoothed"});
}

TEST_F(ModalModelFile, SolidRoundTripIsExact) {
  const ModalModel m = small_solid();
  write_modal_model(m, path("solid.modes.h5"));
  expect_same(m, read_modal_model(path("solid.modes.h5")));
  const h5::File f = h5::File::open_read(path("solid.modes.h5"));
  EXPECT_EQ(f.attr_int("/", "fe_degree"), 2);
  EXPECT_FALSE(f.has_attr("/material", "thickness"));
  EXPECT_FALSE(f.has_attr("/", "bending_model"));
}

TEST_F(ModalModelFile, InfoSummarizesTheModel) {
  write_modal_model(small_shell(), path("shell.modes.h5"));
  const std::string info = describe_artifact(path("shell.modes.h5"));
  for (const char* part :
       {"shellsound.modes version 1", "shellsound " SHELLSOUND_VERSION, "shell (closed)", "midedge", "steel",
        "E = 2e+11 Pa", "nu = 0.3", "rho = 7850", "h = 0.001 m", "mass_damping = 5", "stiffness_damping = 3e-08",
        "4 vertices, 4 triangles", "3 modes", "6 rigid modes removed", "100 .. 612.25 Hz", "max residual",
        "2.500e-10", "file size", "250.5"})
    EXPECT_NE(info.find(part), std::string::npos) << "summary lacks '" << part << "':\n" << info;

  write_modal_model(small_solid(), path("solid.modes.h5"));
  const std::string solid = describe_artifact(path("solid.modes.h5"));
  EXPECT_NE(solid.find("1 tetrahedron"), std::string::npos) << solid;
  EXPECT_NE(solid.find("FE degree 2"), std::string::npos) << solid;
}

TEST_F(ModalModelFile, InfoRefusesUnknownOrMissingSchema) {
  Breakage b;
  b.schema = "acme.mesh";
  hand_write(path("acme.h5"), small_shell(), b);
  expect_input_error([&] { describe_artifact(path("acme.h5")); },
                     {path("acme.h5"), "unknown schema 'acme.mesh'", "shellsound.modes"});
  b.schema = "";
  hand_write(path("none.h5"), small_shell(), b);
  expect_input_error([&] { describe_artifact(path("none.h5")); }, {path("none.h5"), "schema", "shellsound.modes"});
  // info runs the full check: a broken modes file is refused, not summarized.
  Breakage nan;
  nan.nan_in_shapes = true;
  hand_write(path("nan.modes.h5"), small_shell(), nan);
  expect_input_error([&] { describe_artifact(path("nan.modes.h5")); }, {"/modes/shapes", "non-finite"});
}

TEST_F(ModalModelFile, CorruptFileIsNotHdf5) {
  std::mt19937 rng(7);
  std::ofstream out(path("random.modes.h5"), std::ios::binary);
  for (int k = 0; k < 4096; ++k) out.put(char(rng() & 0xff));
  out.close();
  expect_input_error([&] { read_modal_model(path("random.modes.h5")); }, {path("random.modes.h5"), "not an HDF5"});
  expect_input_error([&] { describe_artifact(path("random.modes.h5")); }, {"not an HDF5"});
  expect_input_error([&] { read_modal_model(path("absent.modes.h5")); }, {path("absent.modes.h5"), "no such file"});
}

TEST_F(ModalModelFile, TruncatedFileIsRefused) {
  write_modal_model(small_shell(), path("full.modes.h5"));
  const std::string bytes = slurp(path("full.modes.h5"));
  std::ofstream(path("half.modes.h5"), std::ios::binary).write(bytes.data(), std::streamsize(bytes.size() / 2));
  expect_input_error([&] { read_modal_model(path("half.modes.h5")); }, {path("half.modes.h5")});
}

TEST_F(ModalModelFile, WrongSchemaSaysWhichItIsAndWhichWasExpected) {
  Breakage b;
  b.schema = "shellsound.ffat";
  hand_write(path("obj.ffat.h5"), small_shell(), b);
  expect_input_error([&] { read_modal_model(path("obj.ffat.h5")); },
                     {path("obj.ffat.h5"), "schema", "'shellsound.ffat'", "expected 'shellsound.modes'"});
  Breakage v;
  v.schema_version = 2;
  hand_write(path("v2.modes.h5"), small_shell(), v);
  expect_input_error([&] { read_modal_model(path("v2.modes.h5")); }, {"schema_version", "2", "not supported"});
  Breakage k;
  k.kind = "membrane";
  hand_write(path("kind.modes.h5"), small_shell(), k);
  expect_input_error([&] { read_modal_model(path("kind.modes.h5")); }, {"kind", "membrane", "shell", "solid"});
}

TEST_F(ModalModelFile, ShapeMismatchNamesTheDatasetAndTheShapes) {
  Breakage b;
  b.extra_shape_vertices = 1;
  hand_write(path("shape.modes.h5"), small_shell(), b);
  expect_input_error([&] { read_modal_model(path("shape.modes.h5")); },
                     {path("shape.modes.h5"), "/modes/shapes", "[3, 5, 3]", "[3, 4, 3]"});
}

TEST_F(ModalModelFile, MissingDatasetIsNamed) {
  for (const char* name : {"/modes/shapes", "/modes/eigenvalues", "/modes/frequencies", "/mesh/triangles",
                           "/mesh/vertices"}) {
    Breakage b;
    b.skip_dataset = name;
    hand_write(path("missing.modes.h5"), small_shell(), b);
    expect_input_error([&] { read_modal_model(path("missing.modes.h5")); }, {name, "missing dataset"});
  }
}

TEST_F(ModalModelFile, BadValuesAreRefused) {
  Breakage nan;
  nan.nan_in_shapes = true;
  hand_write(path("nan.modes.h5"), small_shell(), nan);
  expect_input_error([&] { read_modal_model(path("nan.modes.h5")); }, {"/modes/shapes", "non-finite", "mode 1, vertex 1, component y"});

  Breakage index;
  index.first_triangle_index = 4;
  hand_write(path("index.modes.h5"), small_shell(), index);
  expect_input_error([&] { read_modal_model(path("index.modes.h5")); }, {"/mesh/triangles", "index 4", "out of range"});

  Breakage radians;
  radians.frequency_factor = kTwoPi;  // rad/s stored as Hz
  hand_write(path("rad.modes.h5"), small_shell(), radians);
  expect_input_error([&] { read_modal_model(path("rad.modes.h5")); }, {"/modes/frequencies", "mode 0", "Hz"});

  Breakage material;
  material.youngs_modulus = -1;
  hand_write(path("material.modes.h5"), small_shell(), material);
  expect_input_error([&] { read_modal_model(path("material.modes.h5")); },
                     {path("material.modes.h5"), "/material", "youngs_modulus"});
}

// What another FE package would write with the raw HDF5 C API: only the schema's fields
// (docs/file-formats.md#modesh5-a-modal-model), single precision data, 32-bit triangles,
// variable-length strings, no residuals.
TEST_F(ModalModelFile, FileFromAnotherProgramViaCApiReads) {
  const std::string p = path("other.modes.h5");
  {
    hid_t f = H5Fcreate(p.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    auto str_attr = [](hid_t obj, const char* name, const char* value) {
      hid_t t = H5Tcopy(H5T_C_S1);
      H5Tset_size(t, H5T_VARIABLE);
      hid_t s = H5Screate(H5S_SCALAR);
      hid_t a = H5Acreate2(obj, name, t, s, H5P_DEFAULT, H5P_DEFAULT);
      H5Awrite(a, t, &value);
      H5Aclose(a), H5Sclose(s), H5Tclose(t);
    };
    auto num_attr = [](hid_t obj, const char* name, hid_t file_type, hid_t mem_type, const void* v) {
      hid_t s = H5Screate(H5S_SCALAR);
      hid_t a = H5Acreate2(obj, name, file_type, s, H5P_DEFAULT, H5P_DEFAULT);
      H5Awrite(a, mem_type, v);
      H5Aclose(a), H5Sclose(s);
    };
    auto dataset = [](hid_t loc, const char* name, hid_t file_type, hid_t mem_type, std::vector<hsize_t> dims,
                      const void* data) {
      hid_t s = H5Screate_simple(int(dims.size()), dims.data(), nullptr);
      hid_t d = H5Dcreate2(loc, name, file_type, s, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
      H5Dwrite(d, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data);
      H5Dclose(d), H5Sclose(s);
    };
    const int one = 1, zero = 0;
    str_attr(f, "schema", "shellsound.modes");
    num_attr(f, "schema_version", H5T_STD_I32LE, H5T_NATIVE_INT, &one);
    str_attr(f, "created_by", "OtherFEM 3.2");
    str_attr(f, "kind", "shell");
    num_attr(f, "closed", H5T_STD_I32LE, H5T_NATIVE_INT, &one);
    num_attr(f, "rigid_modes_removed", H5T_STD_I32LE, H5T_NATIVE_INT, &zero);
    hid_t mesh = H5Gcreate2(f, "mesh", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    const float v[12] = {0, 0, 0, 0.1f, 0, 0, 0, 0.1f, 0, 0, 0, 0.1f};
    const int t[12] = {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3};
    dataset(mesh, "vertices", H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, {4, 3}, v);
    dataset(mesh, "triangles", H5T_STD_I32LE, H5T_NATIVE_INT, {4, 3}, t);
    H5Gclose(mesh);
    hid_t mat = H5Gcreate2(f, "material", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    str_attr(mat, "name", "aluminium");
    const double E = 7e10, nu = 0.33, rho = 2700, h = 2e-3, alpha = 2, beta = 1e-8;
    num_attr(mat, "youngs_modulus", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &E);
    num_attr(mat, "poisson_ratio", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &nu);
    num_attr(mat, "density", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &rho);
    num_attr(mat, "thickness", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &h);
    num_attr(mat, "mass_damping", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &alpha);
    num_attr(mat, "stiffness_damping", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &beta);
    H5Gclose(mat);
    hid_t modes = H5Gcreate2(f, "modes", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    float lambda[2], freq[2], shapes[24];
    for (int i = 0; i < 2; ++i) {
      const double hz = 300.0 * (i + 1);
      lambda[i] = float(std::pow(kTwoPi * hz, 2));
      freq[i] = float(hz);
    }
    for (int k = 0; k < 24; ++k) shapes[k] = float(0.01 * k);
    dataset(modes, "eigenvalues", H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, {2}, lambda);
    dataset(modes, "frequencies", H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, {2}, freq);
    dataset(modes, "shapes", H5T_IEEE_F32LE, H5T_NATIVE_FLOAT, {2, 4, 3}, shapes);
    H5Gclose(modes);
    H5Fclose(f);
  }
  const ModalModel m = read_modal_model(p);
  EXPECT_EQ(m.num_modes(), 2);
  EXPECT_EQ(m.mesh.triangles, tetrahedron_surface().triangles);
  EXPECT_EQ(m.mesh.vertices(1, 0), double(0.1f));
  EXPECT_EQ(m.material.name, "aluminium");
  EXPECT_EQ(m.material.thickness, 2e-3);
  EXPECT_TRUE(m.material.source.empty());
  EXPECT_TRUE(m.bending_model.empty());
  EXPECT_TRUE(m.closed);
  EXPECT_NEAR(m.frequency_hz(1), 600.0, 600.0 * 1e-6);
  EXPECT_EQ(m.shapes[1](3, 2), double(float(0.01 * 23)));
  ASSERT_EQ(m.residuals.size(), 2);
  EXPECT_TRUE(std::isnan(m.residuals(0)));
  EXPECT_NE(describe_artifact(p).find("OtherFEM 3.2"), std::string::npos);
  EXPECT_NE(describe_artifact(p).find("unknown"), std::string::npos);  // residuals

  // Read and written again by shellsound, the unknown residuals stay unknown.
  write_modal_model(m, path("again.modes.h5"));
  const h5::File again = h5::File::open_read(path("again.modes.h5"));
  EXPECT_FALSE(again.exists("/modes/residuals"));
}

// Written with h5py as in docs/file-formats.md#modesh5-a-modal-model, but with numpy defaults
// (int32 triangles, float32 data, a Python bool for `closed`, which h5py stores as an enum).
// Skipped where no Python has h5py.
TEST_F(ModalModelFile, FileFromH5pyReads) {
  std::string python;
  for (const char* candidate : {"/usr/bin/python3", "python3"})
    if (std::system((std::string(candidate) + " -c 'import h5py' >/dev/null 2>&1").c_str()) == 0) {
      python = candidate;
      break;
    }
  if (python.empty()) GTEST_SKIP() << "no python3 with h5py";
  const std::string script = path("write.py"), p = path("h5py.modes.h5");
  std::ofstream(script) << R"(import sys, h5py, numpy as np
lam = (2 * np.pi * np.array([120.0, 340.0, 910.0])) ** 2
with h5py.File(sys.argv[1], "w") as f:
    f.attrs["schema"] = "shellsound.modes"
    f.attrs["schema_version"] = 1
    f.attrs["created_by"] = "my h5py script"
    f.attrs["kind"] = "shell"
    f.attrs["closed"] = True
    f.attrs["rigid_modes_removed"] = 6
    f["mesh/vertices"] = np.array([[0, 0, 0], [.1, 0, 0], [0, .1, 0], [0, 0, .1]], dtype=np.float32)
    f["mesh/triangles"] = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]], dtype=np.int32)
    m = f.create_group("material")
    m.attrs.update(name="steel", youngs_modulus=2e11, poisson_ratio=0.3, density=7850.0,
                   thickness=np.float32(1e-3), mass_damping=5.0, stiffness_damping=3e-8)
    f["modes/eigenvalues"] = lam.astype(np.float32)
    f["modes/frequencies"] = (np.sqrt(lam) / (2 * np.pi)).astype(np.float32)
    f["modes/shapes"] = (np.arange(36) * 0.01).reshape(3, 4, 3).astype(np.float32)
    f["modes/residuals"] = np.full(3, 1e-11)
)";
  ASSERT_EQ(std::system((python + " " + script + " " + p).c_str()), 0);
  const ModalModel m = read_modal_model(p);
  EXPECT_EQ(m.num_modes(), 3);
  EXPECT_TRUE(m.closed);
  EXPECT_EQ(m.rigid_modes_removed, 6);
  EXPECT_EQ(m.mesh.triangles, tetrahedron_surface().triangles);
  EXPECT_EQ(m.material.thickness, double(1e-3f));
  EXPECT_NEAR(m.frequency_hz(2), 910.0, 910.0 * 1e-6);
  EXPECT_EQ(m.shapes[2](3, 2), double(float(0.01 * 35)));
  EXPECT_EQ(m.residuals(1), 1e-11);
  EXPECT_NE(describe_artifact(p).find("my h5py script"), std::string::npos);
}

TEST_F(ModalModelFile, UnwritableOutputLeavesNoFile) {
  const std::string nowhere = (dir_ / "no" / "such" / "dir" / "out.modes.h5").string();
  expect_input_error([&] { write_modal_model(small_shell(), nowhere); }, {"does not exist"});
  EXPECT_FALSE(fs::exists(nowhere));
  if (::geteuid() != 0) {  // root writes into read-only directories anyway
    fs::create_directories(dir_ / "ro");
    fs::permissions(dir_ / "ro", fs::perms::owner_read | fs::perms::owner_exec);
    expect_input_error([&] { write_modal_model(small_shell(), (dir_ / "ro" / "out.modes.h5").string()); },
                       {"not writable"});
    EXPECT_TRUE(fs::is_empty(dir_ / "ro"));
  }
}

TEST_F(ModalModelFile, FailedWriteLeavesTheOldFileUnchanged) {
  const std::string p = path("obj.modes.h5");
  write_modal_model(small_shell(), p);
  const std::string before = slurp(p);
  ModalModel broken = small_shell();
  broken.shapes[1](2, 1) = std::nan("");  // found after the mesh is in the temporary file
  EXPECT_THROW(write_modal_model(broken, p), NumericalError);
  EXPECT_EQ(slurp(p), before);
  size_t files = 0;
  for (const auto& e : fs::directory_iterator(dir_))
    if (e.is_regular_file()) ++files;
  EXPECT_EQ(files, 1u) << "a temporary file was left behind";
  expect_same(small_shell(), read_modal_model(p));
}

TEST_F(ModalModelFile, VtuFilesHoldTheMeshAndTheModes) {
  const ModalModel m = small_shell();
  const std::string dir = (dir_ / "vtu" / "nested").string();
  write_modes_vtu(m, dir, {0, 2});
  ASSERT_TRUE(fs::exists(dir + "/mode_00000.vtu"));
  ASSERT_TRUE(fs::exists(dir + "/mode_00002.vtu"));
  EXPECT_FALSE(fs::exists(dir + "/mode_00001.vtu"));
  const std::string vtu = slurp(dir + "/mode_00002.vtu");
  EXPECT_NE(vtu.find("NumberOfPoints=\"4\""), std::string::npos);
  EXPECT_NE(vtu.find("NumberOfCells=\"4\""), std::string::npos);
  EXPECT_NE(vtu.find("Name=\"displacement\" NumberOfComponents=\"3\""), std::string::npos);
  EXPECT_NE(vtu.find("Name=\"magnitude\""), std::string::npos);
  EXPECT_NE(vtu.find("Name=\"frequency\""), std::string::npos);
  EXPECT_NE(vtu.find(">612.25<"), std::string::npos);
  // The types array holds one VTK_TRIANGLE (5) per triangle.
  const size_t types = vtu.find("Name=\"types\"");
  ASSERT_NE(types, std::string::npos);
  const std::string type_block = vtu.substr(types, vtu.find("</DataArray>", types) - types);
  EXPECT_EQ(count(type_block, "\n5"), 4u);
  EXPECT_EQ(count(vtu, "</VTKFile>"), 1u);
  const std::string pvd = slurp(dir + "/modes.pvd");
  EXPECT_EQ(count(pvd, "<DataSet "), 2u);
  EXPECT_NE(pvd.find("file=\"mode_00002.vtu\""), std::string::npos);

  write_modes_vtu(m, (dir_ / "all").string(), {});
  EXPECT_TRUE(fs::exists(dir_ / "all" / "mode_00001.vtu"));
  expect_input_error([&] { write_modes_vtu(m, dir, {3}); }, {"mode 3", "3 modes"});
}
