#include "synthesis/nonlinear/cubature.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <random>
#include <sstream>
#include <stdexcept>

#include "acoustics/source_hash.h"
#include "common/atomic_file.h"
#include "common/error.h"
#include "common/format.h"
#include "common/h5.h"
#include "common/log.h"
#include "synthesis/nonlinear/element_kernel.h"

namespace shellsound {

namespace {

constexpr const char* kSchema = "shellsound.cubature";
constexpr long long kSchemaVersion = 1;
constexpr const char* kRetrain = "retrain it with `shellsound cubature MODEL.modes.h5 -o FILE.cubature.h5`";
// /elements/type codes (docs/file-formats.md#cubatureh5-a-cubature-rule: 0 = triangle).
constexpr long long kTriangle = 0;
// Weights at or below this are dropped from the rule (docs/theory.md §6.3, step 4).
constexpr double kDropWeight = 1e-12;

// ---------------------------------------------------------------------------------------------
// Lawson–Hanson NNLS on the normal equations: min_{x ≥ 0} |A x − b|² given G = AᵀA and c = Aᵀb,
// warm-started from a feasible x that solves the least-squares problem on its positive set
// (true after the greedy step appends a column with weight 0). The gradient of ½|Ax − b|² is
// −w with w = c − G x; the passive set P gains the most positive w_j outside it, and the inner
// loop solves G_PP z = c_P, stepping back to the boundary when some z_i ≤ 0 (Lawson & Hanson
// 1974, ch. 23). Working on G costs O(|P|³) per solve instead of O(rT |P|²).
// ---------------------------------------------------------------------------------------------
void nnls_gram(const Eigen::MatrixXd& G, const Eigen::VectorXd& c, Eigen::VectorXd& x) {
  const int n = int(c.size());
  std::vector<char> passive(size_t(n), 0);
  for (int i = 0; i < n; ++i) passive[size_t(i)] = x[i] > 0;
  const double tol = 1e-12 * std::max(1e-300, c.cwiseAbs().maxCoeff());
  auto solve_passive = [&](Eigen::VectorXd& z) {
    std::vector<int> idx;
    for (int i = 0; i < n; ++i)
      if (passive[size_t(i)]) idx.push_back(i);
    const int m = int(idx.size());
    Eigen::MatrixXd Gpp(m, m);
    Eigen::VectorXd cp(m);
    for (int a = 0; a < m; ++a) {
      cp[a] = c[idx[size_t(a)]];
      for (int b = 0; b < m; ++b) Gpp(a, b) = G(idx[size_t(a)], idx[size_t(b)]);
    }
    const Eigen::VectorXd zp = Gpp.ldlt().solve(cp);
    z.setZero(n);
    for (int a = 0; a < m; ++a) z[idx[size_t(a)]] = zp[a];
  };
  Eigen::VectorXd z;
  for (int iter = 0; iter < 3 * n + 10; ++iter) {
    const Eigen::VectorXd w = c - G * x;
    int j = -1;
    double best = tol;
    for (int i = 0; i < n; ++i)
      if (!passive[size_t(i)] && w[i] > best) best = w[i], j = i;
    if (j < 0) break;
    passive[size_t(j)] = 1;
    for (int inner = 0; inner < 3 * n + 10; ++inner) {
      solve_passive(z);
      bool feasible = true;
      double alpha = 1.0;
      for (int i = 0; i < n; ++i)
        if (passive[size_t(i)] && !(z[i] > 0)) {
          feasible = false;
          const double a = x[i] / (x[i] - z[i]);
          if (a < alpha) alpha = a;
        }
      if (feasible) {
        x = z;
        break;
      }
      // Step from x towards z until the first weight reaches zero, and release it.
      x += alpha * (z - x);
      for (int i = 0; i < n; ++i)
        if (passive[size_t(i)] && x[i] <= 1e-15 * std::max(1.0, x.cwiseAbs().maxCoeff())) passive[size_t(i)] = 0, x[i] = 0;
    }
  }
}

// Writes a 1-D int64 dataset (h5::File writes integer data as 2-D matrices only).
void write_ints(h5::File& f, const std::string& name, const std::vector<long long>& v) {
  const hsize_t dims[1] = {hsize_t(v.size())};
  h5::Handle space(H5Screate_simple(1, dims, nullptr));
  h5::Handle lcpl(H5Pcreate(H5P_LINK_CREATE));
  H5Pset_create_intermediate_group(lcpl.id(), 1);
  h5::Handle ds(H5Dcreate2(f.id(), name.c_str(), H5T_STD_I64LE, space.id(), lcpl.id(), H5P_DEFAULT, H5P_DEFAULT));
  if (!ds.valid() || (!v.empty() && H5Dwrite(ds.id(), H5T_NATIVE_LLONG, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) < 0))
    throw std::runtime_error(f.path() + ": cannot write dataset " + name);
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Training poses (docs/theory.md §6.2) and the error metric (§6.4)
// ---------------------------------------------------------------------------------------------

namespace {
Eigen::MatrixXd sample_poses(const ReducedBasis& basis, int num_vertices, int count, double d_min, double d_max,
                             unsigned long long seed) {
  const int r = basis.dimension();
  double lambda1 = 0;
  for (int i = 0; i < r && lambda1 <= 0; ++i) lambda1 = basis.eigenvalues[i] > 0 ? basis.eigenvalues[i] : 0;
  if (!(lambda1 > 0)) throw InputError("reduced basis: no positive eigenvalue", "use a model with elastic modes");
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> normal(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  Eigen::MatrixXd Q(r, count);
  for (int t = 0; t < count; ++t)
    for (int i = 0; i < r; ++i) {
      const double lambda = basis.eigenvalues[i] > 0 ? basis.eigenvalues[i] : lambda1;
      // Each mode scaled by 1/ω_i: equal expected strain energy per mode.
      Q(i, t) = std::sqrt(lambda1) / (4.0 * std::sqrt(lambda)) * normal(rng);
    }
  const Eigen::MatrixXd disp = basis.U.topRows(3 * num_vertices) * Q;
  for (int t = 0; t < count; ++t) {
    double peak = 0;
    for (int v = 0; v < num_vertices; ++v) peak = std::max(peak, disp.col(t).segment<3>(3 * v).norm());
    // Stratified log-uniform peak deflection in [d_min, d_max].
    const double s = count > 1 ? (t + uniform(rng)) / count : 0.5;
    const double target = d_min * std::pow(d_max / d_min, s);
    Q.col(t) *= target / peak;
  }
  return Q;
}
}  // namespace

Eigen::MatrixXd sample_training_poses(const ModalModel& model, const ReducedBasis& basis, int count, double d_min,
                                      double d_max, unsigned long long seed) {
  return sample_poses(basis, model.mesh.num_vertices(), count, d_min, d_max, seed);
}

double cubature_error(const ReducedRemainder& exact, const ReducedRemainder& approx, const Eigen::MatrixXd& poses) {
  double sum = 0;
  Eigen::VectorXd f, g;
  for (int t = 0; t < poses.cols(); ++t) {
    const Eigen::VectorXd q = poses.col(t);
    exact.evaluate(q, &f);
    approx.evaluate(q, &g);
    sum += (f - g).squaredNorm() / f.squaredNorm();
  }
  return std::sqrt(sum / double(poses.cols()));
}

// ---------------------------------------------------------------------------------------------
// Greedy NNLS selection (docs/theory.md §6.3)
// ---------------------------------------------------------------------------------------------

CubatureRule train_cubature(const ModalModel& model, const ReducedBasis& basis, const CubatureOptions& o,
                            CubatureReport* report) {
  if (!(o.tolerance > 0) || !(o.tolerance < 1))
    throw InputError("--tolerance " + fmt("%g", o.tolerance) + ": must be in (0, 1)", "e.g. --tolerance 0.05");
  if (o.max_points < 1) throw InputError("--max-points must be at least 1", "e.g. --max-points 800");
  if (o.poses < 2 || o.holdout_poses < 1 || o.candidates < 1)
    throw InputError("--poses must be >= 2, --holdout-poses and --candidates >= 1", "use the defaults (200, 50, 100)");
  if (!(o.deflection_min > 0) || !(o.deflection_max >= o.deflection_min))
    throw InputError("deflection range [" + fmt("%g", o.deflection_min) + ", " + fmt("%g", o.deflection_max) +
                         "] h is not 0 < min <= max",
                     "e.g. --deflection 0.1 3");
  CubatureReport rep;
  const double t_start = wall_seconds();
  const double h = model.material.thickness;
  const int r = basis.dimension(), T = o.poses;
  const ShellRemainderKernel kernel(model);
  const int num_elements = kernel.num_elements();
  const auto exact = make_exact_remainder(model, basis);

  // ---- training poses and their exact remainder forces f_t ----
  const Eigen::MatrixXd Q = sample_training_poses(model, basis, T, o.deflection_min * h, o.deflection_max * h, o.seed);
  const Eigen::MatrixXd Udisp = basis.U * Q;  // full displacement of every pose (columns)
  Eigen::MatrixXd F(r, T);
  Eigen::VectorXd inv_norm(T);
  {
    Progress progress("exact remainder on training poses", T);
    Eigen::VectorXd f;
    for (int t = 0; t < T; ++t) {
      exact->evaluate(Q.col(t), &f);
      const double n = f.norm();
      if (!(n > 0) || !std::isfinite(n))
        throw NumericalError("cubature training: the remainder force of pose " + std::to_string(t) + " is " +
                             fmt("%g", n));
      F.col(t) = f;
      inv_norm[t] = 1.0 / n;
      if (o.progress) progress.update(t + 1);
    }
  }
  // b̂ = [f_1/|f_1|; …; f_T/|f_T|], |b̂|² = T.
  Eigen::VectorXd b(Eigen::Index(r) * T);
  for (int t = 0; t < T; ++t) b.segment(Eigen::Index(t) * r, r) = F.col(t) * inv_norm[t];
  const double b_norm = b.norm();
  const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> Urow = basis.U;
  rep.pose_seconds = wall_seconds() - t_start;

  // Column a_e = [U_eᵀ ρ_e(q_1)/|f_1|; …], computed on demand from the poses' displacements.
  auto column = [&](int e, Eigen::VectorXd& a) {
    const std::array<int, 21>& dofs = kernel.element_dofs(e);
    int used[21], n = 0;
    for (int i = 0; i < 21; ++i)
      if (dofs[size_t(i)] >= 0) used[n++] = i;
    Eigen::MatrixXd R(n, T);
    double u[21], rho[21];
    for (int t = 0; t < T; ++t) {
      for (int i = 0; i < 21; ++i) u[i] = dofs[size_t(i)] >= 0 ? Udisp(dofs[size_t(i)], t) : 0.0;
      ShellRemainderKernel::remainder(kernel.rest(e), u, rho);
      for (int j = 0; j < n; ++j) R(j, t) = rho[used[j]] * inv_norm[t];
    }
    Eigen::MatrixXd Ue(n, r);
    for (int j = 0; j < n; ++j) Ue.row(j) = Urow.row(dofs[size_t(used[j])]);
    a.resize(Eigen::Index(r) * T);
    Eigen::Map<Eigen::MatrixXd>(a.data(), r, T).noalias() = Ue.transpose() * R;
  };

  // ---- greedy selection ----
  const double t_select = wall_seconds();
  std::mt19937_64 rng(o.seed ^ 0x9e3779b97f4a7c15ULL);
  std::vector<int> unused(static_cast<size_t>(num_elements));
  std::iota(unused.begin(), unused.end(), 0);
  std::vector<int> selected;
  int capacity = std::min(num_elements, o.max_points + 16);
  Eigen::MatrixXd A(b.size(), capacity), G(capacity, capacity);
  Eigen::VectorXd c(capacity), x = Eigen::VectorXd::Zero(capacity), residual = b, a, best_a;
  double error = 1.0;
  int nonzero = 0, failed_draws = 0;
  CubatureRule rule;
  Progress progress("greedy cubature points", o.max_points);
  const int max_steps = std::min(num_elements, 2 * o.max_points + 100);
  for (;;) {
    if (error <= o.tolerance) { rep.stop_reason = "tolerance"; break; }
    if (nonzero >= o.max_points) { rep.stop_reason = "point budget"; break; }
    if (unused.empty() || int(selected.size()) >= max_steps) { rep.stop_reason = "candidates exhausted"; break; }
    // Random candidate set C of unused elements (partial Fisher–Yates draw).
    const int nc = std::min<int>(o.candidates, int(unused.size()));
    int best = -1;
    double best_score = 0;
    for (int k = 0; k < nc; ++k) {
      std::uniform_int_distribution<size_t> pick(size_t(k), unused.size() - 1);
      std::swap(unused[size_t(k)], unused[pick(rng)]);
      column(unused[size_t(k)], a);
      const double an = a.norm();
      if (!(an > 0)) continue;
      // Normalized correlation with the residual (the |r| factor is common to all candidates).
      const double score = a.dot(residual) / an;
      if (score > best_score) best_score = score, best = k, best_a = a;
    }
    if (best < 0) {
      if (++failed_draws >= 5) { rep.stop_reason = "no candidate improves"; break; }
      continue;
    }
    failed_draws = 0;
    const int e = unused[size_t(best)];
    unused[size_t(best)] = unused.back();
    unused.pop_back();
    const int n = int(selected.size());
    if (n == capacity) {  // grow storage (rare: the NNLS zeroed many weights)
      capacity = std::min(num_elements, 2 * capacity);
      A.conservativeResize(Eigen::NoChange, capacity);
      G.conservativeResize(capacity, capacity);
      c.conservativeResize(capacity);
      x.conservativeResize(capacity);
      x.tail(capacity - n).setZero();
    }
    selected.push_back(e);
    A.col(n) = best_a;
    const Eigen::VectorXd g = A.leftCols(n + 1).transpose() * best_a;
    G.block(n, 0, 1, n + 1) = g.transpose();
    G.block(0, n, n + 1, 1) = g;
    c[n] = best_a.dot(b);
    x[n] = 0;
    Eigen::VectorXd xs = x.head(n + 1);
    nnls_gram(G.topLeftCorner(n + 1, n + 1), c.head(n + 1), xs);
    x.head(n + 1) = xs;
    residual = b - A.leftCols(n + 1) * xs;
    error = residual.norm() / b_norm;
    nonzero = int((xs.array() > kDropWeight).count());
    rule.history_points.push_back(nonzero);
    rule.history_error.push_back(error);
    if (o.progress) progress.update(std::min(nonzero, o.max_points));
  }
  rep.greedy_steps = int(selected.size());
  // Keep the positive weights; the training error is recomputed for exactly the rule kept.
  Eigen::VectorXd kept = Eigen::VectorXd::Zero(b.size());
  for (size_t k = 0; k < selected.size(); ++k)
    if (x[Eigen::Index(k)] > kDropWeight) {
      rule.elements.push_back(selected[k]);
      rule.weights.push_back(x[Eigen::Index(k)]);
      kept += x[Eigen::Index(k)] * A.col(Eigen::Index(k));
    }
  rule.training_error = (b - kept).norm() / b_norm;
  rep.selection_seconds = wall_seconds() - t_select;
  A.resize(0, 0);

  rule.num_modes = r;
  rule.mode_index = basis.mode_index;
  rule.deflection_min = o.deflection_min * h;
  rule.deflection_max = o.deflection_max * h;
  rule.thickness = h;
  rule.poses = T;
  rule.holdout_poses = o.holdout_poses;
  rule.candidates = o.candidates;
  rule.tolerance = o.tolerance;
  rule.max_points = o.max_points;
  rule.seed = o.seed;
  rule.source_modes_sha256 = source_modes_sha256(model);
  rule.code_version = SHELLSOUND_VERSION;
  rule.created_by = std::string("shellsound ") + SHELLSOUND_VERSION + " cubature";

  // ---- held-out poses: the training magnitude and twice it, other random draws ----
  const double t_hold = wall_seconds();
  if (!rule.elements.empty()) {
    const auto cubature = make_cubature_remainder(model, basis, rule);
    const Eigen::MatrixXd H1 = sample_training_poses(model, basis, o.holdout_poses, rule.deflection_min,
                                                     rule.deflection_max, o.seed + 1000003ULL);
    const Eigen::MatrixXd H2 = sample_training_poses(model, basis, o.holdout_poses, 2 * rule.deflection_min,
                                                     2 * rule.deflection_max, o.seed + 2000003ULL);
    rule.holdout_error = cubature_error(*exact, *cubature, H1);
    rule.holdout_error_2x = cubature_error(*exact, *cubature, H2);
  } else {
    rule.holdout_error = rule.holdout_error_2x = 1.0;
  }
  rep.holdout_seconds = wall_seconds() - t_hold;
  rule.training_seconds = wall_seconds() - t_start;
  if (report) *report = rep;
  return rule;
}

// ---------------------------------------------------------------------------------------------
// The file
// ---------------------------------------------------------------------------------------------

namespace {

// What is wrong with the rule's own fields, as "field: problem", or "".
std::string rule_problem(const CubatureRule& r) {
  if (r.elements.empty()) return "/elements/index: no points";
  if (r.weights.size() != r.elements.size())
    return "/elements/weight: " + std::to_string(r.weights.size()) + " weights for " +
           std::to_string(r.elements.size()) + " elements";
  for (size_t p = 0; p < r.elements.size(); ++p) {
    if (r.elements[p] < 0) return "/elements/index: entry " + std::to_string(p) + " is negative";
    if (!std::isfinite(r.weights[p]) || r.weights[p] < 0)
      return "/elements/weight: entry " + std::to_string(p) + " is " + fmt("%g", r.weights[p]) +
             " (weights must be finite and >= 0)";
  }
  std::vector<int> sorted = r.elements;
  std::sort(sorted.begin(), sorted.end());
  if (std::adjacent_find(sorted.begin(), sorted.end()) != sorted.end())
    return "/elements/index: element " + std::to_string(*std::adjacent_find(sorted.begin(), sorted.end())) +
           " appears twice";
  if (r.num_modes < 1) return "attribute 'num_modes': must be >= 1";
  if (int(r.mode_index.size()) != r.num_modes)
    return "/basis/mode_index: " + std::to_string(r.mode_index.size()) + " entries for num_modes = " +
           std::to_string(r.num_modes);
  for (double v : {r.training_error, r.holdout_error, r.holdout_error_2x, r.deflection_min, r.deflection_max, r.thickness})
    if (!std::isfinite(v) || v < 0) return "error or magnitude attributes: a value is negative or not finite";
  if (r.history_points.size() != r.history_error.size()) return "/training: history lengths differ";
  return "";
}

}  // namespace

void write_cubature(const CubatureRule& rule, const std::string& path) {
  const std::string problem = rule_problem(rule);
  if (!problem.empty()) throw std::logic_error("write_cubature: " + problem);
  write_atomically(path, [&](const std::string& tmp) {
    h5::File f = h5::File::create(tmp);
    f.set_attr("/", "schema", std::string(kSchema));
    f.set_attr("/", "schema_version", kSchemaVersion);
    f.set_attr("/", "created_by", rule.created_by.empty() ? std::string("shellsound " SHELLSOUND_VERSION) : rule.created_by);
    f.set_attr("/", "source_modes_sha256", rule.source_modes_sha256);
    f.set_attr("/", "code_version", rule.code_version.empty() ? std::string(SHELLSOUND_VERSION) : rule.code_version);
    f.set_attr("/", "num_modes", (long long)rule.num_modes);
    f.set_attr("/", "derivative_source_modes", (long long)rule.derivative_source_modes);
    f.set_attr("/", "error_metric",
               std::string("docs/theory.md §6.4: sqrt(mean over poses of |f - f_cubature|^2 / |f|^2), f the reduced "
                           "nonlinear remainder force"));
    f.set_attr("/", "training_error", rule.training_error);
    f.set_attr("/", "holdout_error", rule.holdout_error);
    f.set_attr("/", "holdout_error_2x", rule.holdout_error_2x);
    f.set_attr("/", "training_deflection_min", rule.deflection_min);
    f.set_attr("/", "training_deflection_max", rule.deflection_max);
    f.set_attr("/", "thickness", rule.thickness);
    f.set_attr("/", "poses", (long long)rule.poses);
    f.set_attr("/", "holdout_poses", (long long)rule.holdout_poses);
    f.set_attr("/", "candidates", (long long)rule.candidates);
    f.set_attr("/", "tolerance", rule.tolerance);
    f.set_attr("/", "max_points", (long long)rule.max_points);
    f.set_attr("/", "seed", (long long)rule.seed);
    f.set_attr("/", "training_seconds", rule.training_seconds);
    f.create_group("/elements");
    std::vector<long long> type(rule.elements.size(), kTriangle), index(rule.elements.begin(), rule.elements.end());
    write_ints(f, "/elements/type", type);
    f.set_attr("/elements/type", "codes", std::string("0 = triangle (membrane + mid-edge bending, 21 dofs)"));
    write_ints(f, "/elements/index", index);
    f.write("/elements/weight", rule.weights);
    write_ints(f, "/basis/mode_index", std::vector<long long>(rule.mode_index.begin(), rule.mode_index.end()));
    f.create_group("/training");
    write_ints(f, "/training/history_points",
               std::vector<long long>(rule.history_points.begin(), rule.history_points.end()));
    f.write("/training/history_error", rule.history_error);
    f.flush();
  });
}

CubatureRule read_cubature(const std::string& path) {
  const h5::File f = h5::File::open_read(path);  // missing, not HDF5, truncated: InputError
  auto error = [&](const std::string& field, const std::string& problem, const std::string& fix = kRetrain) {
    throw InputError(path + ": " + field + ": " + problem, fix);
  };
  auto attr_double = [&](const char* name) {
    if (!f.has_attr("/", name)) error(std::string("attribute '") + name + "' on /", "missing");
    const std::vector<double> v = f.attr_doubles("/", name);
    if (v.size() != 1 || !std::isfinite(v[0])) error(std::string("attribute '") + name + "' on /", "not a finite scalar");
    return v[0];
  };
  auto attr_int = [&](const char* name) {
    if (!f.has_attr("/", name)) error(std::string("attribute '") + name + "' on /", "missing");
    return f.attr_int("/", name);
  };
  auto attr_string = [&](const char* name) {
    if (!f.has_attr("/", name)) error(std::string("attribute '") + name + "' on /", "missing");
    return f.attr_string("/", name);
  };
  auto ints = [&](const std::string& name) {
    if (!f.exists(name)) error(name, "missing dataset");
    std::vector<hsize_t> shape;
    std::vector<long long> v = f.read_ints(name, &shape);
    if (shape.size() != 1) error(name, "has rank " + std::to_string(shape.size()) + ", expected 1");
    return v;
  };
  auto doubles = [&](const std::string& name) {
    if (!f.exists(name)) error(name, "missing dataset");
    std::vector<hsize_t> shape;
    std::vector<double> v = f.read_doubles(name, &shape);
    if (shape.size() != 1) error(name, "has rank " + std::to_string(shape.size()) + ", expected 1");
    return v;
  };
  if (!f.has_attr("/", "schema"))
    error("attribute 'schema' on /", "missing, so this is not a shellsound artifact",
          "pass a *.cubature.h5 file written by `shellsound cubature`");
  const std::string schema = f.attr_string("/", "schema");
  if (schema != kSchema)
    error("attribute 'schema' on /", "is '" + schema + "', not '" + kSchema + "' (this is not a cubature file)",
          "pass a *.cubature.h5 file written by `shellsound cubature`");
  const long long version = attr_int("schema_version");
  if (version != kSchemaVersion)
    error("attribute 'schema_version' on /",
          "is " + std::to_string(version) + "; this shellsound reads version " + std::to_string(kSchemaVersion));
  CubatureRule r;
  r.created_by = attr_string("created_by");
  r.source_modes_sha256 = attr_string("source_modes_sha256");
  r.code_version = attr_string("code_version");
  r.num_modes = int(attr_int("num_modes"));
  // Optional (files before modal derivatives have none): 0, a basis of modes alone.
  r.derivative_source_modes = f.has_attr("/", "derivative_source_modes") ? int(attr_int("derivative_source_modes")) : 0;
  r.training_error = attr_double("training_error");
  r.holdout_error = attr_double("holdout_error");
  r.holdout_error_2x = attr_double("holdout_error_2x");
  r.deflection_min = attr_double("training_deflection_min");
  r.deflection_max = attr_double("training_deflection_max");
  r.thickness = attr_double("thickness");
  r.poses = int(attr_int("poses"));
  r.holdout_poses = int(attr_int("holdout_poses"));
  r.candidates = int(attr_int("candidates"));
  r.tolerance = attr_double("tolerance");
  r.max_points = int(attr_int("max_points"));
  r.seed = (unsigned long long)attr_int("seed");
  r.training_seconds = attr_double("training_seconds");
  const std::vector<long long> type = ints("/elements/type"), index = ints("/elements/index");
  r.weights = doubles("/elements/weight");
  if (type.size() != index.size())
    error("/elements/type", std::to_string(type.size()) + " entries, /elements/index has " + std::to_string(index.size()));
  for (size_t p = 0; p < type.size(); ++p)
    if (type[p] != kTriangle)
      error("/elements/type", "entry " + std::to_string(p) + " is " + std::to_string(type[p]) +
                                  "; this shellsound evaluates triangle elements (code 0) only");
  for (long long e : index) {
    if (e < 0 || e > (1LL << 31) - 1) error("/elements/index", "element " + std::to_string(e) + " is out of range");
    r.elements.push_back(int(e));
  }
  for (long long m : ints("/basis/mode_index")) r.mode_index.push_back(int(m));
  for (long long n : ints("/training/history_points")) r.history_points.push_back(int(n));
  r.history_error = doubles("/training/history_error");
  const std::string problem = rule_problem(r);
  if (!problem.empty()) {
    const size_t colon = problem.find(": ");
    error(problem.substr(0, colon), problem.substr(colon + 2));
  }
  return r;
}

CubatureRule read_cubature(const std::string& path, const ModalModel& model) {
  CubatureRule r = read_cubature(path);
  const std::string sha = source_modes_sha256(model);
  if (r.source_modes_sha256 != sha)
    throw InputError(path + ": attribute 'source_modes_sha256' on /: the cubature belongs to another modal model (" +
                         r.source_modes_sha256.substr(0, 12) + "..., this model is " + sha.substr(0, 12) + "...)",
                     "train a cubature for this model with `shellsound cubature MODEL.modes.h5 -o FILE.cubature.h5`");
  const int T = model.mesh.num_triangles();
  for (size_t p = 0; p < r.elements.size(); ++p)
    if (r.elements[p] >= T)
      throw InputError(path + ": /elements/index: entry " + std::to_string(p) + " is element " +
                           std::to_string(r.elements[p]) + ", out of range: the model has " + std::to_string(T) + " elements",
                       kRetrain);
  for (size_t j = 0; j < r.mode_index.size(); ++j)
    if (r.mode_index[j] < -1 || r.mode_index[j] >= model.num_modes())
      throw InputError(path + ": /basis/mode_index: entry " + std::to_string(j) + " is mode " +
                           std::to_string(r.mode_index[j]) + ", but the model has " +
                           std::to_string(model.num_modes()) + " modes",
                       kRetrain);
  return r;
}

std::string cubature_summary(const CubatureRule& r) {
  std::ostringstream s;
  auto line = [&s](const std::string& key, const std::string& value) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "  %-20s ", key.c_str());
    s << buf << value << '\n';
  };
  double wsum = 0;
  for (double w : r.weights) wsum += w;
  line("points", std::to_string(r.num_points()) + " triangles, weights sum " + fmt("%.6g", wsum));
  {
    int modes = 0;
    for (int j : r.mode_index) modes += j >= 0;
    line("basis", std::to_string(modes) + " modes" +
                      (r.num_modes > modes ? " + " + std::to_string(r.num_modes - modes) +
                                                 " modal derivatives (of the first " +
                                                 std::to_string(r.derivative_source_modes) + " modes)"
                                           : std::string()));
  }
  line("training error", fmt("%.4f", r.training_error) + " (tolerance " + fmt("%g", r.tolerance) + ", budget " +
                             std::to_string(r.max_points) + " points)");
  line("held-out error", fmt("%.4f", r.holdout_error) + " at the training magnitude, " +
                             fmt("%.4f", r.holdout_error_2x) + " at twice it");
  line("training poses", std::to_string(r.poses) + ", peak deflection " + fmt("%.3g", r.deflection_min) + " .. " +
                             fmt("%.3g m", r.deflection_max) + " (" + fmt("%.3g", r.deflection_min / r.thickness) +
                             " .. " + fmt("%.3g h", r.deflection_max / r.thickness) + ")");
  line("held-out poses", std::to_string(r.holdout_poses) + " per magnitude");
  line("training time", fmt("%.1f s", r.training_seconds));
  line("source_modes_sha256", r.source_modes_sha256);
  line("code_version", r.code_version);
  return s.str();
}

}  // namespace shellsound
