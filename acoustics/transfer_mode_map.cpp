// One solution of a band's solve to its FFAT map (transfer_internal.h): the outgoing expansion
// of the field, the fit's radii and terms, the angular grid.
#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <complex>
#include <memory>
#include <string>
#include <vector>

#include "acoustics/ffat_fit.h"
#include "acoustics/spherical_functions.h"
#include "acoustics/transfer_internal.h"
#include "common/log.h"

namespace shellsound::acoustics::transfer_detail {

namespace {

using cplx = std::complex<double>;

// The most FFAT terms a map may hold (multipole sampling: the expansion's highest degree + 1).
constexpr int kMaxFfatTerms = 16;

std::vector<double> geometric_radii(double r0, double r1, int n) {
  std::vector<double> r(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) r[size_t(i)] = n == 1 ? r0 : r0 * std::pow(r1 / r0, double(i) / (n - 1));
  return r;
}

// Samples p(R_i, direction d) [nR, D] at center + R_i d.
Eigen::MatrixXcd sample_pressure(const HelmholtzPmlSolver& solver, int index, const Eigen::Vector3d& center,
                                 const std::vector<double>& radii, const std::vector<Eigen::Vector3d>& directions) {
  std::vector<Eigen::Vector3d> points;
  points.reserve(radii.size() * directions.size());
  for (double r : radii)
    for (const auto& d : directions) points.push_back(center + r * d);
  const std::vector<cplx> p = solver.pressure(index, points);
  Eigen::MatrixXcd samples(Eigen::Index(radii.size()), Eigen::Index(directions.size()));
  for (size_t i = 0; i < radii.size(); ++i)
    for (size_t d = 0; d < directions.size(); ++d) samples(Eigen::Index(i), Eigen::Index(d)) = p[i * directions.size() + d];
  return samples;
}

// M by leave-one-radius-out prediction: for each M, fit without radius i and predict it; the
// largest relative misfit over i measures what M costs in extrapolation, not only in residual.
// The smallest M within 1.2× of the best such error wins.
FfatFit choose_terms_and_fit(double k, const std::vector<double>& radii, const Eigen::MatrixXcd& samples,
                             const TransferPreset& preset, int max_terms, int* terms_out,
                             double* loo_out = nullptr) {
  const int nr = int(radii.size());
  const int m_max = std::min(max_terms, nr - 2);
  const std::vector<double> loo =
      m_max >= 1 ? ffat_leave_one_out_misfits(k, radii, samples, m_max) : std::vector<double>{0.0};
  const double best = *std::min_element(loo.begin(), loo.end());
  int m = 1;
  while (m < m_max && loo[size_t(m - 1)] > std::max(1.2 * best, 0.1 * preset.fit_tolerance)) ++m;
  *terms_out = std::max(m, 1);
  if (loo_out) *loo_out = loo[size_t(*terms_out - 1)];
  return fit_ffat(k, radii, samples, *terms_out);
}

// Multipole sampling: the solution's outgoing expansion on R_s = projection_radius·a.
std::unique_ptr<OutgoingExpansion> expand_outgoing(const HelmholtzPmlSolver& solver, int index, double omega,
                                                   double k, const MapSetting& setting) {
  const TransferPreset& P = setting.options.preset;
  const double a = setting.radiator.bounding_radius;
  const int degree = setting.degree;
  std::unique_ptr<OutgoingExpansion> expansion;
  // Degrees above n_max alias into the lower ones in the projection, the radiating ones
  // included, so n_max grows while the two highest degrees hold more than the floor and
  // still fall. A weakly radiating mode's field at R_s is mostly evanescent and of high
  // degree (the can at 1574 Hz: a quarter of it in degrees 12–14, 2.5e-2 still at 18); past
  // that its degrees level off at the FEM solution's error there (3e-3 per degree from
  // degree 27 to 48), which more degrees would only copy.
  int n_max = std::min(degree + int(std::ceil(1.5 * k * a)) + 6, kMaxExpansionDegree);
  for (double previous_tail = HUGE_VAL;;) {
    auto grown = std::make_unique<OutgoingExpansion>(solver, index, setting.radiator.center, P.projection_radius * a,
                                                     k, n_max, P.expansion_floor, setting.resolved_degree);
    if (expansion && grown->tail_fraction() > 0.5 * previous_tail) break;  // levelled off: keep the smaller
    expansion = std::move(grown);
    previous_tail = expansion->tail_fraction();
    if (previous_tail <= P.expansion_floor || n_max == kMaxExpansionDegree) break;
    n_max = std::min(n_max + 8, kMaxExpansionDegree);
  }
  if (expansion->tail_fraction() > P.expansion_floor)
    spdlog::info("mode at {:.1f} Hz: its outgoing expansion at {:.3g} m levels off at {:.1e} in degrees {}-{} (floor "
                 "{:.0e}: the FEM solution's error there, or a near field finer than the expansion); the map "
                 "holds what it resolves",
                 omega / (2 * M_PI), P.projection_radius * a, expansion->tail_fraction(),
                 expansion->max_degree() - 1, expansion->max_degree(), P.expansion_floor);
  return expansion;
}

// Multipole sampling: the radii and the most terms the expanded field needs, from the preset's
// (see map_solution).
void fit_radii_to_the_field(const OutgoingExpansion& expansion, double omega, double k, double r_outer,
                            const MapSetting& setting, int* max_terms_io, std::vector<double>* radii_io) {
  const TransferPreset& P = setting.options.preset;
  const TransferOptions& options = setting.options;
  const double a = setting.radiator.bounding_radius;
  int& max_terms = *max_terms_io;
  std::vector<double>& radii = *radii_io;
  // A forced M holds degrees < M exactly and none above: the map starts where the expanded
  // field's degrees ≥ M are below the fit tolerance, as a chosen M's does past its terms.
  bool extend = options.terms > 0 && (options.terms + 1 > int(radii.size()) ||
                                      expansion.share_from_degree(options.terms, P.sample_inner * a) > P.fit_tolerance);
  if (options.terms == 0) {
    int preset_terms = 0;
    double loo = 0;
    choose_terms_and_fit(k, radii, expansion.pressure(radii, setting.held_out), P, P.max_terms, &preset_terms, &loo);
    extend = loo > P.fit_tolerance;
    if (extend) {
      max_terms = std::clamp(expansion.highest_degree() + 1, P.max_terms, kMaxFfatTerms);
      spdlog::debug("mode at {:.1f} Hz: {} terms predict a left-out radius to {:.1e} only (tolerance {:.0e}); up "
                    "to {} terms (expansion degree {})",
                    omega / (2 * M_PI), preset_terms, loo, P.fit_tolerance, max_terms,
                    expansion.highest_degree());
    }
  }
  if (extend) {
    double r_inner = P.sample_inner * a;
    while (expansion.share_from_degree(max_terms, r_inner) > P.fit_tolerance && r_inner < 0.5 * r_outer)
      r_inner *= 1.05;
    if (r_inner > P.sample_inner * a)
      spdlog::info("mode at {:.1f} Hz: its near field holds degrees up to {} at {:.3g} m; its map starts at "
                   "{:.3g} m ({:.2f} a), where {} terms hold it to {:.0e}",
                   omega / (2 * M_PI), expansion.highest_degree(), P.sample_inner * a, r_inner, r_inner / a,
                   max_terms, P.fit_tolerance);
    // A forced M needs M + 1 radii; a chosen one M + 2 (leave-one-out keeps M + 1).
    const int needed = options.terms > 0 ? max_terms + 1 : max_terms + 2;
    radii = geometric_radii(r_inner, r_outer, std::max(needed, int(radii.size())));
  }
}

// The map itself: the FFAT fit on an angular grid θ × φ of samples of the expansion (multipole
// sampling) or of the FEM solution, its Ψ1 checked against a direct fit in the held-out
// directions.
void fit_on_angular_grids(const HelmholtzPmlSolver& solver, int index, const OutgoingExpansion* expansion,
                          double omega, double k, const std::vector<double>& radii, int max_terms,
                          const Eigen::MatrixXcd& held_samples, const MapSetting& setting, ModeTransfer* out_ptr) {
  const TransferPreset& P = setting.options.preset;
  const TransferOptions& options = setting.options;
  const bool multipole = P.sampling == "multipole";
  const std::vector<Eigen::Vector3d>& held_out = setting.held_out;
  const int degree = setting.degree;
  // Angular grid: start from the data's degree (≈ 4 nodes per angular wavelength in θ), double
  // until the held-out error is met.
  int ntheta = std::max(9, 2 * (degree + 2) + 1);
  ModeTransfer& out = *out_ptr;
  FfatModeMap& map = out.map;
  std::vector<std::complex<double>> exact_psi1(held_out.size());  // Ψ1 fitted directly there
  for (int refinement = 0;; ++refinement) {
    const double t_grid = wall_seconds();
    const int nphi = 2 * (ntheta - 1);
    const std::vector<double> theta = ffat_theta_grid(ntheta), phi = ffat_phi_grid(nphi);
    const Eigen::MatrixXcd samples =
        multipole ? expansion->pressure_on_grid(radii, theta, phi)
                  : sample_pressure(solver, index, setting.radiator.center, radii, ffat_grid_directions(ntheta, nphi));
    const double t_sampled = wall_seconds();
    int terms = options.terms;
    const FfatFit fit =
        terms > 0 ? fit_ffat(k, radii, samples, terms) : choose_terms_and_fit(k, radii, samples, P, max_terms, &terms);
    map.frequency_hz = omega / (2 * M_PI);
    map.wavenumber = k;
    map.theta = theta;
    map.phi = phi;
    map.radii = radii;
    map.psi.assign(size_t(terms), Eigen::MatrixXcd(ntheta, nphi));
    for (int j = 0; j < terms; ++j)
      for (int t = 0; t < ntheta; ++t)
        for (int f = 0; f < nphi; ++f) map.psi[size_t(j)](t, f) = fit.psi(j, t * nphi + f);
    map.fit_residual = fit.relative_residual;
    map.fit_condition = fit.condition;
    map.unknowns = out.stats.unknowns;
    out.extra_term = terms >= 2 ? extra_term_contribution(fit, k, radii, samples) : 0.0;

    const FfatFit direct = fit_ffat(k, radii, held_samples, terms);
    double err = 0, scale = 0;
    for (size_t d = 0; d < held_out.size(); ++d) {
      const auto [theta_d, phi_d] = direction_angles(held_out[d]);
      exact_psi1[d] = direct.psi(0, Eigen::Index(d));
      err = std::max(err, std::abs(map.psi_at(1, theta_d, phi_d) - direct.psi(0, Eigen::Index(d))));
      scale = std::max(scale, std::abs(direct.psi(0, Eigen::Index(d))));
    }
    out.angular_error = scale > 0 ? err / scale : 0;
    spdlog::debug("mode at {:.1f} Hz: grid {}x{}: sampled in {:.1f} s, fitted and checked in {:.1f} s", omega / (2 * M_PI),
                  ntheta, nphi, t_sampled - t_grid, wall_seconds() - t_sampled);
    if (out.angular_error <= P.angular_tolerance || refinement >= P.max_grid_refinements) break;
    ntheta = 2 * ntheta - 1;
  }
  if (out.angular_error > P.angular_tolerance)
    spdlog::warn("mode at {:.1f} Hz: held-out angular interpolation error {:.2e} above the preset's {:.1e} after {} "
                 "grid refinements",
                 map.frequency_hz, out.angular_error, P.angular_tolerance, P.max_grid_refinements);
  // What is stored: the compact map, bicubic on a subgrid in 32-bit floats (docs/theory.md §2.5).
  if (P.compact_tolerance > 0) {
    const size_t fine_nodes = map.theta.size() * map.phi.size();
    out.compact_error = make_compact(&map, held_out, exact_psi1, P.compact_tolerance);
    spdlog::debug("mode at {:.1f} Hz: compact map {}x{} (of {} nodes), bicubic, float32: within {:.1e}",
                  map.frequency_hz, map.theta.size(), map.phi.size(), fine_nodes, out.compact_error);
  }
}

}  // namespace

void map_solution(const HelmholtzPmlSolver& solver, int index, double omega, const std::string& vtu_path,
                  const MapSetting& setting, ModeTransfer* out_ptr) {
  const TransferPreset& P = setting.options.preset;
  const TransferOptions& options = setting.options;
  const double c = options.medium.sound_speed;
  const double a = setting.radiator.bounding_radius;
  const bool multipole = P.sampling == "multipole";
  const double k = omega / c;
  ModeTransfer& out = *out_ptr;
  // With multipole sampling the shells cost nothing, so at low ka they reach out to kR = 20,
  // where Ψ1 dominates the samples: close in, the fit would extract the far field from
  // samples dominated by (kR)^{-n} near-field terms and amplify their errors.
  const double r_outer = multipole ? std::max(P.sample_outer * a, 20.0 / k) : P.sample_outer * a;
  const std::vector<double> preset_radii = geometric_radii(P.sample_inner * a, r_outer, P.sample_radii);
  out.path = setting.path;
  out.angular_degree = setting.degree;
  out.stats = solver.stats();
  out.surface_power = solver.radiated_power(index, omega, options.medium.air_density);
  out.radiated_power = out.surface_power;
  if (!vtu_path.empty()) solver.write_vtu(index, vtu_path);
  const double t_map = wall_seconds();
  std::unique_ptr<OutgoingExpansion> expansion;
  if (multipole) {
    expansion = expand_outgoing(solver, index, omega, k, setting);
    out.expansion_tail = expansion->tail_fraction();
    // W from the far-field flux of the expansion: at low ka the surface integral ½Re∮p v̄_n takes
    // the small real part of a mostly reactive p and loses digits (the two agree by energy
    // conservation; both are reported).
    out.radiated_power = expansion->radiated_power(options.medium.air_density, c);
  }
  // Terms and radii of this mode's fit: the preset's, when its terms predict every left-out
  // radius to its fit tolerance on the held-out directions. Otherwise (multipole sampling)
  // as many as the field needs: the expanded field is a finite sum of outgoing waves of degree
  // ≤ N, which M = N + 1 terms hold exactly (h_n(x) = h_0(x) Σ_{j≤n} b_nj x^{−j}), so the fit
  // may use that many, on M + 2 radii, and leave-one-out takes the fewest that do. A weakly
  // radiating mode (its faces nearly cancel, e.g. the can's above 1.5 kHz) is all high degree
  // near the object, where the preset's few terms could not follow it (fit residuals
  // 0.26–0.84 at M ≤ 4). On exact outgoing data the fit holds to 1e-9 up to M = 21 despite the
  // condition numbers (test FfatFit.HighDegreeOutgoingFieldIsHeldByDegreePlusOneTerms).
  // Past kMaxFfatTerms the innermost radius moves out until the degrees the terms cannot hold
  // fall below the fit tolerance there (they decay like (kR)^{−n−1}): the map then starts
  // further out, which its radii record.
  const double t_expanded = wall_seconds();
  int max_terms = options.terms > 0 ? options.terms : P.max_terms;
  std::vector<double> radii = preset_radii;
  if (multipole) fit_radii_to_the_field(*expansion, omega, k, r_outer, setting, &max_terms, &radii);
  const Eigen::MatrixXcd held_samples =
      multipole ? expansion->pressure(radii, setting.held_out)
                : sample_pressure(solver, index, setting.radiator.center, radii, setting.held_out);
  const double t_terms = wall_seconds();
  fit_on_angular_grids(solver, index, expansion.get(), omega, k, radii, max_terms, held_samples, setting, out_ptr);
  spdlog::debug("mode at {:.1f} Hz: map in {:.1f} s: expansion {:.1f} s, terms and radii {:.1f} s, grids {:.1f} s",
                omega / (2 * M_PI), wall_seconds() - t_map, t_expanded - t_map, t_terms - t_expanded,
                wall_seconds() - t_terms);
}

}  // namespace shellsound::acoustics::transfer_detail
