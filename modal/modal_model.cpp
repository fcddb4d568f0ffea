#include "modal/modal_model.h"

#include <spdlog/spdlog.h>

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "common/atomic_file.h"
#include "common/error.h"
#include "common/h5.h"

namespace shellsound {

namespace {

constexpr const char* kSchema = "shellsound.modes";
constexpr long long kSchemaVersion = 1;
constexpr double kTwoPi = 6.283185307179586476925286766559;

// omega_i = sqrt(lambda_i); a slightly negative lambda (a rigid mode left in) has frequency 0.
double frequency_from_eigenvalue(double lambda) { return std::sqrt(std::max(lambda, 0.0)) / kTwoPi; }

}  // namespace

double ModalModel::frequency_hz(int i) const { return frequency_from_eigenvalue(eigenvalues(i)); }

// ---------------------------------------------------------------------------------------------
// Writing
// ---------------------------------------------------------------------------------------------

namespace {

// A model that does not hang together is a bug in the code that built it, not a user error.
void check_writable_model(const ModalModel& m) {
  auto bug = [](const std::string& what) { throw std::logic_error("write_modal_model: " + what); };
  const int n = m.mesh.num_vertices(), r = m.num_modes();
  if (m.kind != "shell" && m.kind != "solid") bug("kind is '" + m.kind + "', not shell or solid");
  if (int(m.shapes.size()) != r) bug("shapes.size() != eigenvalues.size()");
  for (int i = 0; i < r; ++i)
    if (m.shapes[i].rows() != n) bug("mode " + std::to_string(i) + " has the wrong number of vertices");
  if (m.residuals.size() != 0 && m.residuals.size() != r) bug("residuals.size() != eigenvalues.size()");
  if (m.edge_angles.size() != 0 && m.edge_angles.rows() != r) bug("edge_angles.rows() != eigenvalues.size()");
  if (m.kind == "solid" && m.tetrahedra.rows() == 0) bug("a solid model without tetrahedra");
}

// Shapes are checked while they are flattened, i.e. after the mesh is already in the temporary
// file; the failure then exercises write_atomically's clean-up like any mid-write failure would.
std::vector<double> flatten_shapes(const ModalModel& m) {
  const size_t n = size_t(m.mesh.num_vertices());
  std::vector<double> flat(m.shapes.size() * n * 3);
  for (size_t i = 0; i < m.shapes.size(); ++i) {
    if (!m.shapes[i].allFinite())
      throw NumericalError("write_modal_model: mode " + std::to_string(i) +
                           " has non-finite displacements; refusing to write it");
    std::copy(m.shapes[i].data(), m.shapes[i].data() + n * 3, flat.begin() + i * n * 3);
  }
  return flat;
}

std::vector<double> to_std(const Eigen::VectorXd& v) { return std::vector<double>(v.data(), v.data() + v.size()); }

}  // namespace

void write_modal_model(const ModalModel& m, const std::string& path) {
  check_writable_model(m);
  const bool shell = m.kind == "shell";
  write_atomically(path, [&](const std::string& tmp) {
    h5::File f = h5::File::create(tmp);
    f.set_attr("/", "schema", std::string(kSchema));
    f.set_attr("/", "schema_version", kSchemaVersion);
    f.set_attr("/", "created_by", std::string("shellsound " SHELLSOUND_VERSION));
    f.set_attr("/", "kind", m.kind);
    f.set_attr("/", "closed", (long long)(m.closed ? 1 : 0));
    f.set_attr("/", "rigid_modes_removed", (long long)m.rigid_modes_removed);
    if (!shell) f.set_attr("/", "fe_degree", (long long)m.fe_degree);
    if (shell && !m.bending_model.empty()) f.set_attr("/", "bending_model", m.bending_model);
    if (shell && !m.mass_model.empty()) f.set_attr("/", "mass_model", m.mass_model);
    if (shell && !m.membrane_model.empty()) f.set_attr("/", "membrane_model", m.membrane_model);

    f.write("/mesh/vertices", h5::RowMatrixXd(m.mesh.vertices));
    f.write("/mesh/triangles", h5::RowMatrixXl(m.mesh.triangles.cast<long long>()));
    if (!shell) f.write("/mesh/tetrahedra", h5::RowMatrixXl(m.tetrahedra));

    f.create_group("/material");
    const Material& mat = m.material;
    f.set_attr("/material", "name", mat.name);
    f.set_attr("/material", "youngs_modulus", mat.youngs_modulus);
    f.set_attr("/material", "poisson_ratio", mat.poisson_ratio);
    f.set_attr("/material", "density", mat.density);
    if (shell) f.set_attr("/material", "thickness", mat.thickness);
    f.set_attr("/material", "mass_damping", mat.mass_damping);
    f.set_attr("/material", "stiffness_damping", mat.stiffness_damping);
    f.set_attr("/material", "source", mat.source);

    const int r = m.num_modes();
    std::vector<double> frequencies(static_cast<size_t>(r));
    for (int i = 0; i < r; ++i) frequencies[size_t(i)] = m.frequency_hz(i);
    f.write("/modes/eigenvalues", to_std(m.eigenvalues));
    f.write("/modes/frequencies", frequencies);
    f.write3("/modes/shapes", flatten_shapes(m), hsize_t(r), hsize_t(m.mesh.num_vertices()), 3);
    // Residuals that were never computed (NaN, e.g. read from a file without them) are left out
    // rather than written as NaN, so the file keeps saying "unknown" the way the schema does.
    if (m.residuals.size() == r && !m.residuals.array().isNaN().all())
      f.write("/modes/residuals", to_std(m.residuals));
    if (m.edge_angles.size() != 0) f.write("/modes/edge_angles", h5::RowMatrixXd(m.edge_angles));
    f.flush();
  });
}

// ---------------------------------------------------------------------------------------------
// Reading and checking against the schema
// ---------------------------------------------------------------------------------------------

namespace {

const char* const kSchemaFix =
    "write the file as the `*.modes.h5` schema describes (docs/file-formats.md#modesh5-a-modal-model, with an h5py example), "
    "or re-create it with `shellsound modes`";

// Reads one file and names it, and the field, in every error.
class ModesReader {
 public:
  explicit ModesReader(const std::string& path) : path_(path), f_(h5::File::open_read(path)) {}

  [[noreturn]] void error(const std::string& field, const std::string& problem,
                          const std::string& fix = kSchemaFix) const {
    throw InputError(path_ + ": " + field + ": " + problem, fix);
  }

  const h5::File& file() const { return f_; }

  bool has_attr(const std::string& obj, const std::string& name) const { return f_.has_attr(obj, name); }
  void require_attr(const std::string& obj, const std::string& name) const {
    if (!f_.has_attr(obj, name))
      error(field(obj, name), "missing attribute", std::string("add the attribute; ") + kSchemaFix);
  }
  std::string attr_string(const std::string& obj, const std::string& name) const {
    require_attr(obj, name);
    require_class(obj, name, H5T_STRING, "a string");
    return f_.attr_string(obj, name);
  }
  long long attr_int(const std::string& obj, const std::string& name) const {
    require_attr(obj, name);
    return f_.attr_int(obj, name);  // checks integer class (or integral float, or h5py bool)
  }
  double attr_double(const std::string& obj, const std::string& name) const {
    require_attr(obj, name);
    const double v = f_.attr_double(obj, name);
    if (!std::isfinite(v)) error(field(obj, name), "is not finite (" + std::to_string(v) + ")");
    return v;
  }

  // The dataset's dimensions, after checking it exists and holds numbers of `cls`.
  std::vector<hsize_t> dataset_shape(const std::string& name, H5T_class_t cls) const {
    if (!f_.exists(name))
      error(name, "missing dataset", std::string("add the dataset; ") + kSchemaFix);
    h5::Handle ds(H5Dopen2(f_.id(), name.c_str(), H5P_DEFAULT));
    if (!ds.valid()) error(name, "is not a dataset");
    h5::Handle type(H5Dget_type(ds.id()));
    const H5T_class_t have = H5Tget_class(type.id());
    // Integers may stand in for floats (exact conversion); the reverse would truncate.
    const bool ok = have == cls || (cls == H5T_FLOAT && have == H5T_INTEGER);
    if (!ok) error(name, std::string("should hold ") + (cls == H5T_FLOAT ? "floating-point" : "integer") + " numbers");
    return f_.shape(name);
  }

  void require_shape(const std::string& name, const std::vector<hsize_t>& have,
                     const std::vector<long long>& want, const std::string& meaning) const {
    bool ok = have.size() == want.size();
    for (size_t k = 0; ok && k < want.size(); ++k) ok = want[k] < 0 || (long long)have[k] == want[k];
    if (!ok) error(name, "has shape " + dims(have) + ", expected " + dims(want) + " (" + meaning + ")");
  }

  // Whether a dataset stores floats in less than double precision: consistency checks between
  // stored quantities then allow for single-precision rounding.
  bool stored_below_double(const std::string& name) const {
    h5::Handle ds(H5Dopen2(f_.id(), name.c_str(), H5P_DEFAULT));
    h5::Handle type(ds.valid() ? H5Dget_type(ds.id()) : -1);
    return type.valid() && H5Tget_class(type.id()) == H5T_FLOAT && H5Tget_size(type.id()) < sizeof(double);
  }

  static std::string field(const std::string& obj, const std::string& name) {
    return "attribute '" + name + "' on " + obj;
  }

 private:
  void require_class(const std::string& obj, const std::string& name, H5T_class_t cls,
                     const std::string& what) const {
    hid_t o = H5Oopen(f_.id(), obj.c_str(), H5P_DEFAULT);
    h5::Handle ho(o);
    h5::Handle a(H5Aopen(o, name.c_str(), H5P_DEFAULT));
    h5::Handle t(a.valid() ? H5Aget_type(a.id()) : -1);
    if (!t.valid() || H5Tget_class(t.id()) != cls) error(field(obj, name), "should be " + what);
  }
  template <typename T>
  static std::string dims(const std::vector<T>& d) {
    std::ostringstream s;
    s << '[';
    for (size_t k = 0; k < d.size(); ++k) {
      if (k) s << ", ";
      if (static_cast<long long>(d[k]) < 0) s << '*'; else s << d[k];
    }
    s << ']';
    return s.str();
  }

  std::string path_;
  h5::File f_;
};

// Names the offending entry by its dataset index: "mode 1, vertex 2, component y".
void require_finite(const ModesReader& in, const std::string& name, const std::vector<double>& v,
                    const std::vector<size_t>& dims, const std::vector<std::string>& words) {
  for (size_t k = 0; k < v.size(); ++k) {
    if (std::isfinite(v[k])) continue;
    std::string where;
    size_t rest = k, stride = 1;
    for (size_t d = 1; d < dims.size(); ++d) stride *= dims[d];
    for (size_t d = 0; d < dims.size(); ++d) {
      const size_t idx = rest / stride;
      rest %= stride;
      if (d + 1 < dims.size()) stride /= dims[d + 1];
      where += (d ? ", " : "") + words[d] + " " + (words[d] == "component" ? std::string(1, "xyz"[idx % 3]) : std::to_string(idx));
    }
    in.error(name, "non-finite value " + std::to_string(v[k]) + " at " + where,
             "recompute the modes; a NaN or Inf means the solve that produced them failed");
  }
}

void require_indices(const ModesReader& in, const std::string& name, const std::vector<long long>& v,
                     size_t row_length, long long n) {
  for (size_t k = 0; k < v.size(); ++k)
    if (v[k] < 0 || v[k] >= n)
      in.error(name, "index " + std::to_string(v[k]) + " in row " + std::to_string(k / row_length) +
                         " is out of range 0.." + std::to_string(n - 1) + " (the number of vertices)",
               "indices are 0-based into /mesh/vertices; subtract 1 if the exporter wrote 1-based ones");
}

}  // namespace

ModalModel modes_subset(const ModalModel& model, const std::vector<int>& modes) {
  ModalModel sub = model;
  sub.shapes.clear();
  sub.eigenvalues.resize(int(modes.size()));
  sub.residuals.resize(int(modes.size()));
  Eigen::MatrixXd angles(model.edge_angles.rows() ? int(modes.size()) : 0, model.edge_angles.cols());
  for (size_t k = 0; k < modes.size(); ++k) {
    const int i = modes[k];
    sub.shapes.push_back(model.shapes[size_t(i)]);
    sub.eigenvalues[int(k)] = model.eigenvalues[i];
    sub.residuals[int(k)] = model.residuals[i];
    if (angles.rows()) angles.row(int(k)) = model.edge_angles.row(i);
  }
  sub.edge_angles = angles;
  return sub;
}

ModalModel read_modal_model(const std::string& path) {
  ModesReader in(path);  // throws for a missing, non-HDF5, corrupt or truncated file
  ModalModel m;

  // ---- identity: schema and version ----
  if (!in.has_attr("/", "schema"))
    in.error("attribute 'schema' on /", "missing, so this is not a shellsound artifact",
             "pass a *.modes.h5 file; a file from another program needs the root attribute "
             "schema = \"shellsound.modes\" (and schema_version, created_by)");
  const std::string schema = in.attr_string("/", "schema");
  if (schema != kSchema)
    in.error("attribute 'schema' on /", "is '" + schema + "', expected '" + kSchema + "'",
             "this is not a modal model; pass the *.modes.h5 file (e.g. the one `shellsound modes` "
             "wrote), not " + schema + " data");
  const long long version = in.attr_int("/", "schema_version");
  if (version != kSchemaVersion)
    in.error("attribute 'schema_version' on /",
             "version " + std::to_string(version) + " is not supported (this shellsound reads " +
                 std::to_string(kSchemaVersion) + ")",
             "re-create the file with this shellsound, or use the shellsound version that wrote it");
  if (!in.has_attr("/", "created_by"))
    spdlog::warn("{}: no 'created_by' attribute; its provenance is unknown", path);

  // ---- model attributes ----
  m.kind = in.attr_string("/", "kind");
  if (m.kind != "shell" && m.kind != "solid")
    in.error("attribute 'kind' on /", "is '" + m.kind + "', expected 'shell' or 'solid'");
  const bool shell = m.kind == "shell";
  const long long closed = in.attr_int("/", "closed");
  if (closed != 0 && closed != 1) in.error("attribute 'closed' on /", "is " + std::to_string(closed) + ", expected 0 or 1");
  m.closed = closed == 1;
  const long long rigid = in.attr_int("/", "rigid_modes_removed");
  if (rigid < 0 || rigid % 6 != 0)
    in.error("attribute 'rigid_modes_removed' on /",
             "is " + std::to_string(rigid) + ", expected 0 or 6 per free piece of the body");
  m.rigid_modes_removed = int(rigid);
  if (!shell && in.has_attr("/", "fe_degree")) {
    const long long degree = in.attr_int("/", "fe_degree");
    if (degree < 1 || degree > 10) in.error("attribute 'fe_degree' on /", "is " + std::to_string(degree) + ", expected 1..10");
    m.fe_degree = int(degree);
  }
  if (shell && in.has_attr("/", "bending_model")) m.bending_model = in.attr_string("/", "bending_model");
  if (shell && in.has_attr("/", "mass_model")) m.mass_model = in.attr_string("/", "mass_model");
  if (shell && in.has_attr("/", "membrane_model")) {
    m.membrane_model = in.attr_string("/", "membrane_model");
    if (m.membrane_model != "cst" && m.membrane_model != "smoothed" && m.membrane_model != "curved")
      in.error("attribute 'membrane_model' on /",
               "is '" + m.membrane_model + "', expected 'cst', 'curved' or 'smoothed'");
  }

  // ---- mesh ----
  const auto vshape = in.dataset_shape("/mesh/vertices", H5T_FLOAT);
  in.require_shape("/mesh/vertices", vshape, {-1, 3}, "N vertices by x, y, z");
  const long long n = (long long)vshape[0];
  if (n < 3) in.error("/mesh/vertices", "has " + std::to_string(n) + " vertices; a mesh needs at least 3");
  const std::vector<double> vertices = in.file().read_doubles("/mesh/vertices");
  require_finite(in, "/mesh/vertices", vertices, {size_t(n), 3}, {"vertex", "component"});
  m.mesh.vertices = Eigen::Map<const RowMatrixX3d>(vertices.data(), Eigen::Index(n), 3);

  const auto tshape = in.dataset_shape("/mesh/triangles", H5T_INTEGER);
  in.require_shape("/mesh/triangles", tshape, {-1, 3}, "T triangles by 3 vertex indices");
  if (tshape[0] == 0) in.error("/mesh/triangles", "is empty; the surface needs at least one triangle");
  const std::vector<long long> triangles = in.file().read_ints("/mesh/triangles");
  require_indices(in, "/mesh/triangles", triangles, 3, n);
  m.mesh.triangles = Eigen::Map<const Eigen::Matrix<long long, Eigen::Dynamic, 3, Eigen::RowMajor>>(
                         triangles.data(), Eigen::Index(tshape[0]), 3)
                         .cast<int>();

  if (!shell) {
    const auto eshape = in.dataset_shape("/mesh/tetrahedra", H5T_INTEGER);
    in.require_shape("/mesh/tetrahedra", eshape, {-1, 4}, "E tetrahedra by 4 vertex indices");
    if (eshape[0] == 0) in.error("/mesh/tetrahedra", "is empty; a solid needs its tetrahedra");
    const std::vector<long long> tets = in.file().read_ints("/mesh/tetrahedra");
    require_indices(in, "/mesh/tetrahedra", tets, 4, n);
    m.tetrahedra = Eigen::Map<const Eigen::Matrix<long long, Eigen::Dynamic, 4, Eigen::RowMajor>>(
        tets.data(), Eigen::Index(eshape[0]), 4);
  }

  // ---- material ----
  if (!in.file().exists("/material"))
    in.error("/material", "missing group", std::string("add a /material group with its attributes; ") + kSchemaFix);
  Material& mat = m.material;
  mat.name = in.attr_string("/material", "name");
  mat.youngs_modulus = in.attr_double("/material", "youngs_modulus");
  mat.poisson_ratio = in.attr_double("/material", "poisson_ratio");
  mat.density = in.attr_double("/material", "density");
  if (shell) mat.thickness = in.attr_double("/material", "thickness");
  mat.mass_damping = in.attr_double("/material", "mass_damping");
  mat.stiffness_damping = in.attr_double("/material", "stiffness_damping");
  mat.source = in.has_attr("/material", "source") ? in.attr_string("/material", "source") : "";
  try {
    validate_material(mat, shell);
  } catch (const InputError& e) {
    throw InputError(path + ": /material: " + e.problem(), e.fix() + " (here: correct the attributes of /material)");
  }

  // ---- modes ----
  const auto lshape = in.dataset_shape("/modes/eigenvalues", H5T_FLOAT);
  in.require_shape("/modes/eigenvalues", lshape, {-1}, "one eigenvalue per mode");
  const long long r = (long long)lshape[0];
  if (r == 0) in.error("/modes/eigenvalues", "is empty: the file holds no modes", "recompute with --modes N (N >= 1)");
  const std::vector<double> lambda = in.file().read_doubles("/modes/eigenvalues");
  require_finite(in, "/modes/eigenvalues", lambda, {size_t(r)}, {"mode"});
  m.eigenvalues = Eigen::Map<const Eigen::VectorXd>(lambda.data(), Eigen::Index(r));

  const auto fshape = in.dataset_shape("/modes/frequencies", H5T_FLOAT);
  in.require_shape("/modes/frequencies", fshape, {r}, "one frequency per eigenvalue");
  const std::vector<double> freq = in.file().read_doubles("/modes/frequencies");
  require_finite(in, "/modes/frequencies", freq, {size_t(r)}, {"mode"});

  const auto sshape = in.dataset_shape("/modes/shapes", H5T_FLOAT);
  in.require_shape("/modes/shapes", sshape, {r, n, 3},
                   "modes by vertices by x, y, z: r = " + std::to_string(r) + " eigenvalues, N = " +
                       std::to_string(n) + " rows of /mesh/vertices");
  const std::vector<double> shapes = in.file().read_doubles("/modes/shapes");
  require_finite(in, "/modes/shapes", shapes, {size_t(r), size_t(n), 3}, {"mode", "vertex", "component"});
  m.shapes.resize(size_t(r));
  for (long long i = 0; i < r; ++i)
    m.shapes[size_t(i)] = Eigen::Map<const RowMatrixX3d>(shapes.data() + i * n * 3, Eigen::Index(n), 3);

  if (in.file().exists("/modes/residuals")) {
    const auto rshape = in.dataset_shape("/modes/residuals", H5T_FLOAT);
    in.require_shape("/modes/residuals", rshape, {r}, "one residual per mode");
    const std::vector<double> res = in.file().read_doubles("/modes/residuals");
    // NaN stands for "not computed"; anything else must be a backward error, >= 0.
    for (long long i = 0; i < r; ++i)
      if (std::isinf(res[size_t(i)]) || res[size_t(i)] < 0)
        in.error("/modes/residuals", "mode " + std::to_string(i) + " has residual " +
                                         std::to_string(res[size_t(i)]) + "; expected a finite value >= 0");
    m.residuals = Eigen::Map<const Eigen::VectorXd>(res.data(), Eigen::Index(r));
  } else {
    spdlog::warn("{}: no /modes/residuals; the modes' accuracy is unknown (residuals set to NaN)", path);
    m.residuals = Eigen::VectorXd::Constant(Eigen::Index(r), std::numeric_limits<double>::quiet_NaN());
  }

  if (in.file().exists("/modes/edge_angles")) {
    const auto ashape = in.dataset_shape("/modes/edge_angles", H5T_FLOAT);
    in.require_shape("/modes/edge_angles", ashape, {r, -1}, "modes by mesh edges");
    const std::vector<double> angles = in.file().read_doubles("/modes/edge_angles");
    require_finite(in, "/modes/edge_angles", angles, {size_t(r), size_t(ashape[1])}, {"mode", "edge"});
    m.edge_angles = Eigen::Map<const h5::RowMatrixXd>(angles.data(), Eigen::Index(r), Eigen::Index(ashape[1]));
  }

  // f_i = sqrt(lambda_i) / (2 pi). Data stored in single precision carries a relative rounding
  // of about 6e-8 in each of lambda and f, so the tolerance widens from 1e-9 to 1e-6 then; the
  // absolute 1e-12 Hz lets rigid modes (lambda ~ 0, f ~ 0) through.
  const bool single = in.stored_below_double("/modes/eigenvalues") || in.stored_below_double("/modes/frequencies");
  const double rel = single ? 1e-6 : 1e-9;
  for (long long i = 0; i < r; ++i) {
    const double expected = m.frequency_hz(int(i)), stored = freq[size_t(i)];
    if (std::fabs(stored - expected) > rel * std::max(std::fabs(expected), std::fabs(stored)) + 1e-12)
      in.error("/modes/frequencies",
               "mode " + std::to_string(i) + " has " + std::to_string(stored) + " Hz, but its eigenvalue " +
                   std::to_string(m.eigenvalues(Eigen::Index(i))) + " gives sqrt(lambda)/(2 pi) = " +
                   std::to_string(expected) + " Hz",
               "store frequencies in Hz (not rad/s) computed from the same eigenvalues, "
               "lambda = omega^2 = (2 pi f)^2");
  }
  return m;
}

}  // namespace shellsound
