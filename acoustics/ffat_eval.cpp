#include "acoustics/ffat_eval.h"

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "acoustics/ffat_map.h"
#include "common/atomic_file.h"
#include "common/error.h"

namespace shellsound::acoustics {

namespace {

std::string trim(const std::string& s) {
  const size_t b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return "";
  const size_t e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

std::vector<std::string> split_commas(const std::string& s) {
  std::vector<std::string> out;
  std::string field;
  std::istringstream in(s);
  while (std::getline(in, field, ',')) out.push_back(trim(field));
  if (!s.empty() && s.back() == ',') out.push_back("");
  return out;
}

// A whole field as one finite double (strtod alone would accept "1.5abc" and "nan").
bool parse_double(const std::string& s, double& v) {
  if (s.empty()) return false;
  errno = 0;
  char* end = nullptr;
  v = std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size() && errno != ERANGE && std::isfinite(v);
}

std::string lower(std::string s) {
  for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

const char* const kCsvFix = "write one point per line as `x,y,z` in metres, after the header line `x,y,z`";

}  // namespace

std::vector<Eigen::Vector3d> read_points_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open the points file", "check the path");
  std::string line;
  int number = 0;
  bool header = false;
  std::vector<Eigen::Vector3d> points;
  while (std::getline(in, line)) {
    ++number;
    const std::string t = trim(line);
    if (t.empty()) continue;
    const std::vector<std::string> f = split_commas(t);
    const std::string where = path + ":" + std::to_string(number) + ": ";
    if (!header) {
      const bool is_header = f.size() == 3 && lower(f[0]) == "x" && lower(f[1]) == "y" && lower(f[2]) == "z";
      if (!is_header)
        throw InputError(where + "expected the header line `x,y,z`, found '" + t + "'", kCsvFix);
      header = true;
      continue;
    }
    if (f.size() != 3)
      throw InputError(where + "expected 3 comma-separated values x,y,z, found " + std::to_string(f.size()) + " in '" +
                           t + "'",
                       kCsvFix);
    Eigen::Vector3d p;
    for (int k = 0; k < 3; ++k)
      if (!parse_double(f[size_t(k)], p(k)))
        throw InputError(where + "'" + f[size_t(k)] + "' (" + "xyz"[k] + ") is not a finite number", kCsvFix);
    points.push_back(p);
  }
  if (!header) throw InputError(path + ": empty file (no header line `x,y,z`)", kCsvFix);
  if (points.empty()) throw InputError(path + ": no points after the header line", kCsvFix);
  return points;
}

void ffat_eval_csv(const std::string& ffat_path, const std::string& points_csv, int mode, const std::string& out_csv) {
  const FfatMaps maps = read_ffat_file(ffat_path);
  const int r = int(maps.modes.size());
  if (mode < -1 || mode >= r)
    throw InputError("--mode " + std::to_string(mode) + " is out of range: " + ffat_path + " holds modes 0.." +
                         std::to_string(r - 1),
                     "pass a mode index in 0.." + std::to_string(r - 1) + ", or leave --mode out for all modes");
  const std::vector<Eigen::Vector3d> points = read_points_csv(points_csv);
  for (size_t i = 0; i < points.size(); ++i) {
    const double R = (points[i] - maps.center).norm();
    if (!(R > maps.bounding_radius)) {
      char buf[256];
      std::snprintf(buf, sizeof buf,
                    "point %zu (%.6g, %.6g, %.6g) is %.6g m from the maps' centre, inside the bounding sphere "
                    "(radius %.6g m about (%.6g, %.6g, %.6g)), where the FFAT expansion does not hold",
                    i + 1, points[i].x(), points[i].y(), points[i].z(), R, maps.bounding_radius, maps.center.x(),
                    maps.center.y(), maps.center.z());
      throw InputError(points_csv + ": " + buf, "evaluate only at points outside the bounding sphere");
    }
  }
  require_writable_output(out_csv);
  write_atomically(out_csv, [&](const std::string& tmp) {
    std::FILE* f = std::fopen(tmp.c_str(), "w");
    if (!f) throw InputError("cannot write " + tmp, "check that the output directory is writable");
    std::fprintf(f, "x,y,z,mode,re,im,abs\n");
    const int first = mode < 0 ? 0 : mode, last = mode < 0 ? r - 1 : mode;
    for (const Eigen::Vector3d& x : points)
      for (int i = first; i <= last; ++i) {
        const std::complex<double> p = maps.modes[size_t(i)].pressure(x - maps.center);
        std::fprintf(f, "%.17g,%.17g,%.17g,%d,%.17g,%.17g,%.17g\n", x.x(), x.y(), x.z(), i, p.real(), p.imag(),
                     std::abs(p));
      }
    const bool ok = std::fflush(f) == 0 && !std::ferror(f);
    if (std::fclose(f) != 0 || !ok) throw InputError("writing " + tmp + " failed", "check the free disk space");
  });
}

}  // namespace shellsound::acoustics
