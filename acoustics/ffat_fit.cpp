#include "acoustics/ffat_fit.h"

#include <Eigen/QR>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "acoustics/spherical_functions.h"
#include "common/error.h"

namespace shellsound::acoustics {

namespace {

const char* const kFitFix = "sample the field on at least M+1 distinct spheres outside the bounding sphere";

void check_inputs(double k, const std::vector<double>& radii, const Eigen::MatrixXcd& pressure, int terms) {
  if (terms < 1)
    throw InputError("FFAT fit: terms M = " + std::to_string(terms) + " (needs M >= 1)", "ask for at least one term");
  if (!(k > 0.0) || !std::isfinite(k))
    throw InputError("FFAT fit: wavenumber k = " + std::to_string(k) + " is not positive",
                     "fit only modes with a positive frequency");
  const size_t nr = radii.size();
  if (nr < size_t(terms) + 1)
    throw InputError("FFAT fit: " + std::to_string(nr) + " radii for M = " + std::to_string(terms) +
                         " terms; the fit needs at least M+1 radii (M would interpolate with no error estimate)",
                     kFitFix);
  for (size_t i = 0; i < nr; ++i) {
    if (!(radii[i] > 0.0) || !std::isfinite(radii[i]))
      throw InputError("FFAT fit: radius " + std::to_string(i) + " is " + std::to_string(radii[i]) +
                           " (radii must be positive and finite)",
                       kFitFix);
    for (size_t l = 0; l < i; ++l)
      if (radii[l] == radii[i])
        throw InputError("FFAT fit: radii " + std::to_string(l) + " and " + std::to_string(i) + " are both " +
                             std::to_string(radii[i]) + " (duplicate radii)",
                         kFitFix);
  }
  if (size_t(pressure.rows()) != nr)
    throw InputError("FFAT fit: pressure has " + std::to_string(pressure.rows()) + " rows for " +
                         std::to_string(nr) + " radii",
                     "pass one row of samples per radius");
  if (pressure.cols() < 1) throw InputError("FFAT fit: no directions (pressure has 0 columns)", "sample at least one direction");
  for (Eigen::Index d = 0; d < pressure.cols(); ++d)
    for (Eigen::Index i = 0; i < pressure.rows(); ++i)
      if (!std::isfinite(pressure(i, d).real()) || !std::isfinite(pressure(i, d).imag()))
        throw InputError("FFAT fit: pressure sample at radius " + std::to_string(i) + ", direction " +
                             std::to_string(d) + " is not finite",
                         "the acoustic solve that produced it failed; recompute it");
}

// q_i = p_i / h_0(kR_i), x_i = 1/(kR_i) (docs/theory.md §2.4).
void radial_basis(double k, const std::vector<double>& radii, Eigen::VectorXd* x, Eigen::VectorXcd* h0) {
  const Eigen::Index nr = Eigen::Index(radii.size());
  x->resize(nr);
  h0->resize(nr);
  for (Eigen::Index i = 0; i < nr; ++i) {
    (*x)(i) = 1.0 / (k * radii[size_t(i)]);
    (*h0)(i) = spherical_hankel1(0, k * radii[size_t(i)]);
  }
}

// Row weights w_i = 1 / max_d |q_i,d|: each radius's misfit counts relative to the field there,
// which is how a map is judged (max_d |p − p_exact| / max_d |p_exact| at each R). Unweighted
// in q, the innermost radius dominates at low kR, where a field of degree n grows as x^n: its
// misfit, from any wave the M terms cannot hold, then goes into Ψ_1 (n = 3 at ka = 0.1 on the
// shells path: 3.2e-2 in the far field against 5.4e-3 at the radii; weighted, 5.4e-3 too).
Eigen::VectorXd row_weights(const Eigen::MatrixXcd& q) {
  Eigen::VectorXd w = Eigen::VectorXd::Ones(q.rows());
  for (Eigen::Index i = 0; i < q.rows(); ++i) {
    const double largest = q.row(i).cwiseAbs().maxCoeff();
    if (largest > 0.0) w(i) = 1.0 / largest;
  }
  return w;
}

// V(i, j) = w_i x_i^{j-1} / s_j with the column scaling s_j = max_i w_i x_i^{j-1}.
Eigen::MatrixXd scaled_design(const Eigen::VectorXd& x, const Eigen::VectorXd& w, int terms, Eigen::VectorXd* scale) {
  Eigen::MatrixXd V(x.size(), terms);
  scale->resize(terms);
  for (Eigen::Index j = 0; j < terms; ++j) {
    for (Eigen::Index i = 0; i < x.size(); ++i) V(i, j) = w(i) * std::pow(x(i), double(j));
    (*scale)(j) = V.col(j).maxCoeff();
    V.col(j) /= (*scale)(j);
  }
  return V;
}

}  // namespace

FfatFit fit_ffat(double k, const std::vector<double>& radii, const Eigen::MatrixXcd& pressure, int terms) {
  check_inputs(k, radii, pressure, terms);
  const Eigen::Index nr = Eigen::Index(radii.size()), nd = pressure.cols(), M = terms;

  Eigen::VectorXd x;
  Eigen::VectorXcd h0;
  radial_basis(k, radii, &x, &h0);
  const Eigen::MatrixXcd q = h0.cwiseInverse().asDiagonal() * pressure;
  const Eigen::VectorXd w = row_weights(q);

  Eigen::VectorXd scale;
  const Eigen::MatrixXd V = scaled_design(x, w, int(M), &scale);

  // V is real: solve the real and imaginary parts of all directions as one real right-hand side.
  Eigen::MatrixXd rhs(nr, 2 * nd);
  rhs.leftCols(nd) = (w.asDiagonal() * q.real()).eval();
  rhs.rightCols(nd) = (w.asDiagonal() * q.imag()).eval();
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(V);
  const Eigen::MatrixXd c = qr.solve(rhs);

  FfatFit fit;
  fit.psi.resize(M, nd);
  for (Eigen::Index j = 0; j < M; ++j)
    for (Eigen::Index d = 0; d < nd; ++d)
      fit.psi(j, d) = std::complex<double>(c(j, d), c(j, nd + d)) / scale(j);

  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(V);
  const Eigen::VectorXd sigma = svd.singularValues();
  fit.condition = sigma(M - 1) > 0.0 ? sigma(0) / sigma(M - 1) : INFINITY;

  // Residual in p: h_0(kR_i) Σ_j Ψ_j x_i^{j-1} - p_i.
  Eigen::MatrixXd X(nr, M);
  for (Eigen::Index j = 0; j < M; ++j)
    for (Eigen::Index i = 0; i < nr; ++i) X(i, j) = std::pow(x(i), double(j));
  const Eigen::MatrixXcd residual = h0.asDiagonal() * (X.cast<std::complex<double>>() * fit.psi) - pressure;
  double max_r = 0.0, max_p = 0.0, worst = 0.0;
  for (Eigen::Index d = 0; d < nd; ++d) {
    const double r = residual.col(d).norm(), p = pressure.col(d).norm();
    max_r = std::max(max_r, r);
    max_p = std::max(max_p, p);
    if (p > 0.0) worst = std::max(worst, r / p);
  }
  fit.relative_residual = max_p > 0.0 ? max_r / max_p : 0.0;
  fit.direction_residual = worst;
  return fit;
}

std::vector<double> ffat_leave_one_out_misfits(double k, const std::vector<double>& radii,
                                               const Eigen::MatrixXcd& pressure, int max_terms) {
  check_inputs(k, radii, pressure, max_terms);
  const Eigen::Index nr = Eigen::Index(radii.size());
  if (nr < max_terms + 2)
    throw std::invalid_argument("ffat_leave_one_out_misfits: " + std::to_string(nr) + " radii for M = " +
                                std::to_string(max_terms) + " (needs M + 2: the fit without one radius needs M + 1)");
  Eigen::VectorXd x;
  Eigen::VectorXcd h0;
  radial_basis(k, radii, &x, &h0);
  const Eigen::VectorXd w = row_weights(h0.cwiseInverse().asDiagonal() * pressure);
  // p = Z Qᴴ with Qᴴ's rows orthonormal (Z = Rᴴ from the QR of pᴴ): Z's columns are combinations
  // of the directions' samples, so fitting them is fitting data (backward stable, where an
  // explicit pseudo-inverse of V at M = 16 loses the misfit's digits), and
  // ‖p̂_o − p_o‖ = ‖Ẑ_o − Z_o‖ since the fit is linear with the row weights fixed.
  Eigen::MatrixXcd Z;
  if (pressure.cols() > nr) {
    const Eigen::HouseholderQR<Eigen::MatrixXcd> qr(pressure.adjoint());
    Z = qr.matrixQR().topRows(nr).triangularView<Eigen::Upper>().toDenseMatrix().adjoint();
  } else {
    Z = pressure;
  }
  const Eigen::Index nz = Z.cols();
  std::vector<double> misfit(size_t(max_terms), 0.0);
  for (Eigen::Index o = 0; o < nr; ++o) {
    Eigen::VectorXd x_rest(nr - 1), w_rest(nr - 1);
    Eigen::MatrixXd rhs(nr - 1, 2 * nz);  // fit_ffat's w_i q_i, real and imaginary parts
    for (Eigen::Index i = 0, r = 0; i < nr; ++i)
      if (i != o) {
        x_rest(r) = x(i);
        w_rest(r) = w(i);
        const Eigen::RowVectorXcd q = Z.row(i) * (w(i) / h0(i));
        rhs.row(r).head(nz) = q.real();
        rhs.row(r++).tail(nz) = q.imag();
      }
    const double scale_o = Z.row(o).norm();
    for (int M = 1; M <= max_terms; ++M) {
      Eigen::VectorXd scale;
      const Eigen::MatrixXd V = scaled_design(x_rest, w_rest, M, &scale);
      const Eigen::MatrixXd c = Eigen::ColPivHouseholderQR<Eigen::MatrixXd>(V).solve(rhs);
      Eigen::RowVectorXcd predicted = Eigen::RowVectorXcd::Zero(nz);
      for (int j = 0; j < M; ++j) {
        const double xj = std::pow(x(o), double(j)) / scale(j);
        predicted.real() += xj * c.row(j).head(nz);
        predicted.imag() += xj * c.row(j).tail(nz);
      }
      predicted *= h0(o);
      if (scale_o > 0) misfit[size_t(M - 1)] = std::max(misfit[size_t(M - 1)], (predicted - Z.row(o)).norm() / scale_o);
    }
  }
  return misfit;
}

double extra_term_contribution(const FfatFit& fit, double k, const std::vector<double>& radii,
                               const Eigen::MatrixXcd& pressure) {
  const Eigen::Index M = fit.psi.rows();
  if (M < 1 || size_t(pressure.rows()) != radii.size() || pressure.cols() != fit.psi.cols())
    throw std::invalid_argument("extra_term_contribution: fit, radii and pressure do not match");
  const double max_p = pressure.cwiseAbs().maxCoeff();
  const double max_psi = fit.psi.row(M - 1).cwiseAbs().maxCoeff();
  double contribution = 0.0;
  for (double R : radii) {
    const double kr = k * R;
    contribution = std::max(contribution, max_psi * std::pow(kr, 1.0 - double(M)) * std::abs(spherical_hankel1(0, kr)));
  }
  return max_p > 0.0 ? contribution / max_p : (contribution > 0.0 ? INFINITY : 0.0);
}

}  // namespace shellsound::acoustics
