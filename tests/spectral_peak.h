#pragma once
// Test helper: the frequency of the strongest spectral line of a signal window.
#include <cmath>
#include <complex>
#include <vector>

namespace shellsound::testing_helpers {

// Frequency of the strongest spectral line in samples [n0, n0 + len) by a zero-padded DFT peak
// refined with a parabola (enough to resolve a 0.5 % glide).
inline double peak_frequency(const std::vector<double>& y, int n0, int len, double fs, double fmin, double fmax) {
  double best = 0, best_f = 0;
  auto power = [&](double f) {
    std::complex<double> s = 0;
    for (int n = 0; n < len; ++n) {
      const double w = 0.5 - 0.5 * std::cos(2 * M_PI * n / (len - 1));  // Hann
      s += w * y[size_t(n0 + n)] * std::exp(std::complex<double>(0, -2 * M_PI * f * n / fs));
    }
    return std::norm(s);
  };
  for (double f = fmin; f <= fmax; f += 0.5) {
    const double p = power(f);
    if (p > best) best = p, best_f = f;
  }
  const double pm = power(best_f - 0.5), p0 = power(best_f), pp = power(best_f + 0.5);
  return best_f + 0.5 * 0.5 * (pm - pp) / (pm - 2 * p0 + pp);
}


}  // namespace shellsound::testing_helpers
