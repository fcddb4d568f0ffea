#include "synthesis/modal_synthesis.h"

#include <xmmintrin.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <new>
#include <stdexcept>
#include <string>

namespace shellsound {
namespace {

constexpr double kPi = 3.14159265358979323846;

double damped_omega(double lambda, double d) { return std::sqrt(lambda - 0.25 * d * d); }

// First sample n with n / fs >= t (the sample an impulse at t first reaches).
long long first_sample_at_or_after(double t, double fs) {
  long long n = (long long)std::ceil(t * fs);
  while (n > 0 && double(n - 1) / fs >= t) --n;
  while (double(n) / fs < t) ++n;
  return n;
}

std::vector<int> ringing_modes(const ModalOscillators& osc) {
  std::vector<int> keep;
  auto why = modes_that_cannot_ring(osc);
  for (int i = 0; i < int(why.size()); ++i)
    if (why[i].empty()) keep.push_back(i);
  return keep;
}

void check_inputs(const ModalOscillators& osc, const std::vector<ModalImpulse>& impulses,
                  const Eigen::VectorXcd& transfer, int num_samples) {
  const int r = int(osc.lambda.size());
  if (osc.damping.size() != r || transfer.size() != r)
    throw std::invalid_argument("synthesize_linear: lambda, damping and transfer differ in length");
  if (!(osc.sample_rate > 0)) throw std::invalid_argument("synthesize_linear: sample rate must be > 0");
  if (num_samples < 0) throw std::invalid_argument("synthesize_linear: negative sample count");
  for (const auto& j : impulses)
    if (j.modal.size() != r || !(j.time >= 0))
      throw std::invalid_argument("synthesize_linear: impulse with wrong size or negative time");
}

// The hot loop: `groups` groups of 16 modes (four 4-lane vectors) advanced over `count` samples,
//   y_n = a y_{n-1} + b y_{n-2},   out[n] += Σ_lanes y_n,
// with the state in registers and a 4-lane accumulator per sample (reduced once per block). The
// vector types are GCC's; the body is compiled for AVX2+FMA and for the baseline x86-64 (SSE2),
// an 8-lane copy below for AVX-512F, and each call picks by the CPU's features.
typedef double v4d __attribute__((vector_size(32)));

#define SHELLSOUND_ADVANCE_BLOCK_BODY                                                  \
  for (int n = 0; n < count; ++n) acc[n] = v4d{0, 0, 0, 0};                            \
  for (int g = 0; g < groups; ++g) {                                                   \
    const int o = 4 * g;                                                               \
    v4d a0 = a[o], a1 = a[o + 1], a2 = a[o + 2], a3 = a[o + 3];                        \
    v4d b0 = b[o], b1 = b[o + 1], b2 = b[o + 2], b3 = b[o + 3];                        \
    v4d p0 = y1[o], p1 = y1[o + 1], p2 = y1[o + 2], p3 = y1[o + 3];                    \
    v4d q0 = y2[o], q1 = y2[o + 1], q2 = y2[o + 2], q3 = y2[o + 3];                    \
    for (int n = 0; n < count; ++n) {                                                  \
      const v4d n0 = a0 * p0 + b0 * q0, n1 = a1 * p1 + b1 * q1;                        \
      const v4d n2 = a2 * p2 + b2 * q2, n3 = a3 * p3 + b3 * q3;                        \
      acc[n] += (n0 + n1) + (n2 + n3);                                                 \
      q0 = p0, q1 = p1, q2 = p2, q3 = p3;                                              \
      p0 = n0, p1 = n1, p2 = n2, p3 = n3;                                              \
    }                                                                                  \
    y1[o] = p0, y1[o + 1] = p1, y1[o + 2] = p2, y1[o + 3] = p3;                        \
    y2[o] = q0, y2[o + 1] = q1, y2[o + 2] = q2, y2[o + 3] = q3;                        \
  }

// 64-byte aligned (for the 8-lane kernel), zeroed storage for the kernel (std::vector<v4d> would not honour the vector
// type's alignment: GCC drops attributes on template arguments).
class V4Buffer {
 public:
  explicit V4Buffer(size_t n) : n_(std::max<size_t>(n, 1)), p_(static_cast<v4d*>(std::aligned_alloc(64, ((n_ * sizeof(v4d) + 63) / 64) * 64))) {
    if (!p_) throw std::bad_alloc();
    for (size_t i = 0; i < n_; ++i) p_[i] = v4d{0, 0, 0, 0};
  }
  ~V4Buffer() { std::free(p_); }
  V4Buffer(const V4Buffer&) = delete;
  V4Buffer& operator=(const V4Buffer&) = delete;
  v4d* data() { return p_; }
  v4d& operator[](size_t i) { return p_[i]; }
  double* doubles() { return reinterpret_cast<double*>(p_); }

 private:
  size_t n_;
  v4d* p_;
};

__attribute__((target("avx2,fma"))) void advance_block_avx2(int groups, const v4d* a, const v4d* b, v4d* y1, v4d* y2,
                                                            int count, v4d* acc) {
  SHELLSOUND_ADVANCE_BLOCK_BODY
}
void advance_block_generic(int groups, const v4d* a, const v4d* b, v4d* y1, v4d* y2, int count, v4d* acc) {
  SHELLSOUND_ADVANCE_BLOCK_BODY
}
#undef SHELLSOUND_ADVANCE_BLOCK_BODY

// The same recursion with 8-lane vectors (AVX-512F): 32 modes (two of the groups above) per pass,
// summed into an 8-lane accumulator that is folded into acc at the end.
typedef double v8d __attribute__((vector_size(64)));

__attribute__((target("avx512f"))) void advance_block_avx512(int groups, const v4d* a4, const v4d* b4, v4d* y14,
                                                             v4d* y24, int count, v4d* acc, v4d* scratch) {
  const v8d* a = reinterpret_cast<const v8d*>(a4);
  const v8d* b = reinterpret_cast<const v8d*>(b4);
  v8d* y1 = reinterpret_cast<v8d*>(y14);
  v8d* y2 = reinterpret_cast<v8d*>(y24);
  v8d* acc8 = reinterpret_cast<v8d*>(scratch);
  for (int n = 0; n < count; ++n) acc8[n] = v8d{0, 0, 0, 0, 0, 0, 0, 0};
  for (int g = 0; g < groups / 2; ++g) {
    const int o = 4 * g;
    v8d a0 = a[o], a1 = a[o + 1], a2 = a[o + 2], a3 = a[o + 3];
    v8d b0 = b[o], b1 = b[o + 1], b2 = b[o + 2], b3 = b[o + 3];
    v8d p0 = y1[o], p1 = y1[o + 1], p2 = y1[o + 2], p3 = y1[o + 3];
    v8d q0 = y2[o], q1 = y2[o + 1], q2 = y2[o + 2], q3 = y2[o + 3];
    for (int n = 0; n < count; ++n) {
      const v8d n0 = a0 * p0 + b0 * q0, n1 = a1 * p1 + b1 * q1;
      const v8d n2 = a2 * p2 + b2 * q2, n3 = a3 * p3 + b3 * q3;
      acc8[n] += (n0 + n1) + (n2 + n3);
      q0 = p0, q1 = p1, q2 = p2, q3 = p3;
      p0 = n0, p1 = n1, p2 = n2, p3 = n3;
    }
    y1[o] = p0, y1[o + 1] = p1, y1[o + 2] = p2, y1[o + 3] = p3;
    y2[o] = q0, y2[o + 1] = q1, y2[o + 2] = q2, y2[o + 3] = q3;
  }
  for (int n = 0; n < count; ++n) {
    const v8d x = acc8[n];
    acc[n] = v4d{x[0] + x[4], x[1] + x[5], x[2] + x[6], x[3] + x[7]};
  }
}

// The widest kernel the CPU runs; SHELLSOUND_LINEAR_KERNEL=avx2|generic picks a narrower one (the
// tests check every variant against the closed form).
int kernel_isa() {
  int isa = __builtin_cpu_supports("avx512f")                                  ? 2
            : (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) ? 1
                                                                                  : 0;
  if (const char* force = std::getenv("SHELLSOUND_LINEAR_KERNEL")) {
    if (std::string(force) == "generic") isa = 0;
    else if (std::string(force) == "avx2" && isa >= 1) isa = 1;
  }
  return isa;
}

// `groups` is even (modes are padded to a multiple of 32); scratch holds 2·count v4d.
void advance_block(int isa, int groups, const v4d* a, const v4d* b, v4d* y1, v4d* y2, int count, v4d* acc,
                   v4d* scratch) {
  if (isa == 2) return advance_block_avx512(groups, a, b, y1, y2, count, acc, scratch);
  (isa == 1 ? advance_block_avx2 : advance_block_generic)(groups, a, b, y1, y2, count, acc);
}

}  // namespace

FlushDenormals::FlushDenormals() : saved_(_mm_getcsr()) { _mm_setcsr(saved_ | 0x8040u); }  // FTZ | DAZ
FlushDenormals::~FlushDenormals() { _mm_setcsr(saved_); }

std::vector<std::string> modes_that_cannot_ring(const ModalOscillators& osc) {
  const int r = int(osc.lambda.size());
  std::vector<std::string> why(r);
  const double nyquist = kPi * osc.sample_rate;  // rad/s
  for (int i = 0; i < r; ++i) {
    const double lambda = osc.lambda[i], d = osc.damping[i];
    char buf[200];
    if (!(lambda > 0) || !(d >= 0) || !std::isfinite(lambda) || !std::isfinite(d)) {
      std::snprintf(buf, sizeof buf, "mode %d: λ = %.6g, d = %.6g is not a damped oscillator", i, lambda, d);
      why[i] = buf;
    } else if (0.25 * d * d >= lambda) {
      std::snprintf(buf, sizeof buf, "mode %d (%.6g Hz) is critically or over-damped (d/2 >= ω): it does not ring", i,
                    std::sqrt(lambda) / (2 * kPi));
      why[i] = buf;
    } else if (damped_omega(lambda, d) >= nyquist) {
      std::snprintf(buf, sizeof buf, "mode %d (%.6g Hz) is above the Nyquist frequency %.6g Hz", i,
                    std::sqrt(lambda) / (2 * kPi), 0.5 * osc.sample_rate);
      why[i] = buf;
    }
  }
  return why;
}

std::vector<double> synthesize_linear(const ModalOscillators& osc, const std::vector<ModalImpulse>& impulses,
                                      const Eigen::VectorXcd& transfer, int num_samples) {
  check_inputs(osc, impulses, transfer, num_samples);
  const FlushDenormals no_denormals;
  const double fs = osc.sample_rate, h = 1.0 / fs;
  const std::vector<int> keep = ringing_modes(osc);
  const int groups = 2 * ((int(keep.size()) + 31) / 32), lanes = 16 * groups;

  // Per kept mode: μ = -d/2 - iω_d, z = e^{μh}; a = 2 Re z, b = -|z|².
  std::vector<std::complex<double>> mu(lanes, 0.0);
  V4Buffer a(size_t(lanes / 4)), b(size_t(lanes / 4)), y1(size_t(lanes / 4)), y2(size_t(lanes / 4));
  double *ad = a.doubles(), *bd = b.doubles(), *y1d = y1.doubles(), *y2d = y2.doubles();
  for (int k = 0; k < int(keep.size()); ++k) {
    const int i = keep[k];
    mu[k] = {-0.5 * osc.damping[i], -damped_omega(osc.lambda[i], osc.damping[i])};
    const std::complex<double> z = std::exp(mu[k] * h);
    ad[k] = 2 * z.real();
    bd[k] = -std::norm(z);
  }

  std::vector<const ModalImpulse*> order;
  for (const auto& j : impulses) order.push_back(&j);
  std::stable_sort(order.begin(), order.end(), [](auto* x, auto* y) { return x->time < y->time; });

  std::vector<double> out(num_samples, 0.0);
  constexpr int kBlock = 512;
  V4Buffer acc(kBlock), scratch(2 * kBlock);
  const int isa = kernel_isa();
  long long n = 0;
  size_t next = 0;
  while (n < num_samples) {
    // Impulses that first reach sample n: add their free solution's values at n-1 and n-2.
    while (next < order.size() && first_sample_at_or_after(order[next]->time, fs) <= n) {
      const ModalImpulse& J = *order[next++];
      for (int k = 0; k < int(keep.size()); ++k) {
        const int i = keep[k];
        const std::complex<double> A = transfer[i] * std::complex<double>(0, J.modal[i] / -mu[k].imag());
        y1d[k] += (A * std::exp(mu[k] * (double(n - 1) * h - J.time))).real();
        y2d[k] += (A * std::exp(mu[k] * (double(n - 2) * h - J.time))).real();
      }
    }
    long long end = std::min<long long>(num_samples, n + kBlock);
    if (next < order.size()) end = std::min(end, std::max(n + 1, first_sample_at_or_after(order[next]->time, fs)));
    const int count = int(end - n);
    advance_block(isa, groups, a.data(), b.data(), y1.data(), y2.data(), count, acc.data(), scratch.data());
    for (int s = 0; s < count; ++s) out[n + s] = (acc[s][0] + acc[s][1]) + (acc[s][2] + acc[s][3]);
    n = end;
  }
  return out;
}

std::vector<double> synthesize_linear_reference(const ModalOscillators& osc, const std::vector<ModalImpulse>& impulses,
                                                const Eigen::VectorXcd& transfer, int num_samples) {
  check_inputs(osc, impulses, transfer, num_samples);
  const double fs = osc.sample_rate;
  std::vector<double> out(num_samples, 0.0);
  for (int i : ringing_modes(osc)) {
    const std::complex<double> mu(-0.5 * osc.damping[i], -damped_omega(osc.lambda[i], osc.damping[i]));
    for (const auto& J : impulses) {
      const std::complex<double> A = transfer[i] * std::complex<double>(0, J.modal[i] / -mu.imag());
      for (long long n = first_sample_at_or_after(J.time, fs); n < num_samples; ++n)
        out[n] += (A * std::exp(mu * (double(n) / fs - J.time))).real();
    }
  }
  return out;
}

std::vector<double> synthesize_linear_varying(const ModalOscillators& osc, const std::vector<ModalImpulse>& impulses,
                                              const Eigen::MatrixXcd& transfer, int block, int num_samples) {
  if (block < 1 || transfer.rows() != osc.lambda.size() || transfer.cols() < (num_samples + block - 1) / block + 1)
    throw std::invalid_argument("synthesize_linear_varying: transfer must be [modes, blocks + 1]");
  check_inputs(osc, impulses, transfer.col(0), num_samples);
  const double fs = osc.sample_rate;
  std::vector<double> out(size_t(num_samples), 0.0);
  const FlushDenormals ftz;
  std::vector<ModalImpulse> sorted = impulses;
  std::sort(sorted.begin(), sorted.end(), [](const auto& a, const auto& b) { return a.time < b.time; });
  for (int i : ringing_modes(osc)) {
    const double wd = damped_omega(osc.lambda[i], osc.damping[i]);
    const std::complex<double> mu(-0.5 * osc.damping[i], -wd), step = std::exp(mu / fs);
    std::complex<double> z = 0;  // q̂_i at the current sample
    size_t next = 0;
    for (int n = 0; n < num_samples; ++n) {
      z *= step;
      const double t = double(n) / fs;
      // Impulses at or before this sample enter in closed form: (i J_i / ω_d) e^{μ (t_n − t0)}.
      for (; next < sorted.size() && first_sample_at_or_after(sorted[next].time, fs) <= n; ++next)
        z += std::complex<double>(0, sorted[next].modal[i] / wd) * std::exp(mu * (t - sorted[next].time));
      const int b = n / block;
      const double f = double(n - b * block) / block;
      const std::complex<double> c = (1 - f) * transfer(i, b) + f * transfer(i, b + 1);
      out[size_t(n)] += (c * z).real();
    }
  }
  return out;
}

}  // namespace shellsound
