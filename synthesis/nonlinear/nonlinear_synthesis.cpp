#include "synthesis/nonlinear/nonlinear_synthesis.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <stdexcept>
#include <string>

#include "common/error.h"
#include "common/log.h"

namespace shellsound {
namespace {

constexpr double kPi = 3.14159265358979323846;

// One run at a fixed number of sub-steps. Returns false when the energy guard trips.
bool run(const ModalOscillators& osc, const std::vector<const ModalImpulse*>& impulses, const Eigen::VectorXcd& transfer,
         int num_samples, const RemainderFunction& remainder, const NonlinearSynthesisOptions& opt, int substeps,
         NonlinearSynthesisResult& res) {
  const int r = int(osc.lambda.size());
  const double steps_per_second = osc.sample_rate * substeps, tau = 1.0 / steps_per_second;
  Eigen::ArrayXd a(r), b(r), cf(r), cos_t(r), sin_t(r), eps(r), omega2(r);
  // Column 0: `transfer`; then the extra listeners'.
  Eigen::MatrixXcd heard(r, 1 + opt.extra_transfers.size());
  Eigen::VectorXd audible = Eigen::VectorXd::Ones(r);  // 0 above the output Nyquist
  heard.col(0) = transfer;
  for (size_t c = 0; c < opt.extra_transfers.size(); ++c) heard.col(Eigen::Index(c + 1)) = opt.extra_transfers[c];
  std::vector<int> statics;
  for (int i = 0; i < r; ++i)
    if (i < int(opt.quasi_static.size()) && opt.quasi_static[size_t(i)]) statics.push_back(i);
  for (int i = 0; i < r; ++i) {
    const double w = std::sqrt(osc.lambda[i]), xi = std::min(osc.damping[i] / (2 * w), 0.5), wd = w * std::sqrt(1 - xi * xi);
    const double e = std::exp(-xi * w * tau), th = wd * tau, g = std::asin(xi);
    a[i] = 2 * e * std::cos(th);
    b[i] = -e * e;
    cf[i] = 2.0 / (3 * w * wd) * (e * std::cos(th + g) - e * e * std::cos(2 * th + g));
    cos_t[i] = std::cos(th);
    sin_t[i] = std::sin(th);
    eps[i] = e;
    omega2[i] = osc.lambda[i];
    if (wd >= kPi * osc.sample_rate) heard.row(i).setZero(), audible[i] = 0;  // above the output Nyquist: integrated, not heard
  }
  // The analytic amplitude's imaginary part from two consecutive states.
  auto quadrature = [&](const Eigen::VectorXd& q, const Eigen::VectorXd& q_prev) -> Eigen::ArrayXd {
    return (q.array() * cos_t - eps * q_prev.array()) / sin_t;
  };
  auto linear_energy = [&](const Eigen::VectorXd& q, const Eigen::VectorXd& q_prev) {
    Eigen::ArrayXd y = quadrature(q, q_prev);
    for (int i : statics) y[i] = 0;
    return (0.5 * omega2 * (q.array().square() + y.square())).eval();
  };

  Eigen::VectorXd q = Eigen::VectorXd::Zero(r), q_prev = q, q_next(r), force(r);
  res.samples.assign(num_samples, 0.0);
  res.extra_samples.assign(opt.extra_transfers.size(), std::vector<double>(size_t(num_samples), 0.0));
  res.energy.clear();
  res.peak_mode_energy = Eigen::VectorXd::Zero(r);
  res.input_energy = 0;
  res.max_energy = 0;
  res.max_remainder_energy = 0;
  res.extra_sweeps = 0;
  size_t next = 0;
  double relaxation = 1;  // of the quasi-static sweeps, adapted as they go
  const long long steps = (long long)num_samples * substeps;
  // State at step k: q = q^k, q_prev = q^{k-1}. Output sample n is step k = n·substeps.
  for (long long k = 0; k < steps; ++k) {
    // Impulses that first reach step k (t0 <= kτ, the rule of linear synthesis) enter the state
    // (q^k, q^{k-1}) as the free solution's values there, the same closed form as linear synthesis.
    while (next < impulses.size() && impulses[next]->time <= double(k) / steps_per_second) {
      const ModalImpulse& J = *impulses[next++];
      const double before = linear_energy(q, q_prev).sum() + remainder(q, nullptr);
      for (int i = 0; i < r; ++i) {
        if (std::find(statics.begin(), statics.end(), i) != statics.end()) continue;
        const double hd = 0.5 * osc.damping[i], wd = std::sqrt(osc.lambda[i] - hd * hd);
        auto free = [&](double t) { return J.modal[i] / wd * std::exp(-hd * (t - J.time)) * std::sin(wd * (t - J.time)); };
        q[i] += free(double(k) / steps_per_second);
        q_prev[i] += free(double(k - 1) / steps_per_second);
      }
      res.input_energy += linear_energy(q, q_prev).sum() + remainder(q, nullptr) - before;
    }
    // The quasi-static coordinates at step k solved at the current dynamic coordinates, not lagged:
    // from the previous step's solution, fixed-point sweeps q_d ← −r_d(q)/λ_d (the stationarity of
    // ½ Σ λ q² + V over q_d; each sweep contracts by |∂r_d/∂q_d|/λ_d, O(|q|) small). The lagged
    // value alone (no sweep) is the solution at q^{k-1}; the reduced force on the dynamic coordinates
    // is a small difference of large terms (on the plate the locked quartic stiffness is 17 times the
    // condensed one), so that lag of one step, a phase error 2ωτ = 0.11 rad in q_d, dissipated 70 % of the
    // energy in four periods and halved the backbone's shift
    // (docs/validation.md, "Backbone against the full-order reference").
    // Relaxed sweeps q_d ← q_d + ω (−r_d(q)/λ_d − q_d): the plain sweep (ω = 1) contracts by
    // the spectral radius of ∂r_d/∂q_d / λ_d, which a hard hit through many derivatives pushes past
    // 1 (the small can with the derivatives of 16 at w/h = 4 tripped the energy guard at every
    // sub-step count). ω halves when a sweep raises the static residual ‖λ_d q_d + r_d(q)‖ and
    // creeps back towards 1 while sweeps converge; sweeps continue (at most max_extra_sweeps more)
    // while the residual is above quasi_static_tolerance relative to ‖λ_d q_d‖.
    auto static_residual = [&]() {
      double residual = 0, scale = 0;
      for (int i : statics) {
        const double e = osc.lambda[i] * q[i] + force[i];
        residual += e * e;
        scale += osc.lambda[i] * q[i] * osc.lambda[i] * q[i];
      }
      return scale > 0 ? std::sqrt(residual / scale) : 0.0;
    };
    auto sweep = [&]() {
      for (int i : statics) q[i] += relaxation * (-force[i] / osc.lambda[i] - q[i]);
    };
    double V = remainder(q, &force);
    if (!statics.empty()) {
      double previous = static_residual();
      const int most =
          opt.quasi_static_sweeps + (opt.relax_quasi_static && opt.quasi_static_sweeps > 0 ? opt.max_extra_sweeps : 0);
      for (int done = 0; done < most; ++done) {
        const bool extra = done >= opt.quasi_static_sweeps;
        if (extra && !(previous > opt.quasi_static_tolerance)) break;
        sweep();
        V = remainder(q, &force);
        res.extra_sweeps += extra;
        const double now = static_residual();
        if (opt.relax_quasi_static)
          relaxation = now > previous ? std::max(0.05, 0.5 * relaxation) : std::min(1.0, 1.1 * relaxation);
        previous = now;
      }
    }
    q_next = (a * q.array() + b * q_prev.array() - cf * force.array()).matrix();
    for (int i : statics) q_next[i] = q[i] + relaxation * (-force[i] / osc.lambda[i] - q[i]);  // the next step's first guess
    if (k % substeps == 0) {
      const long long n = k / substeps;
      // Symmetric quadrature y_k = (q^{k+1}/ε − ε q^{k-1}) / (2 sin θ): exact for a free damped
      // oscillator, and with y = q̇/ω (undamped) E is the usual ½q̇² + ½ω²q² + V to O(τ²).
      Eigen::ArrayXd y = (q_next.array() / eps - eps * q_prev.array()) / (2 * sin_t);
      for (int i : statics) y[i] = 0;  // no kinetic energy, no quadrature: ½ λ q² only
      const Eigen::ArrayXd e_modes = 0.5 * omega2 * (q.array().square() + y.square());
      const double E = e_modes.sum() + V;
      res.peak_mode_energy = res.peak_mode_energy.array().max(e_modes).matrix();
      res.max_energy = std::max(res.max_energy, E);
      res.max_remainder_energy = std::max(res.max_remainder_energy, V);
      if (opt.record_energy) res.energy.push_back(E);
      if (!std::isfinite(E) || E > (1 + opt.energy_tolerance) * res.input_energy + 1e-300) return false;
      if (!opt.varying_transfers.empty()) {
        const int block = opt.transfer_block, b = int(n / block);
        const double f = double(n - (long long)b * block) / block;
        for (size_t c = 0; c < opt.varying_transfers.size(); ++c)
          heard.col(Eigen::Index(c)) = ((1 - f) * opt.varying_transfers[c].col(b) + f * opt.varying_transfers[c].col(b + 1))
                                           .cwiseProduct(audible.cast<std::complex<double>>());
      }
      for (Eigen::Index c = 0; c < heard.cols(); ++c) {
        double p = 0;
        for (int i = 0; i < r; ++i) p += heard(i, c).real() * q[i] - heard(i, c).imag() * y[i];  // Re{c (q + i y)}
        (c == 0 ? res.samples : res.extra_samples[size_t(c - 1)])[size_t(n)] = p;
      }
    }
    q_prev.swap(q);
    q.swap(q_next);
  }
  return true;
}

}  // namespace

NonlinearSynthesisResult synthesize_nonlinear(const ModalOscillators& osc, const std::vector<ModalImpulse>& impulses,
                                              const Eigen::VectorXcd& transfer, int num_samples,
                                              const RemainderFunction& remainder,
                                              const NonlinearSynthesisOptions& options) {
  const int r = int(osc.lambda.size());
  if (osc.damping.size() != r || transfer.size() != r) throw std::invalid_argument("synthesize_nonlinear: sizes differ");
  for (const auto& c : options.extra_transfers)
    if (c.size() != r) throw std::invalid_argument("synthesize_nonlinear: an extra transfer's size differs");
  if (!options.varying_transfers.empty()) {
    const int block = options.transfer_block;
    if (block < 1 || options.varying_transfers.size() != 1 + options.extra_transfers.size())
      throw std::invalid_argument("synthesize_nonlinear: one varying transfer per channel, with a block size");
    for (const auto& m : options.varying_transfers)
      if (m.rows() != r || m.cols() < (num_samples + block - 1) / block + 1)
        throw std::invalid_argument("synthesize_nonlinear: a varying transfer must be [r, blocks + 1]");
  }
  for (int i = 0; i < r; ++i)
    if (!(i < int(options.quasi_static.size()) && options.quasi_static[size_t(i)]) &&
        (!(osc.lambda[i] > 0) || !(osc.damping[i] >= 0) || 0.25 * osc.damping[i] * osc.damping[i] >= osc.lambda[i]))
      throw InputError("mode " + std::to_string(i) + " is not an underdamped oscillator (λ = " + std::to_string(osc.lambda[i]) +
                           ", d = " + std::to_string(osc.damping[i]) + ")",
                       "leave it out (max_modes) or lower the material's damping");
  std::vector<const ModalImpulse*> order;
  for (const auto& j : impulses) {
    if (j.modal.size() != r || !(j.time >= 0)) throw std::invalid_argument("synthesize_nonlinear: bad impulse");
    order.push_back(&j);
  }
  std::stable_sort(order.begin(), order.end(), [](auto* x, auto* y) { return x->time < y->time; });

  const FlushDenormals no_denormals;
  NonlinearSynthesisResult res;
  for (int s = std::max(1, options.substeps); s <= options.max_substeps; s *= 2) {
    if (run(osc, order, transfer, num_samples, remainder, options, s, res)) {
      res.substeps = s;
      return res;
    }
    spdlog::warn("nonlinear synthesis: the energy rose above the input ({:.4g} vs {:.4g}) at {} sub-step(s) per sample; "
                 "retrying with {}",
                 res.max_energy, res.input_energy, s, 2 * s);
  }
  throw NumericalError("nonlinear synthesis is unstable for this impact even with " + std::to_string(options.max_substeps) +
                       " sub-steps per sample (energy grew above the input): no sound written; strike more softly, "
                       "or use linear synthesis (\"nonlinear\": false)");
}

}  // namespace shellsound
