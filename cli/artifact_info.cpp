#include "acoustics/ffat_map.h"
#include "cli/artifact_info.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "common/error.h"
#include "common/h5.h"
#include "modal/modal_model.h"
#include "synthesis/nonlinear/cubature.h"

namespace shellsound {

namespace {

// What every artifact carries at its root (docs/file-formats.md, "Common rules").
struct Provenance {
  std::string path, schema, created_by;
  long long schema_version = 0;
};

std::string format(const char* fmt, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, fmt, v);
  return buf;
}

std::string human_size(std::uintmax_t bytes) {
  const char* units[] = {"B", "KiB", "MiB", "GiB", "TiB"};
  double v = double(bytes);
  int u = 0;
  while (v >= 1024 && u < 4) v /= 1024, ++u;
  char buf[64];
  std::snprintf(buf, sizeof buf, u == 0 ? "%.0f %s" : "%.1f %s", v, units[u]);
  return buf;
}

void line(std::ostringstream& s, const std::string& key, const std::string& value) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "  %-20s ", key.c_str());
  s << buf << value << '\n';
}

// ---- one function per schema ----

std::string describe_modes(const Provenance& p) {
  const ModalModel m = read_modal_model(p.path);  // the full schema check
  std::ostringstream s;
  line(s, "kind", m.kind + (m.closed ? " (closed)" : " (open)") +
                      (m.kind == "shell" && !m.bending_model.empty() ? ", bending model " + m.bending_model : "") +
                      (m.kind == "shell" && !m.mass_model.empty() ? ", " + m.mass_model + " mass" : "") +
                      (m.kind == "shell" && !m.membrane_model.empty() ? ", " + m.membrane_model + " membrane" : "") +
                      (m.kind == "solid" && m.fe_degree > 0 ? ", FE degree " + std::to_string(m.fe_degree) : ""));
  const Material& mat = m.material;
  std::string material = (mat.name.empty() ? "(unnamed)" : mat.name) + ": E = " + format("%.4g", mat.youngs_modulus) +
                         " Pa, nu = " + format("%.4g", mat.poisson_ratio) + ", rho = " + format("%.4g", mat.density) +
                         " kg/m^3";
  if (m.kind == "shell") material += ", h = " + format("%.4g", mat.thickness) + " m";
  material += ", mass_damping = " + format("%.4g", mat.mass_damping) + " 1/s, stiffness_damping = " +
              format("%.4g", mat.stiffness_damping) + " s";
  if (!mat.source.empty()) material += " (source: " + mat.source + ")";
  line(s, "material", material);
  std::string mesh = std::to_string(m.mesh.num_vertices()) + " vertices, " +
                     std::to_string(m.mesh.num_triangles()) + " triangles";
  if (m.kind == "solid")
    mesh += ", " + std::to_string(m.tetrahedra.rows()) + (m.tetrahedra.rows() == 1 ? " tetrahedron" : " tetrahedra");
  line(s, "mesh", mesh);

  const int r = m.num_modes();
  line(s, "modes", std::to_string(r) + " modes, " + std::to_string(m.rigid_modes_removed) + " rigid modes removed" +
                       (m.edge_angles.size() ? ", edge angles for " + std::to_string(m.edge_angles.cols()) + " edges" : ""));
  double fmin = m.frequency_hz(0), fmax = fmin, max_res = -1;
  bool res_known = false;
  for (int i = 0; i < r; ++i) {
    fmin = std::min(fmin, m.frequency_hz(i));
    fmax = std::max(fmax, m.frequency_hz(i));
    if (!std::isnan(m.residuals(i))) max_res = std::max(max_res, m.residuals(i)), res_known = true;
  }
  line(s, "frequency range", format("%.6g", fmin) + " .. " + format("%.6g", fmax) + " Hz");
  line(s, "max residual", res_known ? format("%.3e", max_res) : std::string("unknown (no /modes/residuals)"));

  const int shown = std::min(r, 10);
  s << "  first " << shown << " of " << r << " modes:\n    mode   frequency (Hz)   residual\n";
  for (int i = 0; i < shown; ++i) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "    %4d   %14.6g   %s\n", i, m.frequency_hz(i),
                  std::isnan(m.residuals(i)) ? "unknown" : format("%.2e", m.residuals(i)).c_str());
    s << buf;
  }
  return s.str();
}

std::string describe_ffat(const Provenance& p) {
  return acoustics::ffat_summary(acoustics::read_ffat_file(p.path));
}

// Checked against its schema only: the modal model it belongs to is not at hand here.
std::string describe_cubature(const Provenance& p) { return cubature_summary(read_cubature(p.path)); }

// Later stages add their schemas here: one row, one function.
struct SchemaReader {
  const char* schema;
  const char* what;
  std::string (*describe)(const Provenance&);
};
const SchemaReader kSchemas[] = {
    {"shellsound.modes", "modal model (*.modes.h5)", describe_modes},
    {"shellsound.ffat", "FFAT acoustic transfer maps (*.ffat.h5)", describe_ffat},
    {"shellsound.cubature", "optimized cubature of the reduced nonlinear forces (*.cubature.h5)", describe_cubature},
};

std::string known_schemas() {
  std::string s;
  for (const SchemaReader& r : kSchemas) s += std::string(s.empty() ? "" : ", ") + r.schema + " (" + r.what + ")";
  return s;
}

}  // namespace

std::string describe_artifact(const std::string& path) {
  Provenance p;
  p.path = path;
  {
    const h5::File f = h5::File::open_read(path);  // throws for missing, non-HDF5, truncated files
    if (!f.has_attr("/", "schema"))
      throw InputError(path + ": no root attribute 'schema', so it is not a shellsound artifact",
                       "pass a file written by shellsound or following one of its schemas: " + known_schemas());
    p.schema = f.attr_string("/", "schema");
    if (f.has_attr("/", "schema_version")) p.schema_version = f.attr_int("/", "schema_version");
    p.created_by = f.has_attr("/", "created_by") ? f.attr_string("/", "created_by") : "(not recorded)";
  }
  const SchemaReader* reader = nullptr;
  for (const SchemaReader& r : kSchemas)
    if (p.schema == r.schema) reader = &r;
  if (!reader)
    throw InputError(path + ": unknown schema '" + p.schema + "'", "this shellsound reads " + known_schemas());

  const std::string details = reader->describe(p);  // throws if the file breaks its schema
  std::ostringstream s;
  s << path << ": " << reader->what << "\n";
  line(s, "schema", p.schema + " version " + std::to_string(p.schema_version) + " (checked: ok)");
  line(s, "created_by", p.created_by);
  std::error_code ec;
  const auto bytes = std::filesystem::file_size(path, ec);
  line(s, "file size", ec ? std::string("unknown") : human_size(bytes));
  s << details;
  return s.str();
}

}  // namespace shellsound
