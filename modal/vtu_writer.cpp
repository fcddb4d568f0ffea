#include "modal/vtu_writer.h"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <sstream>

#include "common/atomic_file.h"
#include "common/error.h"

namespace shellsound {

namespace {
namespace fs = std::filesystem;

constexpr int kVtkTriangle = 5;  // VTK cell type id

std::string mode_file_name(int i) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "mode_%05d.vtu", i);
  return buf;
}

std::string mode_vtu(const ModalModel& m, int i) {
  const TriMesh& mesh = m.mesh;
  const RowMatrixX3d& phi = m.shapes[size_t(i)];
  std::ostringstream s;
  s.precision(10);  // single-precision viewers; 10 digits round-trip a float
  s << "<?xml version=\"1.0\"?>\n"
       "<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
       "<UnstructuredGrid>\n<FieldData>\n"
       "<DataArray type=\"Float64\" Name=\"frequency\" NumberOfTuples=\"1\" format=\"ascii\">"
    << m.frequency_hz(i)
    << "</DataArray>\n"
       "<DataArray type=\"Int32\" Name=\"mode\" NumberOfTuples=\"1\" format=\"ascii\">"
    << i << "</DataArray>\n</FieldData>\n";
  s << "<Piece NumberOfPoints=\"" << mesh.num_vertices() << "\" NumberOfCells=\"" << mesh.num_triangles()
    << "\">\n<PointData Vectors=\"displacement\" Scalars=\"magnitude\">\n"
       "<DataArray type=\"Float64\" Name=\"displacement\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (Eigen::Index v = 0; v < phi.rows(); ++v) s << phi(v, 0) << ' ' << phi(v, 1) << ' ' << phi(v, 2) << '\n';
  s << "</DataArray>\n<DataArray type=\"Float64\" Name=\"magnitude\" format=\"ascii\">\n";
  for (Eigen::Index v = 0; v < phi.rows(); ++v) s << phi.row(v).norm() << '\n';
  s << "</DataArray>\n</PointData>\n<Points>\n"
       "<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (Eigen::Index v = 0; v < mesh.vertices.rows(); ++v)
    s << mesh.vertices(v, 0) << ' ' << mesh.vertices(v, 1) << ' ' << mesh.vertices(v, 2) << '\n';
  s << "</DataArray>\n</Points>\n<Cells>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
  for (Eigen::Index t = 0; t < mesh.triangles.rows(); ++t)
    s << mesh.triangles(t, 0) << ' ' << mesh.triangles(t, 1) << ' ' << mesh.triangles(t, 2) << '\n';
  s << "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
  for (Eigen::Index t = 0; t < mesh.triangles.rows(); ++t) s << 3 * (t + 1) << '\n';
  s << "</DataArray>\n<DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n";
  for (Eigen::Index t = 0; t < mesh.triangles.rows(); ++t) s << kVtkTriangle << '\n';
  s << "</DataArray>\n</Cells>\n</Piece>\n</UnstructuredGrid>\n</VTKFile>\n";
  return s.str();
}

}  // namespace

void write_modes_vtu(const ModalModel& m, const std::string& dir, const std::vector<int>& modes) {
  std::vector<int> which = modes;
  if (which.empty()) {
    which.resize(size_t(m.num_modes()));
    std::iota(which.begin(), which.end(), 0);
  }
  for (int i : which)
    if (i < 0 || i >= m.num_modes())
      throw InputError("--vtu: mode " + std::to_string(i) + " does not exist (the model has " +
                           std::to_string(m.num_modes()) + " modes)",
                       "ask for modes 0.." + std::to_string(m.num_modes() - 1));
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir))
    throw InputError("--vtu " + dir + ": cannot create the directory (" + ec.message() + ")",
                     "choose a directory you can write to");

  std::ostringstream pvd;
  pvd << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n<Collection>\n";
  for (int i : which) {
    write_text_atomically((fs::path(dir) / mode_file_name(i)).string(), mode_vtu(m, i));
    pvd << "<DataSet timestep=\"" << i << "\" part=\"0\" file=\"" << mode_file_name(i) << "\"/>\n";
  }
  pvd << "</Collection>\n</VTKFile>\n";
  write_text_atomically((fs::path(dir) / "modes.pvd").string(), pvd.str());
}

}  // namespace shellsound
