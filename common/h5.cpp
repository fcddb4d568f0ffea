#include "common/h5.h"

#include <cmath>
#include <cstring>
#include <filesystem>
#include <utility>

#include "common/error.h"

namespace shellsound::h5 {

Handle& Handle::operator=(Handle&& o) noexcept {
  // Move o into a temporary and swap: the temporary closes our old id. (Calling ~Handle() on
  // *this and then assigning would use an object whose lifetime has ended.)
  if (this != &o) {
    Handle old(std::move(o));
    std::swap(id_, old.id_);
  }
  return *this;
}

Handle::~Handle() {
  if (id_ < 0) return;
  switch (H5Iget_type(id_)) {
    case H5I_FILE: H5Fclose(id_); break;
    case H5I_GROUP: H5Gclose(id_); break;
    case H5I_DATASET: H5Dclose(id_); break;
    case H5I_DATASPACE: H5Sclose(id_); break;
    case H5I_DATATYPE: H5Tclose(id_); break;
    case H5I_ATTR: H5Aclose(id_); break;
    default: H5Oclose(id_); break;
  }
  id_ = -1;
}

void silence_hdf5_errors() { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }

File File::create(const std::string& path) {
  silence_hdf5_errors();
  hid_t id = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (id < 0)
    throw InputError("cannot create HDF5 file " + path, "check that the directory exists and is writable");
  return File(Handle(id), path);
}

File File::open_read(const std::string& path) {
  silence_hdf5_errors();
  if (!std::filesystem::exists(path))
    throw InputError(path + ": no such file", "check the path");
  if (H5Fis_hdf5(path.c_str()) <= 0)
    throw InputError(path + ": not an HDF5 file (or its header is corrupt)",
                     "pass a file written by shellsound, or re-create it");
  hid_t id = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (id < 0)
    throw InputError(path + ": HDF5 cannot open it (corrupt or truncated)", "re-create the file");
  return File(Handle(id), path);
}

void File::fail(const std::string& what) const {
  throw InputError(path_ + ": " + what, "the file is corrupt or does not follow the schema; re-create it");
}

bool File::exists(const std::string& object_path) const {
  // Check each component, as H5Lexists requires the parents to exist.
  std::string partial;
  size_t pos = 1;
  while (pos <= object_path.size()) {
    size_t next = object_path.find('/', pos);
    if (next == std::string::npos) next = object_path.size();
    partial = object_path.substr(0, next);
    if (H5Lexists(id(), partial.c_str(), H5P_DEFAULT) <= 0) return false;
    pos = next + 1;
  }
  return true;
}

void File::create_group(const std::string& group_path) {
  if (exists(group_path)) return;
  Handle lcpl(H5Pcreate(H5P_LINK_CREATE));
  H5Pset_create_intermediate_group(lcpl.id(), 1);
  Handle g(H5Gcreate2(id(), group_path.c_str(), lcpl.id(), H5P_DEFAULT, H5P_DEFAULT));
  if (!g.valid()) fail("cannot create group " + group_path);
}

namespace {
void write_raw(File& f, const std::string& dataset, hid_t type, const void* data,
               const std::vector<hsize_t>& dims) {
  Handle lcpl(H5Pcreate(H5P_LINK_CREATE));
  H5Pset_create_intermediate_group(lcpl.id(), 1);
  Handle space(H5Screate_simple(int(dims.size()), dims.data(), nullptr));
  Handle ds(H5Dcreate2(f.id(), dataset.c_str(), type, space.id(), lcpl.id(), H5P_DEFAULT, H5P_DEFAULT));
  if (!ds.valid() || H5Dwrite(ds.id(), type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0)
    throw NumericalError(f.path() + ": writing dataset " + dataset + " failed");
}
}  // namespace

void File::write(const std::string& dataset, const Eigen::Ref<const RowMatrixXd>& m) {
  RowMatrixXd copy = m;
  write_raw(*this, dataset, H5T_NATIVE_DOUBLE, copy.data(), {hsize_t(m.rows()), hsize_t(m.cols())});
}
void File::write(const std::string& dataset, const Eigen::Ref<const RowMatrixXl>& m) {
  RowMatrixXl copy = m;
  write_raw(*this, dataset, H5T_NATIVE_LLONG, copy.data(), {hsize_t(m.rows()), hsize_t(m.cols())});
}
void File::write(const std::string& dataset, const std::vector<double>& v) {
  write_raw(*this, dataset, H5T_NATIVE_DOUBLE, v.data(), {hsize_t(v.size())});
}
void File::write3(const std::string& dataset, const std::vector<double>& data, hsize_t d0, hsize_t d1,
                  hsize_t d2) {
  if (data.size() != d0 * d1 * d2) throw NumericalError("write3: size mismatch for " + dataset);
  write_raw(*this, dataset, H5T_NATIVE_DOUBLE, data.data(), {d0, d1, d2});
}

void File::write3_compact(const std::string& dataset, const std::vector<double>& data, hsize_t d0, hsize_t d1,
                          hsize_t d2) {
  if (data.size() != d0 * d1 * d2) throw NumericalError("write3_compact: size mismatch for " + dataset);
  const std::vector<float> values(data.begin(), data.end());
  const std::vector<hsize_t> dims{d0, d1, d2}, chunk{1, d1, d2};
  Handle lcpl(H5Pcreate(H5P_LINK_CREATE));
  H5Pset_create_intermediate_group(lcpl.id(), 1);
  Handle dcpl(H5Pcreate(H5P_DATASET_CREATE));
  if (d0 > 0 && d1 > 0 && d2 > 0) {
    H5Pset_chunk(dcpl.id(), 3, chunk.data());
    H5Pset_shuffle(dcpl.id());
    H5Pset_deflate(dcpl.id(), 6);
  }
  Handle space(H5Screate_simple(3, dims.data(), nullptr));
  Handle ds(H5Dcreate2(id(), dataset.c_str(), H5T_IEEE_F32LE, space.id(), lcpl.id(), dcpl.id(), H5P_DEFAULT));
  if (!ds.valid() || H5Dwrite(ds.id(), H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) < 0)
    throw NumericalError(path() + ": writing dataset " + dataset + " failed");
}

std::vector<hsize_t> File::shape(const std::string& dataset) const {
  if (!exists(dataset)) fail("missing dataset " + dataset);
  Handle ds(H5Dopen2(id(), dataset.c_str(), H5P_DEFAULT));
  if (!ds.valid()) fail(dataset + " is not a dataset");
  Handle space(H5Dget_space(ds.id()));
  int rank = H5Sget_simple_extent_ndims(space.id());
  if (rank < 0) fail("cannot read the shape of " + dataset);
  std::vector<hsize_t> dims(rank);
  H5Sget_simple_extent_dims(space.id(), dims.data(), nullptr);
  return dims;
}

namespace {
template <typename T>
std::vector<T> read_raw(const File& f, const std::string& dataset, hid_t type, std::vector<hsize_t>* shape_out) {
  std::vector<hsize_t> dims = f.shape(dataset);
  size_t n = 1;
  for (hsize_t d : dims) n *= d;
  std::vector<T> out(n);
  Handle ds(H5Dopen2(f.id(), dataset.c_str(), H5P_DEFAULT));
  if (n > 0 && H5Dread(ds.id(), type, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0)
    throw InputError(f.path() + ": reading " + dataset + " failed (corrupt data or wrong type)",
                     "re-create the file");
  if (shape_out) *shape_out = dims;
  return out;
}
}  // namespace

std::vector<double> File::read_doubles(const std::string& dataset, std::vector<hsize_t>* shape) const {
  return read_raw<double>(*this, dataset, H5T_NATIVE_DOUBLE, shape);
}
std::vector<long long> File::read_ints(const std::string& dataset, std::vector<hsize_t>* shape) const {
  return read_raw<long long>(*this, dataset, H5T_NATIVE_LLONG, shape);
}

RowMatrixXd File::read_matrix(const std::string& dataset) const {
  std::vector<hsize_t> dims;
  std::vector<double> v = read_doubles(dataset, &dims);
  if (dims.size() != 2) fail(dataset + " should be 2-D, has rank " + std::to_string(dims.size()));
  return Eigen::Map<RowMatrixXd>(v.data(), Eigen::Index(dims[0]), Eigen::Index(dims[1]));
}
RowMatrixXl File::read_int_matrix(const std::string& dataset) const {
  std::vector<hsize_t> dims;
  std::vector<long long> v = read_ints(dataset, &dims);
  if (dims.size() != 2) fail(dataset + " should be 2-D, has rank " + std::to_string(dims.size()));
  return Eigen::Map<RowMatrixXl>(v.data(), Eigen::Index(dims[0]), Eigen::Index(dims[1]));
}

Handle File::open_object(const std::string& object) const {
  if (object != "/" && !exists(object)) fail("missing object " + object);
  Handle h(H5Oopen(id(), object.c_str(), H5P_DEFAULT));
  if (!h.valid()) fail("cannot open " + object);
  return h;
}

namespace {
void replace_attr(hid_t obj, const std::string& name) {
  if (H5Aexists(obj, name.c_str()) > 0) H5Adelete(obj, name.c_str());
}
}  // namespace

void File::set_attr(const std::string& object, const std::string& name, const std::string& value) {
  Handle obj = open_object(object);
  replace_attr(obj.id(), name);
  Handle type(H5Tcopy(H5T_C_S1));
  H5Tset_size(type.id(), value.size() + 1);
  H5Tset_strpad(type.id(), H5T_STR_NULLTERM);
  Handle space(H5Screate(H5S_SCALAR));
  Handle a(H5Acreate2(obj.id(), name.c_str(), type.id(), space.id(), H5P_DEFAULT, H5P_DEFAULT));
  if (!a.valid() || H5Awrite(a.id(), type.id(), value.c_str()) < 0) fail("cannot write attribute " + name);
}
void File::set_attr(const std::string& object, const std::string& name, double value) {
  set_attr(object, name, std::vector<double>{value});
}
void File::set_attr(const std::string& object, const std::string& name, long long value) {
  Handle obj = open_object(object);
  replace_attr(obj.id(), name);
  Handle space(H5Screate(H5S_SCALAR));
  Handle a(H5Acreate2(obj.id(), name.c_str(), H5T_NATIVE_LLONG, space.id(), H5P_DEFAULT, H5P_DEFAULT));
  if (!a.valid() || H5Awrite(a.id(), H5T_NATIVE_LLONG, &value) < 0) fail("cannot write attribute " + name);
}
void File::set_attr(const std::string& object, const std::string& name, const std::vector<double>& value) {
  Handle obj = open_object(object);
  replace_attr(obj.id(), name);
  hsize_t n = value.size();
  Handle space(n == 1 ? H5Screate(H5S_SCALAR) : H5Screate_simple(1, &n, nullptr));
  Handle a(H5Acreate2(obj.id(), name.c_str(), H5T_NATIVE_DOUBLE, space.id(), H5P_DEFAULT, H5P_DEFAULT));
  if (!a.valid() || H5Awrite(a.id(), H5T_NATIVE_DOUBLE, value.data()) < 0) fail("cannot write attribute " + name);
}

bool File::has_attr(const std::string& object, const std::string& name) const {
  if (object != "/" && !exists(object)) return false;
  Handle obj = open_object(object);
  return H5Aexists(obj.id(), name.c_str()) > 0;
}

Handle File::open_attr(const std::string& object, const std::string& name) const {
  Handle obj = open_object(object);
  if (H5Aexists(obj.id(), name.c_str()) <= 0) fail("missing attribute '" + name + "' on " + object);
  Handle a(H5Aopen(obj.id(), name.c_str(), H5P_DEFAULT));
  if (!a.valid()) fail("cannot open attribute " + name);
  return a;
}

namespace {
// Reading a non-scalar attribute into one value would write past the buffer.
bool is_single_value(hid_t attr) {
  Handle space(H5Aget_space(attr));
  return H5Sget_simple_extent_npoints(space.id()) == 1;
}
}  // namespace

std::string File::attr_string(const std::string& object, const std::string& name) const {
  Handle a = open_attr(object, name);
  if (!is_single_value(a.id())) fail("attribute '" + name + "' on " + object + " should be a single string");
  Handle type(H5Aget_type(a.id()));
  if (H5Tget_class(type.id()) != H5T_STRING) fail("attribute '" + name + "' on " + object + " is not a string");
  if (H5Tis_variable_str(type.id()) > 0) {
    char* s = nullptr;
    Handle mem(H5Tget_native_type(type.id(), H5T_DIR_ASCEND));
    if (H5Aread(a.id(), mem.id(), &s) < 0) fail("cannot read attribute " + name);
    std::string out = s ? s : "";
    H5free_memory(s);
    return out;
  }
  size_t n = H5Tget_size(type.id());
  std::string buf(n, '\0');
  if (H5Aread(a.id(), type.id(), buf.data()) < 0) fail("cannot read attribute " + name);
  return std::string(buf.c_str());
}

std::vector<double> File::attr_doubles(const std::string& object, const std::string& name) const {
  Handle a = open_attr(object, name);
  Handle space(H5Aget_space(a.id()));
  hssize_t n = H5Sget_simple_extent_npoints(space.id());
  Handle type(H5Aget_type(a.id()));
  H5T_class_t cls = H5Tget_class(type.id());
  if (cls != H5T_FLOAT && cls != H5T_INTEGER) fail("attribute '" + name + "' on " + object + " is not numeric");
  std::vector<double> out(size_t(std::max<hssize_t>(n, 0)));
  if (H5Aread(a.id(), H5T_NATIVE_DOUBLE, out.data()) < 0) fail("cannot read attribute " + name);
  return out;
}
double File::attr_double(const std::string& object, const std::string& name) const {
  auto v = attr_doubles(object, name);
  if (v.size() != 1) fail("attribute '" + name + "' on " + object + " should be a scalar");
  return v[0];
}
long long File::attr_int(const std::string& object, const std::string& name) const {
  Handle a = open_attr(object, name);
  const std::string what = "attribute '" + name + "' on " + object;
  if (!is_single_value(a.id())) fail(what + " should be a single integer");
  Handle type(H5Aget_type(a.id()));
  switch (H5Tget_class(type.id())) {
    case H5T_INTEGER: {
      long long v = 0;
      if (H5Aread(a.id(), H5T_NATIVE_LLONG, &v) < 0) fail("cannot read " + what);
      return v;
    }
    case H5T_FLOAT: {
      // Other programs may store counts as floats; accept them only when they are integers,
      // since HDF5's float-to-integer conversion would silently truncate 1.5 to 1.
      double d = 0;
      if (H5Aread(a.id(), H5T_NATIVE_DOUBLE, &d) < 0) fail("cannot read " + what);
      if (!std::isfinite(d) || d != std::floor(d) || std::fabs(d) > 9.0e15)
        fail(what + " should be an integer, is " + std::to_string(d));
      return (long long)d;
    }
    case H5T_ENUM: {
      // h5py stores Python/numpy booleans as an enum over int8 {FALSE = 0, TRUE = 1}: read the
      // raw value and convert it from the enum's integer base type.
      Handle base(H5Tget_super(type.id()));
      const size_t size = H5Tget_size(type.id());
      if (!base.valid() || size > sizeof(long long)) fail("cannot read " + what);
      unsigned char buf[sizeof(long long)] = {};
      if (H5Aread(a.id(), type.id(), buf) < 0 ||
          H5Tconvert(base.id(), H5T_NATIVE_LLONG, 1, buf, nullptr, H5P_DEFAULT) < 0)
        fail("cannot read " + what);
      long long v = 0;
      std::memcpy(&v, buf, sizeof v);
      return v;
    }
    default: fail(what + " should be an integer");
  }
}

void File::flush() { H5Fflush(id(), H5F_SCOPE_GLOBAL); }

}  // namespace shellsound::h5
