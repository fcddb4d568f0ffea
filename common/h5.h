#pragma once
// A thin RAII layer over the HDF5 C API (the hdf5/openmpi build, used serially). Datasets are
// row-major as HDF5 stores them: an Eigen matrix [rows, cols] becomes a dataset of that shape.
#include <hdf5.h>

#include <Eigen/Core>
#include <string>
#include <vector>

namespace shellsound::h5 {

using RowMatrixXd = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using RowMatrixXl = Eigen::Matrix<long long, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// Owns one hid_t and closes it with the right H5*close.
class Handle {
 public:
  Handle() = default;
  explicit Handle(hid_t id) : id_(id) {}
  Handle(Handle&& o) noexcept : id_(o.id_) { o.id_ = -1; }
  Handle& operator=(Handle&& o) noexcept;
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  ~Handle();
  hid_t id() const { return id_; }
  bool valid() const { return id_ >= 0; }

 private:
  hid_t id_ = -1;
};

class File {
 public:
  static File create(const std::string& path);  // truncates
  // Throws InputError (naming the file and the fix) when the file is missing, not HDF5, or corrupt.
  static File open_read(const std::string& path);
  const std::string& path() const { return path_; }
  hid_t id() const { return handle_.id(); }

  bool exists(const std::string& object_path) const;
  void create_group(const std::string& group_path);  // creates intermediate groups too

  void write(const std::string& dataset, const Eigen::Ref<const RowMatrixXd>& m);
  void write(const std::string& dataset, const Eigen::Ref<const RowMatrixXl>& m);
  void write(const std::string& dataset, const std::vector<double>& v);
  // A 3-D dataset [d0, d1, d2] from row-major data.
  void write3(const std::string& dataset, const std::vector<double>& data, hsize_t d0, hsize_t d1,
              hsize_t d2);
  // The same stored as 32-bit floats, in chunks of one [d1, d2] slice through HDF5's shuffle and
  // deflate filters (read back by read_doubles like any dataset).
  void write3_compact(const std::string& dataset, const std::vector<double>& data, hsize_t d0, hsize_t d1,
                      hsize_t d2);

  std::vector<hsize_t> shape(const std::string& dataset) const;
  // Reads a dataset of any rank as a flat row-major vector; `shape` receives its dimensions.
  std::vector<double> read_doubles(const std::string& dataset, std::vector<hsize_t>* shape = nullptr) const;
  std::vector<long long> read_ints(const std::string& dataset, std::vector<hsize_t>* shape = nullptr) const;
  RowMatrixXd read_matrix(const std::string& dataset) const;
  RowMatrixXl read_int_matrix(const std::string& dataset) const;

  // Attributes on an object ("/" for the file, a group or a dataset).
  void set_attr(const std::string& object, const std::string& name, const std::string& value);
  void set_attr(const std::string& object, const std::string& name, double value);
  void set_attr(const std::string& object, const std::string& name, long long value);
  void set_attr(const std::string& object, const std::string& name, const std::vector<double>& value);
  bool has_attr(const std::string& object, const std::string& name) const;
  std::string attr_string(const std::string& object, const std::string& name) const;
  double attr_double(const std::string& object, const std::string& name) const;
  long long attr_int(const std::string& object, const std::string& name) const;
  std::vector<double> attr_doubles(const std::string& object, const std::string& name) const;

  void flush();

 private:
  File(Handle h, std::string path) : handle_(std::move(h)), path_(std::move(path)) {}
  Handle open_object(const std::string& object) const;
  Handle open_attr(const std::string& object, const std::string& name) const;
  [[noreturn]] void fail(const std::string& what) const;
  Handle handle_;
  std::string path_;
};

// Silences HDF5's own error stack printing; shellsound reports errors itself.
void silence_hdf5_errors();

}  // namespace shellsound::h5
