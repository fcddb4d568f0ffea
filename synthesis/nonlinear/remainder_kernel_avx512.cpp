// The remainder's element kernel for eight elements at once, one per lane of an AVX-512 register
// (synthesis/nonlinear/remainder_kernel.h instantiated with an 8-lane double pack). Called only on CPUs
// that have AVX-512F (the remainders check kHaveAvx512, row_gather_scatter.h); the rest of the
// build targets baseline x86-64.
// The standard and project headers are included before the target pragma, so only the code of
// this file, all of it internal but packed_element_remainder, is compiled for AVX-512.
#include <immintrin.h>

#include <cmath>

#include "synthesis/nonlinear/element_kernel.h"

#pragma GCC push_options
#pragma GCC target("avx512f,avx512vl,avx512dq,fma")
// GCC 12's intrinsics headers fill unused lanes from _mm512_undefined_pd(), which
// -W(maybe-)uninitialized reports as a false positive.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"

namespace shellsound {
namespace {

// Eight doubles, one element per lane. Plain IEEE operations lane by lane, so each lane computes
// what the scalar kernel computes (up to the contraction of a*b+c into FMAs).
struct Pack {
  __m512d v;
  Pack() = default;
  Pack(double d) : v(_mm512_set1_pd(d)) {}  // NOLINT: constants convert implicitly, as for double
  explicit Pack(__m512d x) : v(x) {}
};
inline Pack operator+(Pack a, Pack b) { return Pack(_mm512_add_pd(a.v, b.v)); }
inline Pack operator-(Pack a, Pack b) { return Pack(_mm512_sub_pd(a.v, b.v)); }
inline Pack operator*(Pack a, Pack b) { return Pack(_mm512_mul_pd(a.v, b.v)); }
inline Pack operator/(Pack a, Pack b) { return Pack(_mm512_div_pd(a.v, b.v)); }
inline Pack operator+(Pack a, double b) { return a + Pack(b); }
inline Pack operator-(Pack a, double b) { return a - Pack(b); }
inline Pack operator*(Pack a, double b) { return a * Pack(b); }
inline Pack operator*(double a, Pack b) { return Pack(a) * b; }
inline Pack operator/(double a, Pack b) { return Pack(a) / b; }

inline Pack ld(const Lane8& f) { return Pack(_mm512_load_pd(f.v)); }
inline Pack sqrt_s(Pack x) { return Pack(_mm512_sqrt_pd(x.v)); }

// sin and cos of the director half-angles φ/2, which are small: for |x| ≤ 1/2 the Taylor series
// to x¹⁵ (sin) and x¹⁶ (cos) leaves terms below 4e-20 relative, far under double rounding; lanes
// beyond that (a very hard hit) go to libm.
inline void sincos_s(Pack x, Pack& s, Pack& c) {
  const __m512d ax = _mm512_abs_pd(x.v);
  if (_mm512_cmp_pd_mask(ax, _mm512_set1_pd(0.5), _CMP_GT_OQ) == 0) {
    const __m512d x2 = _mm512_mul_pd(x.v, x.v);
    // sin x = x (1 − x²/3! + x⁴/5! − … − x¹⁴/15!)
    static constexpr double kSin[8] = {1.0,
                                       -1.0 / 6.0,
                                       1.0 / 120.0,
                                       -1.0 / 5040.0,
                                       1.0 / 362880.0,
                                       -1.0 / 39916800.0,
                                       1.0 / 6227020800.0,
                                       -1.0 / 1307674368000.0};
    // cos x = 1 − x²/2! + x⁴/4! − … + x¹⁶/16!
    static constexpr double kCos[9] = {1.0,
                                       -1.0 / 2.0,
                                       1.0 / 24.0,
                                       -1.0 / 720.0,
                                       1.0 / 40320.0,
                                       -1.0 / 3628800.0,
                                       1.0 / 479001600.0,
                                       -1.0 / 87178291200.0,
                                       1.0 / 20922789888000.0};
    __m512d ps = _mm512_set1_pd(kSin[7]);
    for (int i = 6; i >= 0; --i) ps = _mm512_fmadd_pd(ps, x2, _mm512_set1_pd(kSin[i]));
    __m512d pc = _mm512_set1_pd(kCos[8]);
    for (int i = 7; i >= 0; --i) pc = _mm512_fmadd_pd(pc, x2, _mm512_set1_pd(kCos[i]));
    s = Pack(_mm512_mul_pd(x.v, ps));
    c = Pack(pc);
    return;
  }
  alignas(64) double xs[8], ss[8], cs[8];
  _mm512_store_pd(xs, x.v);
  for (int l = 0; l < 8; ++l) ss[l] = std::sin(xs[l]), cs[l] = std::cos(xs[l]);
  s = Pack(_mm512_load_pd(ss));
  c = Pack(_mm512_load_pd(cs));
}

}  // namespace
}  // namespace shellsound

#include "synthesis/nonlinear/remainder_kernel.h"

namespace shellsound {

double packed_element_remainder(const ElementRestT<Lane8>& rest, const Lane8* u, Lane8* rho, Lane8* potential) {
  Pack up[21], rp[21];
  for (int i = 0; i < 21; ++i) up[i] = ld(u[i]);
  const Pack V = element_remainder<true>(rest, up, rho ? rp : static_cast<Pack*>(nullptr));
  if (rho)
    for (int i = 0; i < 21; ++i) _mm512_store_pd(rho[i].v, rp[i].v);
  _mm512_store_pd(potential->v, V.v);
  return _mm512_reduce_add_pd(V.v);
}

}  // namespace shellsound

#pragma GCC diagnostic pop
#pragma GCC pop_options
