#include "acoustics/ffat_map.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <set>
#include <sstream>
#include <stdexcept>

#include "acoustics/spherical_functions.h"
#include "common/atomic_file.h"
#include "common/error.h"
#include "common/format.h"

namespace shellsound::acoustics {

namespace {

constexpr double kPi = 3.14159265358979323846264338327950288;
constexpr double kTwoPi = 2.0 * kPi;
constexpr const char* kSchema = "shellsound.ffat";
constexpr long long kSchemaVersion = 1;
constexpr const char* kTimeConvention = "exp(-i omega t)";
// Grid nodes written by other programs (numpy.linspace, ...) may differ from ours by rounding.
constexpr double kGridTolerance = 1e-9;

const char* const kRecompute = "recompute it with `shellsound transfer`";
const char* const kForeign =
    "pass a *.ffat.h5 file written by `shellsound transfer` (or one that follows the `*.ffat.h5` schema, docs/file-formats.md#ffath5-ffat-maps)";

// Root attributes that belong to the schema; every other string attribute there is provenance.
const std::set<std::string> kRootAttributes = {"schema",      "schema_version",      "created_by",
                                               "center",      "bounding_radius",     "sound_speed",
                                               "air_density", "time_convention",     "source_modes_sha256",
                                               "code_version"};

bool finite(const std::vector<double>& v) {
  return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
}

// What is wrong with one mode's map, as "field: problem", or "" when it follows the schema.
// Shared by the writer (a bug: logic_error) and the reader (a bad file: InputError).
std::string mode_map_problem(const FfatModeMap& m) {
  const size_t nt = m.theta.size(), np = m.phi.size();
  if (!std::isnan(m.frequency_hz) && !(m.frequency_hz > 0.0 && std::isfinite(m.frequency_hz)))
    return "attribute 'frequency_hz': " + fmt("%.17g", m.frequency_hz) + " is not a positive frequency";
  if (!(m.wavenumber > 0.0) || !std::isfinite(m.wavenumber))
    return "attribute 'wavenumber': " + fmt("%.17g", m.wavenumber) + " is not positive";
  if (nt < 2) return "theta: " + std::to_string(nt) + " nodes (needs at least 2, both poles)";
  if (np < 1) return "phi: no nodes (needs at least 1)";
  if (!finite(m.theta)) return "theta: non-finite value";
  if (!finite(m.phi)) return "phi: non-finite value";
  for (size_t i = 1; i < nt; ++i)
    if (!(m.theta[i] > m.theta[i - 1])) return "theta: non-increasing at node " + std::to_string(i);
  for (size_t l = 1; l < np; ++l)
    if (!(m.phi[l] > m.phi[l - 1])) return "phi: non-increasing at node " + std::to_string(l);
  for (size_t i = 0; i < nt; ++i)
    if (std::fabs(m.theta[i] - kPi * double(i) / double(nt - 1)) > kGridTolerance)
      return "theta: node " + std::to_string(i) + " is " + fmt("%.17g", m.theta[i]) +
             ", not the uniform grid i*pi/(ntheta-1) with both poles";
  for (size_t l = 0; l < np; ++l)
    if (std::fabs(m.phi[l] - kTwoPi * double(l) / double(np)) > kGridTolerance)
      return "phi: node " + std::to_string(l) + " is " + fmt("%.17g", m.phi[l]) +
             ", not the periodic uniform grid 2*pi*l/nphi";
  const int M = m.terms();
  if (M < 1) return "psi: no terms (M must be >= 1)";
  for (int j = 0; j < M; ++j) {
    if (size_t(m.psi[size_t(j)].rows()) != nt || size_t(m.psi[size_t(j)].cols()) != np)
      return "psi: term " + std::to_string(j + 1) + " is [" + std::to_string(m.psi[size_t(j)].rows()) + ", " +
             std::to_string(m.psi[size_t(j)].cols()) + "], expected [ntheta, nphi] = [" + std::to_string(nt) + ", " +
             std::to_string(np) + "]";
    if (!m.psi[size_t(j)].allFinite()) return "psi: term " + std::to_string(j + 1) + " holds a non-finite value";
  }
  if (m.radii.size() < size_t(M) + 1)
    return "radii: " + std::to_string(m.radii.size()) + " radii for M = " + std::to_string(M) +
           " terms (the schema needs nR >= M+1)";
  for (size_t i = 0; i < m.radii.size(); ++i) {
    if (!(m.radii[i] > 0.0) || !std::isfinite(m.radii[i])) return "radii: radius " + std::to_string(i) + " is not positive";
    if (i > 0 && !(m.radii[i] > m.radii[i - 1])) return "radii: not strictly increasing at " + std::to_string(i);
  }
  if (!std::isfinite(m.fit_residual) || m.fit_residual < 0) return "attribute 'fit_residual': not a finite value >= 0";
  if (!std::isfinite(m.fit_condition) || m.fit_condition < 0) return "attribute 'fit_condition': not a finite value >= 0";
  if (!std::isfinite(m.solve_seconds) || m.solve_seconds < 0) return "attribute 'solve_seconds': not a finite value >= 0";
  if (m.unknowns < 0) return "attribute 'unknowns': negative";
  return "";
}

// Bilinear stencil on the uniform (θ, φ) grid: periodic in φ, clamped at the poles.
struct Stencil {
  Eigen::Index i0, i1, l0, l1;
  double t, u;  // fractional positions in θ and φ
};

Stencil stencil(const FfatModeMap& m, double theta, double phi) {
  const Eigen::Index nt = Eigen::Index(m.theta.size()), np = Eigen::Index(m.phi.size());
  Stencil s;
  const double st = std::clamp(theta, 0.0, kPi) / (kPi / double(nt - 1));
  s.i0 = std::min<Eigen::Index>(Eigen::Index(st), nt - 2);
  s.i1 = s.i0 + 1;
  s.t = st - double(s.i0);
  double p = std::fmod(phi, kTwoPi);
  if (p < 0.0) p += kTwoPi;
  const double sp = p / (kTwoPi / double(np));
  s.l0 = std::min<Eigen::Index>(Eigen::Index(sp), np - 1);
  s.l1 = (s.l0 + 1) % np;
  s.u = sp - double(s.l0);
  return s;
}

std::complex<double> interpolate(const Eigen::MatrixXcd& f, const Stencil& s) {
  return (1.0 - s.t) * ((1.0 - s.u) * f(s.i0, s.l0) + s.u * f(s.i0, s.l1)) +
         s.t * ((1.0 - s.u) * f(s.i1, s.l0) + s.u * f(s.i1, s.l1));
}

// x rounded to the nearest float, as a compact map stores it. Through a volatile: GCC 12 at -O3
// folds double(float(x)) to x when x is a part of a std::complex (measured on this code).
double rounded_to_float(double x) {
  volatile float f = float(x);
  return double(f);
}

// Catmull-Rom weights of the nodes −1, 0, 1, 2 at fraction t in [0, 1].
void catmull_rom(double t, double w[4]) {
  const double t2 = t * t, t3 = t2 * t;
  w[0] = 0.5 * (-t3 + 2 * t2 - t);
  w[1] = 0.5 * (3 * t3 - 5 * t2 + 2);
  w[2] = 0.5 * (-3 * t3 + 4 * t2 + t);
  w[3] = 0.5 * (t3 - t2);
}

// The 4 × 4 nodes of a bicubic read: rows beyond a pole are the rows on its other side, half a
// turn round in φ (Ψ(−θ, φ) = Ψ(θ, φ + π)); with an odd nφ they are clamped instead.
struct CubicStencil {
  Eigen::Index row[4], col[4][4];
  double wt[4], wp[4];
};

CubicStencil cubic_stencil(const FfatModeMap& m, double theta, double phi) {
  const Eigen::Index nt = Eigen::Index(m.theta.size()), np = Eigen::Index(m.phi.size());
  const Stencil s = stencil(m, theta, phi);
  CubicStencil c;
  catmull_rom(s.t, c.wt);
  catmull_rom(s.u, c.wp);
  const bool reflect = np % 2 == 0;
  for (int a = 0; a < 4; ++a) {
    Eigen::Index r = s.i0 - 1 + a, shift = 0;
    if (r < 0) r = reflect ? -r : 0, shift = reflect ? np / 2 : 0;
    if (r > nt - 1) r = reflect ? 2 * (nt - 1) - r : nt - 1, shift = reflect ? np / 2 : 0;
    c.row[a] = r;
    for (int b = 0; b < 4; ++b) c.col[a][b] = ((s.l0 - 1 + b + shift) % np + np) % np;
  }
  return c;
}

std::complex<double> interpolate(const Eigen::MatrixXcd& f, const CubicStencil& c) {
  std::complex<double> sum = 0.0;
  for (int a = 0; a < 4; ++a) {
    std::complex<double> row = 0.0;
    for (int b = 0; b < 4; ++b) row += c.wp[b] * f(c.row[a], c.col[a][b]);
    sum += c.wt[a] * row;
  }
  return sum;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Grids and evaluation
// ---------------------------------------------------------------------------------------------

std::vector<double> ffat_theta_grid(int ntheta) {
  if (ntheta < 2) throw std::invalid_argument("ffat_theta_grid: needs ntheta >= 2 (both poles)");
  std::vector<double> t(static_cast<size_t>(ntheta));
  for (int i = 0; i < ntheta; ++i) t[size_t(i)] = kPi * double(i) / double(ntheta - 1);
  t.back() = kPi;
  return t;
}

std::vector<double> ffat_phi_grid(int nphi) {
  if (nphi < 1) throw std::invalid_argument("ffat_phi_grid: needs nphi >= 1");
  std::vector<double> p(static_cast<size_t>(nphi));
  for (int l = 0; l < nphi; ++l) p[size_t(l)] = kTwoPi * double(l) / double(nphi);
  return p;
}

std::vector<Eigen::Vector3d> ffat_grid_directions(int ntheta, int nphi) {
  const auto theta = ffat_theta_grid(ntheta);
  const auto phi = ffat_phi_grid(nphi);
  std::vector<Eigen::Vector3d> d;
  d.reserve(theta.size() * phi.size());
  for (double t : theta)
    for (double p : phi) d.emplace_back(std::sin(t) * std::cos(p), std::sin(t) * std::sin(p), std::cos(t));
  return d;
}

std::complex<double> FfatModeMap::psi_at(int j, double theta_, double phi_) const {
  if (j < 1 || j > terms()) throw std::out_of_range("FfatModeMap::psi_at: term j = " + std::to_string(j) + " of " + std::to_string(terms()));
  if (interpolation == FfatInterpolation::cubic)
    return interpolate(psi[size_t(j) - 1], cubic_stencil(*this, theta_, phi_));
  return interpolate(psi[size_t(j) - 1], stencil(*this, theta_, phi_));
}

std::complex<double> FfatModeMap::pressure(const Eigen::Vector3d& x) const {
  const double R = x.norm();
  const auto [th, ph] = direction_angles(x);
  const double kr = wavenumber * R, inv_kr = 1.0 / kr;
  // Σ_j Ψ_j (kR)^{1-j} by Horner's rule in 1/(kR), then times h_0(kR) = -i e^{ikR}/(kR) (§2.1).
  std::complex<double> sum = 0.0;
  if (interpolation == FfatInterpolation::cubic) {
    const CubicStencil c = cubic_stencil(*this, th, ph);
    for (int j = terms(); j >= 1; --j) sum = sum * inv_kr + interpolate(psi[size_t(j) - 1], c);
  } else {
    const Stencil s = stencil(*this, th, ph);
    for (int j = terms(); j >= 1; --j) sum = sum * inv_kr + interpolate(psi[size_t(j) - 1], s);
  }
  return std::complex<double>(0.0, -1.0) * std::exp(std::complex<double>(0.0, kr)) * inv_kr * sum;
}

double make_compact(FfatModeMap* map, const std::vector<Eigen::Vector3d>& directions,
                    const std::vector<std::complex<double>>& exact_psi1, double tolerance) {
  const FfatModeMap& fine = *map;
  if (fine.interpolation != FfatInterpolation::bilinear)
    throw std::invalid_argument("make_compact: the map is compact already");
  if (directions.size() != exact_psi1.size()) throw std::invalid_argument("make_compact: directions and values differ");
  const Eigen::Index nt = Eigen::Index(fine.theta.size()), np = Eigen::Index(fine.phi.size());
  const int M = fine.terms();
  // The pressure at the innermost radius r0 without h_0(kr0): Σ_j Ψ_j (k r0)^{1-j}.
  const double inv_kr0 = 1.0 / (fine.wavenumber * fine.radii.front());
  auto near_sum = [&](auto&& psi_j) {
    std::complex<double> sum = 0.0;
    for (int j = M; j >= 1; --j) sum = sum * inv_kr0 + psi_j(j);
    return sum;
  };
  double far_scale = 0, near_scale = 0;
  for (Eigen::Index i = 0; i < nt; ++i)
    for (Eigen::Index l = 0; l < np; ++l) {
      far_scale = std::max(far_scale, std::abs(fine.psi[0](i, l)));
      near_scale = std::max(near_scale, std::abs(near_sum([&](int j) { return fine.psi[size_t(j) - 1](i, l); })));
    }
  for (const auto& v : exact_psi1) far_scale = std::max(far_scale, std::abs(v));
  if (!(far_scale > 0)) far_scale = 1;
  if (!(near_scale > 0)) near_scale = 1;
  for (const Eigen::Index s : {4, 2, 1}) {
    const Eigen::Index ct = (nt - 1) / s + 1, cp = np / s;
    if (s > 1 && ((nt - 1) % s != 0 || np % s != 0 || cp % 2 != 0 || ct < 3 || cp < 4)) continue;
    FfatModeMap compact = fine;
    compact.interpolation = FfatInterpolation::cubic;
    compact.theta = ffat_theta_grid(int(ct));
    compact.phi = ffat_phi_grid(int(cp));
    for (int j = 0; j < M; ++j) {
      Eigen::MatrixXcd sub(ct, cp);
      for (Eigen::Index i = 0; i < ct; ++i)
        for (Eigen::Index l = 0; l < cp; ++l) {
          const std::complex<double> v = fine.psi[size_t(j)](i * s, l * s);
          sub(i, l) = {rounded_to_float(v.real()), rounded_to_float(v.imag())};  // as stored
        }
      compact.psi[size_t(j)] = std::move(sub);
    }
    double error = 0;
    for (Eigen::Index i = 0; i < nt; ++i)
      for (Eigen::Index l = 0; l < np; ++l) {
        if (s > 1 && i % s == 0 && l % s == 0) continue;  // a node of the subgrid (its rounding: below)
        const double th = fine.theta[size_t(i)], ph = fine.phi[size_t(l)];
        error = std::max(error, std::abs(compact.psi_at(1, th, ph) - fine.psi[0](i, l)) / far_scale);
        const std::complex<double> got = near_sum([&](int j) { return compact.psi_at(j, th, ph); });
        const std::complex<double> want = near_sum([&](int j) { return fine.psi[size_t(j) - 1](i, l); });
        error = std::max(error, std::abs(got - want) / near_scale);
      }
    for (size_t d = 0; d < directions.size(); ++d) {
      const auto [th, ph] = direction_angles(directions[d]);
      error = std::max(error, std::abs(compact.psi_at(1, th, ph) - exact_psi1[d]) / far_scale);
    }
    if (s == 1 || error <= tolerance) {
      *map = std::move(compact);
      return error;
    }
  }
  return 0;  // not reached: s = 1 always returns
}

// ---------------------------------------------------------------------------------------------
// One mode's group
// ---------------------------------------------------------------------------------------------

std::string ffat_mode_group(int index) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "/ffat/mode_%05d", index);
  return buf;
}

void write_ffat_mode(h5::File& f, int index, const FfatModeMap& m) {
  const std::string problem = mode_map_problem(m);
  if (!problem.empty()) throw std::logic_error("write_ffat_mode: mode " + std::to_string(index) + ": " + problem);
  const std::string g = ffat_mode_group(index);
  const size_t M = m.psi.size(), nt = m.theta.size(), np = m.phi.size();
  std::vector<double> re(M * nt * np), im(M * nt * np);
  for (size_t j = 0; j < M; ++j)
    for (size_t i = 0; i < nt; ++i)
      for (size_t l = 0; l < np; ++l) {
        const std::complex<double> v = m.psi[j](Eigen::Index(i), Eigen::Index(l));
        re[(j * nt + i) * np + l] = v.real();
        im[(j * nt + i) * np + l] = v.imag();
      }
  f.create_group(g);
  f.write(g + "/theta", m.theta);
  f.write(g + "/phi", m.phi);
  if (m.interpolation == FfatInterpolation::cubic) {
    f.write3_compact(g + "/psi_re", re, M, nt, np);
    f.write3_compact(g + "/psi_im", im, M, nt, np);
    f.set_attr(g, "interpolation", std::string("cubic"));
  } else {
    f.write3(g + "/psi_re", re, M, nt, np);
    f.write3(g + "/psi_im", im, M, nt, np);
  }
  f.write(g + "/radii", m.radii);
  f.set_attr(g, "terms", (long long)M);
  f.set_attr(g, "fit_residual", m.fit_residual);
  f.set_attr(g, "fit_condition", m.fit_condition);
  f.set_attr(g, "solve_seconds", m.solve_seconds);
  f.set_attr(g, "unknowns", m.unknowns);
  f.set_attr(g, "wavenumber", m.wavenumber);
  if (!std::isnan(m.frequency_hz)) f.set_attr(g, "frequency_hz", m.frequency_hz);
}

namespace {

// Reads one file and names it and the field in every error.
class FfatReader {
 public:
  explicit FfatReader(const h5::File& f) : f_(f) {}

  [[noreturn]] void error(const std::string& field, const std::string& problem, const std::string& fix = kRecompute) const {
    throw InputError(f_.path() + ": " + field + ": " + problem, fix);
  }
  static std::string attr_field(const std::string& obj, const std::string& name) {
    return "attribute '" + name + "' on " + obj;
  }
  void require_attr(const std::string& obj, const std::string& name) const {
    if (!f_.has_attr(obj, name)) error(attr_field(obj, name), "missing", kRecompute);
  }
  H5T_class_t attr_class(const std::string& obj, const std::string& name) const {
    h5::Handle o(H5Oopen(f_.id(), obj.c_str(), H5P_DEFAULT));
    h5::Handle a(o.valid() ? H5Aopen(o.id(), name.c_str(), H5P_DEFAULT) : -1);
    h5::Handle t(a.valid() ? H5Aget_type(a.id()) : -1);
    return t.valid() ? H5Tget_class(t.id()) : H5T_NO_CLASS;
  }
  std::string attr_string(const std::string& obj, const std::string& name) const {
    require_attr(obj, name);
    if (attr_class(obj, name) != H5T_STRING) error(attr_field(obj, name), "should be a string");
    return f_.attr_string(obj, name);
  }
  double attr_double(const std::string& obj, const std::string& name) const {
    require_attr(obj, name);
    const H5T_class_t c = attr_class(obj, name);
    if (c != H5T_FLOAT && c != H5T_INTEGER) error(attr_field(obj, name), "should be a number");
    const auto v = f_.attr_doubles(obj, name);
    if (v.size() != 1) error(attr_field(obj, name), "should be a scalar, has " + std::to_string(v.size()) + " values");
    if (!std::isfinite(v[0])) error(attr_field(obj, name), "is not finite");
    return v[0];
  }
  long long attr_int(const std::string& obj, const std::string& name) const {
    require_attr(obj, name);
    return f_.attr_int(obj, name);
  }
  // A floating-point (or integer) dataset of the given rank; returns the values, `dims` its shape.
  std::vector<double> doubles(const std::string& name, size_t rank, std::vector<hsize_t>& dims) const {
    if (!f_.exists(name)) error(name, "missing dataset");
    h5::Handle ds(H5Dopen2(f_.id(), name.c_str(), H5P_DEFAULT));
    if (!ds.valid()) error(name, "is not a dataset");
    h5::Handle type(H5Dget_type(ds.id()));
    const H5T_class_t c = H5Tget_class(type.id());
    if (c != H5T_FLOAT && c != H5T_INTEGER) error(name, "should hold numbers");
    std::vector<double> v = f_.read_doubles(name, &dims);
    if (dims.size() != rank)
      error(name, "has rank " + std::to_string(dims.size()) + ", expected " + std::to_string(rank));
    for (size_t k = 0; k < v.size(); ++k)
      if (!std::isfinite(v[k])) error(name, "non-finite value at flat index " + std::to_string(k));
    return v;
  }
  std::vector<double> vector(const std::string& name) const {
    std::vector<hsize_t> dims;
    return doubles(name, 1, dims);
  }
  const h5::File& file() const { return f_; }

 private:
  const h5::File& f_;
};

}  // namespace

FfatModeMap read_ffat_mode(const h5::File& f, int index) {
  const FfatReader in(f);
  const std::string g = ffat_mode_group(index);
  if (!f.exists(g)) in.error(g, "missing group (no map for mode " + std::to_string(index) + ")");
  FfatModeMap m;
  m.theta = in.vector(g + "/theta");
  m.phi = in.vector(g + "/phi");
  m.radii = in.vector(g + "/radii");
  std::vector<hsize_t> dre, dim;
  const std::vector<double> re = in.doubles(g + "/psi_re", 3, dre);
  const std::vector<double> im = in.doubles(g + "/psi_im", 3, dim);
  const size_t nt = m.theta.size(), np = m.phi.size();
  auto shape = [](const std::vector<hsize_t>& d) {
    return "[" + std::to_string(d[0]) + ", " + std::to_string(d[1]) + ", " + std::to_string(d[2]) + "]";
  };
  if (dre[1] != nt || dre[2] != np)
    in.error(g + "/psi_re", "has shape " + shape(dre) + ", expected [M, ntheta, nphi] = [M, " + std::to_string(nt) +
                                ", " + std::to_string(np) + "] (the lengths of theta and phi)");
  if (dim != dre) in.error(g + "/psi_im", "has shape " + shape(dim) + ", psi_re has " + shape(dre));
  const long long terms = in.attr_int(g, "terms");
  if (terms != (long long)dre[0])
    in.error(FfatReader::attr_field(g, "terms"),
             std::to_string(terms) + " does not match psi_re's " + std::to_string(dre[0]) + " terms");
  m.psi.assign(dre[0], Eigen::MatrixXcd(Eigen::Index(nt), Eigen::Index(np)));
  for (size_t j = 0; j < dre[0]; ++j)
    for (size_t i = 0; i < nt; ++i)
      for (size_t l = 0; l < np; ++l) {
        const size_t k = (j * nt + i) * np + l;
        m.psi[j](Eigen::Index(i), Eigen::Index(l)) = {re[k], im[k]};
      }
  m.fit_residual = in.attr_double(g, "fit_residual");
  m.fit_condition = in.attr_double(g, "fit_condition");
  m.solve_seconds = in.attr_double(g, "solve_seconds");
  m.unknowns = in.attr_int(g, "unknowns");
  m.wavenumber = in.attr_double(g, "wavenumber");
  m.frequency_hz = f.has_attr(g, "frequency_hz") ? in.attr_double(g, "frequency_hz")
                                                  : std::numeric_limits<double>::quiet_NaN();
  if (f.has_attr(g, "interpolation")) {
    const std::string how = in.attr_string(g, "interpolation");
    if (how == "cubic") m.interpolation = FfatInterpolation::cubic;
    else if (how != "bilinear")
      in.error(FfatReader::attr_field(g, "interpolation"), "is '" + how + "', expected 'bilinear' or 'cubic'");
  }
  const std::string problem = mode_map_problem(m);
  if (!problem.empty()) in.error(g, problem);
  return m;
}

// ---------------------------------------------------------------------------------------------
// The file
// ---------------------------------------------------------------------------------------------

void write_ffat_file(const FfatMaps& maps, const std::string& path) {
  auto bug = [](const std::string& what) { throw std::logic_error("write_ffat_file: " + what); };
  if (!maps.center.allFinite()) bug("center is not finite");
  if (!(maps.bounding_radius > 0.0) || !std::isfinite(maps.bounding_radius)) bug("bounding_radius must be positive");
  if (!(maps.sound_speed > 0.0) || !(maps.air_density > 0.0)) bug("sound_speed and air_density must be positive");
  if (maps.time_convention != kTimeConvention) bug("time_convention must be '" + std::string(kTimeConvention) + "'");
  if (maps.modes.empty()) bug("no modes");
  if (maps.radiation_damping.size() != maps.modes.size()) bug("radiation_damping.size() != modes.size()");
  for (size_t i = 0; i < maps.modes.size(); ++i) {
    const FfatModeMap& m = maps.modes[i];
    if (!std::isfinite(maps.radiation_damping[i]) || maps.radiation_damping[i] < 0)
      bug("mode " + std::to_string(i) + ": radiation damping is not a finite value >= 0");
    if (std::isnan(m.frequency_hz)) bug("mode " + std::to_string(i) + ": frequency_hz is NaN");
    const std::string problem = mode_map_problem(m);
    if (!problem.empty()) bug("mode " + std::to_string(i) + ": " + problem);
    if (!(m.radii.front() > maps.bounding_radius))
      bug("mode " + std::to_string(i) + ": sample radius " + fmt("%.17g", m.radii.front()) +
          " is not outside the bounding sphere");
  }
  for (const auto& [key, value] : maps.provenance)
    if (kRootAttributes.count(key)) bug("provenance key '" + key + "' clashes with a schema attribute");

  write_atomically(path, [&](const std::string& tmp) {
    h5::File f = h5::File::create(tmp);
    f.set_attr("/", "schema", std::string(kSchema));
    f.set_attr("/", "schema_version", kSchemaVersion);
    f.set_attr("/", "created_by", maps.created_by.empty() ? std::string("shellsound " SHELLSOUND_VERSION) : maps.created_by);
    f.set_attr("/", "center", std::vector<double>{maps.center.x(), maps.center.y(), maps.center.z()});
    f.set_attr("/", "bounding_radius", maps.bounding_radius);
    f.set_attr("/", "sound_speed", maps.sound_speed);
    f.set_attr("/", "air_density", maps.air_density);
    f.set_attr("/", "time_convention", maps.time_convention);
    f.set_attr("/", "source_modes_sha256", maps.source_modes_sha256);
    f.set_attr("/", "code_version", maps.code_version);
    for (const auto& [key, value] : maps.provenance) f.set_attr("/", key, value);
    std::vector<double> frequencies;
    for (const FfatModeMap& m : maps.modes) frequencies.push_back(m.frequency_hz);
    f.write("/modes/frequencies", frequencies);
    f.write("/modes/radiation_damping", maps.radiation_damping);
    for (size_t i = 0; i < maps.modes.size(); ++i) write_ffat_mode(f, int(i), maps.modes[i]);
    f.flush();
  });
}

namespace {

herr_t collect_attribute_name(hid_t, const char* name, const H5A_info_t*, void* out) {
  static_cast<std::vector<std::string>*>(out)->push_back(name);
  return 0;
}

}  // namespace

FfatMaps read_ffat_file(const std::string& path) {
  const h5::File f = h5::File::open_read(path);  // missing, non-HDF5, truncated: InputError
  const FfatReader in(f);
  FfatMaps maps;

  // ---- identity ----
  if (!f.has_attr("/", "schema"))
    in.error("attribute 'schema' on /", "missing, so this is not a shellsound artifact", kForeign);
  const std::string schema = in.attr_string("/", "schema");
  if (schema != kSchema)
    in.error("attribute 'schema' on /", "is '" + schema + "', not '" + kSchema + "' (this is not an FFAT map file)",
             kForeign);
  const long long version = in.attr_int("/", "schema_version");
  if (version != kSchemaVersion)
    in.error("attribute 'schema_version' on /",
             "is " + std::to_string(version) + "; this shellsound reads version " + std::to_string(kSchemaVersion),
             version > kSchemaVersion ? "use the shellsound version that wrote the file, or " + std::string(kRecompute)
                                      : std::string(kRecompute));
  maps.created_by = in.attr_string("/", "created_by");
  maps.source_modes_sha256 = in.attr_string("/", "source_modes_sha256");
  maps.code_version = in.attr_string("/", "code_version");

  // ---- geometry and medium ----
  in.require_attr("/", "center");
  if (in.attr_class("/", "center") != H5T_FLOAT && in.attr_class("/", "center") != H5T_INTEGER)
    in.error("attribute 'center' on /", "should be 3 numbers");
  const std::vector<double> c = f.attr_doubles("/", "center");
  if (c.size() != 3 || !finite(c))
    in.error("attribute 'center' on /", "should be 3 finite numbers (x, y, z in metres), has " + std::to_string(c.size()));
  maps.center = Eigen::Vector3d(c[0], c[1], c[2]);
  maps.bounding_radius = in.attr_double("/", "bounding_radius");
  if (!(maps.bounding_radius > 0.0)) in.error("attribute 'bounding_radius' on /", "must be positive");
  maps.sound_speed = in.attr_double("/", "sound_speed");
  if (!(maps.sound_speed > 0.0)) in.error("attribute 'sound_speed' on /", "must be positive");
  maps.air_density = in.attr_double("/", "air_density");
  if (!(maps.air_density > 0.0)) in.error("attribute 'air_density' on /", "must be positive");
  maps.time_convention = in.attr_string("/", "time_convention");
  if (maps.time_convention != kTimeConvention)
    in.error("attribute 'time_convention' on /",
             "is '" + maps.time_convention + "'; shellsound's maps use '" + kTimeConvention + "'",
             "for exp(+i omega t) data conjugate psi and set the attribute, or " + std::string(kRecompute));

  // ---- provenance: every other root string attribute ----
  std::vector<std::string> names;
  hsize_t idx = 0;
  H5Aiterate2(f.id(), H5_INDEX_NAME, H5_ITER_INC, &idx, collect_attribute_name, &names);
  for (const std::string& name : names)
    if (!kRootAttributes.count(name) && in.attr_class("/", name) == H5T_STRING)
      maps.provenance[name] = f.attr_string("/", name);

  // ---- per-mode tables ----
  const std::vector<double> frequencies = in.vector("/modes/frequencies");
  maps.radiation_damping = in.vector("/modes/radiation_damping");
  const size_t r = frequencies.size();
  if (r == 0) in.error("/modes/frequencies", "is empty (no modes)");
  if (maps.radiation_damping.size() != r)
    in.error("/modes/radiation_damping", "has " + std::to_string(maps.radiation_damping.size()) +
                                             " entries, /modes/frequencies has " + std::to_string(r));
  for (size_t i = 0; i < r; ++i)
    if (maps.radiation_damping[i] < 0)
      in.error("/modes/radiation_damping", "entry " + std::to_string(i) + " is negative (radiation only removes energy)");
  if (!f.exists("/ffat")) in.error("/ffat", "missing group (no maps)");
  {
    h5::Handle g(H5Gopen2(f.id(), "/ffat", H5P_DEFAULT));
    H5G_info_t info;
    if (!g.valid() || H5Gget_info(g.id(), &info) < 0) in.error("/ffat", "is not a group");
    if (info.nlinks != r)
      in.error("/ffat", "holds " + std::to_string(info.nlinks) + " entries for " + std::to_string(r) +
                            " modes (expected /ffat/mode_00000 .. one per entry of /modes/frequencies)");
  }

  for (size_t i = 0; i < r; ++i) {
    FfatModeMap m = read_ffat_mode(f, int(i));
    const std::string g = ffat_mode_group(int(i));
    if (!(frequencies[i] > 0.0)) in.error("/modes/frequencies", "entry " + std::to_string(i) + " is not positive");
    if (!std::isnan(m.frequency_hz) && std::fabs(m.frequency_hz - frequencies[i]) > 1e-12 * frequencies[i])
      in.error(FfatReader::attr_field(g, "frequency_hz"),
               fmt("%.17g", m.frequency_hz) + " differs from /modes/frequencies[" + std::to_string(i) + "] = " +
                   fmt("%.17g", frequencies[i]));
    m.frequency_hz = frequencies[i];
    const double k = kTwoPi * m.frequency_hz / maps.sound_speed;
    if (std::fabs(m.wavenumber - k) > 1e-6 * k)
      in.error(FfatReader::attr_field(g, "wavenumber"),
               fmt("%.17g", m.wavenumber) + " is not 2*pi*f/c = " + fmt("%.17g", k) +
                   " (frequency and sound_speed of the file)");
    if (!(m.radii.front() > maps.bounding_radius))
      in.error(g + "/radii",
               "radius " + fmt("%.6g", m.radii.front()) + " m is not outside the bounding sphere (bounding_radius " +
                   fmt("%.6g", maps.bounding_radius) + " m); the expansion diverges there (docs/theory.md §2.2)");
    maps.modes.push_back(std::move(m));
  }
  return maps;
}

void require_ffat_source(const FfatMaps& maps, const std::string& modes_sha256, const std::string& ffat_path) {
  if (maps.source_modes_sha256 != modes_sha256)
    throw InputError(ffat_path + ": attribute 'source_modes_sha256' on /: the maps belong to another modal model (" +
                         maps.source_modes_sha256.substr(0, 12) + "..., this model is " + modes_sha256.substr(0, 12) +
                         "...)",
                     "recompute the maps for this model with `shellsound transfer`");
}

long long ffat_bytes(const FfatMaps& maps) {
  long long bytes = 0;
  for (const FfatModeMap& m : maps.modes)
    bytes += (long long)m.terms() * (long long)m.theta.size() * (long long)m.phi.size() * 16;
  return bytes;
}

std::string ffat_summary(const FfatMaps& maps) {
  std::ostringstream s;
  auto line = [&s](const std::string& key, const std::string& value) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "  %-20s ", key.c_str());
    s << buf << value << '\n';
  };
  const size_t r = maps.modes.size();
  line("center", fmt("(%.6g, ", maps.center.x()) + fmt("%.6g, ", maps.center.y()) + fmt("%.6g) m", maps.center.z()));
  line("bounding radius", fmt("%.6g m", maps.bounding_radius));
  line("medium", fmt("c = %.6g m/s, ", maps.sound_speed) + fmt("rho = %.6g kg/m^3", maps.air_density));
  line("time convention", maps.time_convention);
  if (r == 0) {
    line("modes", "0");
    return s.str();
  }
  double fmin = INFINITY, fmax = -INFINITY, res = 0, cond = 0, solve = 0;
  int mmin = 1 << 30, mmax = 0;
  size_t gmin = SIZE_MAX, gmax = 0;
  for (const FfatModeMap& m : maps.modes) {
    fmin = std::min(fmin, m.frequency_hz), fmax = std::max(fmax, m.frequency_hz);
    mmin = std::min(mmin, m.terms()), mmax = std::max(mmax, m.terms());
    gmin = std::min(gmin, m.theta.size() * m.phi.size()), gmax = std::max(gmax, m.theta.size() * m.phi.size());
    res = std::max(res, m.fit_residual), cond = std::max(cond, m.fit_condition);
    solve += m.solve_seconds;
  }
  line("modes", std::to_string(r) + ", " + fmt("%.6g", fmin) + " .. " + fmt("%.6g Hz", fmax));
  line("terms M", mmin == mmax ? std::to_string(mmin) : std::to_string(mmin) + " .. " + std::to_string(mmax));
  line("grid nodes", gmin == gmax ? std::to_string(gmin) : std::to_string(gmin) + " .. " + std::to_string(gmax));
  line("max fit residual", fmt("%.3e", res));
  line("max fit condition", fmt("%.3g", cond));
  line("solve time", fmt("%.4g s total", solve));
  const double bytes = double(ffat_bytes(maps));
  line("psi data", bytes < 1024.0 * 1024.0 ? fmt("%.4g KiB", bytes / 1024.0) : fmt("%.4g MiB", bytes / (1024.0 * 1024.0)));
  line("source_modes_sha256", maps.source_modes_sha256);
  line("code_version", maps.code_version);
  for (const auto& [key, value] : maps.provenance) line(key, value);
  const size_t shown = std::min<size_t>(r, 10);
  s << "  first " << shown << " of " << r << " modes:\n"
    << "    mode   frequency (Hz)   M   ntheta x nphi   radii (m)             residual   d_rad (1/s)\n";
  for (size_t i = 0; i < shown; ++i) {
    const FfatModeMap& m = maps.modes[i];
    char buf[160];
    std::snprintf(buf, sizeof buf, "    %4zu   %14.6g  %2d   %5zu x %-5zu   %8.4g .. %-8.4g  %9.2e   %.4g\n", i,
                  m.frequency_hz, m.terms(), m.theta.size(), m.phi.size(), m.radii.front(), m.radii.back(),
                  m.fit_residual, maps.radiation_damping[i]);
    s << buf;
  }
  return s.str();
}

}  // namespace shellsound::acoustics
