#include "synthesis/nonlinear/row_gather_scatter.h"

#include <immintrin.h>

#include <string>
#include <type_traits>

namespace shellsound {

namespace {

__attribute__((target("avx2,fma"))) void gather_avx2(const double* B, int n, int r, const double* q, double* out) {
  int j = 0;
  for (; j + 4 <= n; j += 4) {
    const double *b0 = B + size_t(j) * r, *b1 = b0 + r, *b2 = b1 + r, *b3 = b2 + r;
    __m256d a0 = _mm256_setzero_pd(), a1 = a0, a2 = a0, a3 = a0;
    int k = 0;
    for (; k + 4 <= r; k += 4) {
      const __m256d qv = _mm256_loadu_pd(q + k);
      a0 = _mm256_fmadd_pd(_mm256_loadu_pd(b0 + k), qv, a0);
      a1 = _mm256_fmadd_pd(_mm256_loadu_pd(b1 + k), qv, a1);
      a2 = _mm256_fmadd_pd(_mm256_loadu_pd(b2 + k), qv, a2);
      a3 = _mm256_fmadd_pd(_mm256_loadu_pd(b3 + k), qv, a3);
    }
    // Horizontal sums of the four accumulators.
    const __m256d s01 = _mm256_hadd_pd(a0, a1), s23 = _mm256_hadd_pd(a2, a3);
    const __m256d lo = _mm256_permute2f128_pd(s01, s23, 0x20), hi = _mm256_permute2f128_pd(s01, s23, 0x31);
    double s[4];
    _mm256_storeu_pd(s, _mm256_add_pd(lo, hi));
    for (; k < r; ++k) s[0] += b0[k] * q[k], s[1] += b1[k] * q[k], s[2] += b2[k] * q[k], s[3] += b3[k] * q[k];
    out[j] = s[0], out[j + 1] = s[1], out[j + 2] = s[2], out[j + 3] = s[3];
  }
  for (; j < n; ++j) {
    const double* b = B + size_t(j) * r;
    __m256d a = _mm256_setzero_pd();
    int k = 0;
    for (; k + 4 <= r; k += 4) a = _mm256_fmadd_pd(_mm256_loadu_pd(b + k), _mm256_loadu_pd(q + k), a);
    double s[4];
    _mm256_storeu_pd(s, a);
    double t = (s[0] + s[1]) + (s[2] + s[3]);
    for (; k < r; ++k) t += b[k] * q[k];
    out[j] = t;
  }
}

__attribute__((target("avx2,fma"))) void scatter_avx2(const double* B, int n, int r, const double* c, double* f) {
  int k = 0;
  for (; k + 8 <= r; k += 8) {
    __m256d f0 = _mm256_loadu_pd(f + k), f1 = _mm256_loadu_pd(f + k + 4);
    for (int j = 0; j < n; ++j) {
      const __m256d cj = _mm256_set1_pd(c[j]);
      const double* b = B + size_t(j) * r + k;
      f0 = _mm256_fmadd_pd(cj, _mm256_loadu_pd(b), f0);
      f1 = _mm256_fmadd_pd(cj, _mm256_loadu_pd(b + 4), f1);
    }
    _mm256_storeu_pd(f + k, f0);
    _mm256_storeu_pd(f + k + 4, f1);
  }
  for (; k < r; ++k) {
    double s = f[k];
    for (int j = 0; j < n; ++j) s += c[j] * B[size_t(j) * r + k];
    f[k] = s;
  }
}

// Single-precision storage: rows held as float, converted to double on load; all arithmetic in
// double.
__attribute__((target("avx2,fma"))) void gather_avx2(const float* B, int n, int r, const double* q, double* out) {
  int j = 0;
  for (; j + 4 <= n; j += 4) {
    const float *b0 = B + size_t(j) * r, *b1 = b0 + r, *b2 = b1 + r, *b3 = b2 + r;
    __m256d a0 = _mm256_setzero_pd(), a1 = a0, a2 = a0, a3 = a0;
    int k = 0;
    for (; k + 4 <= r; k += 4) {
      const __m256d qv = _mm256_loadu_pd(q + k);
      a0 = _mm256_fmadd_pd(_mm256_cvtps_pd(_mm_loadu_ps(b0 + k)), qv, a0);
      a1 = _mm256_fmadd_pd(_mm256_cvtps_pd(_mm_loadu_ps(b1 + k)), qv, a1);
      a2 = _mm256_fmadd_pd(_mm256_cvtps_pd(_mm_loadu_ps(b2 + k)), qv, a2);
      a3 = _mm256_fmadd_pd(_mm256_cvtps_pd(_mm_loadu_ps(b3 + k)), qv, a3);
    }
    const __m256d s01 = _mm256_hadd_pd(a0, a1), s23 = _mm256_hadd_pd(a2, a3);
    const __m256d lo = _mm256_permute2f128_pd(s01, s23, 0x20), hi = _mm256_permute2f128_pd(s01, s23, 0x31);
    double s[4];
    _mm256_storeu_pd(s, _mm256_add_pd(lo, hi));
    for (; k < r; ++k)
      s[0] += double(b0[k]) * q[k], s[1] += double(b1[k]) * q[k], s[2] += double(b2[k]) * q[k],
          s[3] += double(b3[k]) * q[k];
    out[j] = s[0], out[j + 1] = s[1], out[j + 2] = s[2], out[j + 3] = s[3];
  }
  for (; j < n; ++j) {
    const float* b = B + size_t(j) * r;
    __m256d a = _mm256_setzero_pd();
    int k = 0;
    for (; k + 4 <= r; k += 4) a = _mm256_fmadd_pd(_mm256_cvtps_pd(_mm_loadu_ps(b + k)), _mm256_loadu_pd(q + k), a);
    double s[4];
    _mm256_storeu_pd(s, a);
    double t = (s[0] + s[1]) + (s[2] + s[3]);
    for (; k < r; ++k) t += double(b[k]) * q[k];
    out[j] = t;
  }
}

__attribute__((target("avx2,fma"))) void scatter_avx2(const float* B, int n, int r, const double* c, double* f) {
  int k = 0;
  for (; k + 8 <= r; k += 8) {
    __m256d f0 = _mm256_loadu_pd(f + k), f1 = _mm256_loadu_pd(f + k + 4);
    for (int j = 0; j < n; ++j) {
      const __m256d cj = _mm256_set1_pd(c[j]);
      const float* b = B + size_t(j) * r + k;
      f0 = _mm256_fmadd_pd(cj, _mm256_cvtps_pd(_mm_loadu_ps(b)), f0);
      f1 = _mm256_fmadd_pd(cj, _mm256_cvtps_pd(_mm_loadu_ps(b + 4)), f1);
    }
    _mm256_storeu_pd(f + k, f0);
    _mm256_storeu_pd(f + k + 4, f1);
  }
  for (; k < r; ++k) {
    double s = f[k];
    for (int j = 0; j < n; ++j) s += c[j] * double(B[size_t(j) * r + k]);
    f[k] = s;
  }
}

// AVX-512 versions (8 doubles per vector, masked tails), for CPUs that have it. GCC 12's
// intrinsics headers fill unused lanes from _mm256_undefined_pd(), which -Wmaybe-uninitialized
// reports as a false positive; silenced for these functions only.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
// (float rows on AVX-512 go through gather_avx512_f32 below.)
__attribute__((target("avx512f,avx512vl"))) inline __m512d load8(const double* p, __mmask8 m) {
  return _mm512_maskz_loadu_pd(m, p);
}

__attribute__((target("avx512f,avx512vl"))) void gather_avx512(const double* B, int n, int r, const double* q, double* out) {
  int j = 0;
  for (; j + 4 <= n; j += 4) {
    const double *b0 = B + size_t(j) * r, *b1 = b0 + r, *b2 = b1 + r, *b3 = b2 + r;
    __m512d a0 = _mm512_setzero_pd(), a1 = a0, a2 = a0, a3 = a0;
    for (int k = 0; k < r; k += 8) {
      const __mmask8 m = r - k >= 8 ? __mmask8(0xff) : __mmask8((1u << (r - k)) - 1);
      const __m512d qv = _mm512_maskz_loadu_pd(m, q + k);
      a0 = _mm512_fmadd_pd(load8(b0 + k, m), qv, a0);
      a1 = _mm512_fmadd_pd(load8(b1 + k, m), qv, a1);
      a2 = _mm512_fmadd_pd(load8(b2 + k, m), qv, a2);
      a3 = _mm512_fmadd_pd(load8(b3 + k, m), qv, a3);
    }
    out[j] = _mm512_reduce_add_pd(a0), out[j + 1] = _mm512_reduce_add_pd(a1);
    out[j + 2] = _mm512_reduce_add_pd(a2), out[j + 3] = _mm512_reduce_add_pd(a3);
  }
  for (; j < n; ++j) {
    const double* b = B + size_t(j) * r;
    __m512d a = _mm512_setzero_pd();
    for (int k = 0; k < r; k += 8) {
      const __mmask8 m = r - k >= 8 ? __mmask8(0xff) : __mmask8((1u << (r - k)) - 1);
      a = _mm512_fmadd_pd(load8(b + k, m), _mm512_maskz_loadu_pd(m, q + k), a);
    }
    out[j] = _mm512_reduce_add_pd(a);
  }
}

// f += Bᵀ c: 32 columns at a time in four independent accumulators, so that the 21-row sums
// are not one chain of dependent FMAs (latency, not throughput, bounded the 16-column version).
__attribute__((target("avx512f,avx512vl"))) void scatter_avx512(const double* B, int n, int r, const double* c, double* f) {
  int k = 0;
  for (; k + 32 <= r; k += 32) {
    __m512d a0 = _mm512_loadu_pd(f + k), a1 = _mm512_loadu_pd(f + k + 8), a2 = _mm512_loadu_pd(f + k + 16),
            a3 = _mm512_loadu_pd(f + k + 24);
    for (int j = 0; j < n; ++j) {
      const __m512d cj = _mm512_set1_pd(c[j]);
      const double* b = B + size_t(j) * r + k;
      a0 = _mm512_fmadd_pd(cj, _mm512_loadu_pd(b), a0);
      a1 = _mm512_fmadd_pd(cj, _mm512_loadu_pd(b + 8), a1);
      a2 = _mm512_fmadd_pd(cj, _mm512_loadu_pd(b + 16), a2);
      a3 = _mm512_fmadd_pd(cj, _mm512_loadu_pd(b + 24), a3);
    }
    _mm512_storeu_pd(f + k, a0), _mm512_storeu_pd(f + k + 8, a1);
    _mm512_storeu_pd(f + k + 16, a2), _mm512_storeu_pd(f + k + 24, a3);
  }
  for (; k < r; k += 8) {
    const __mmask8 m = r - k >= 8 ? __mmask8(0xff) : __mmask8((1u << (r - k)) - 1);
    __m512d a = _mm512_maskz_loadu_pd(m, f + k);
    for (int j = 0; j < n; ++j) a = _mm512_fmadd_pd(_mm512_set1_pd(c[j]), _mm512_maskz_loadu_pd(m, B + size_t(j) * r + k), a);
    _mm512_mask_storeu_pd(f + k, m, a);
  }
}

// float32 rows on AVX-512: the arithmetic in float too (16 lanes, no conversions in the inner
// loops). Gather: u_j = Σ_k B_jk q̃_k with q̃ = float(q), four rows at a time, each row's 16 lane
// sums added in double. Scatter: the point's Bᵀ c (21 terms per column) summed in float, then
// added to f in double, so the long sum over points stays in double.
__attribute__((target("avx512f,avx512vl,avx512dq"))) inline double sum16(__m512 a) {
  return _mm512_reduce_add_pd(
      _mm512_add_pd(_mm512_cvtps_pd(_mm512_castps512_ps256(a)), _mm512_cvtps_pd(_mm512_extractf32x8_ps(a, 1))));
}
// f[0..15] += a (masked by m), in double.
__attribute__((target("avx512f,avx512vl,avx512dq"))) inline void add16(double* f, __m512 a, __mmask16 m) {
  const __mmask8 m0 = __mmask8(m), m1 = __mmask8(m >> 8);
  _mm512_mask_storeu_pd(f, m0, _mm512_add_pd(_mm512_maskz_loadu_pd(m0, f), _mm512_cvtps_pd(_mm512_castps512_ps256(a))));
  if (m1)
    _mm512_mask_storeu_pd(f + 8, m1,
                          _mm512_add_pd(_mm512_maskz_loadu_pd(m1, f + 8), _mm512_cvtps_pd(_mm512_extractf32x8_ps(a, 1))));
}

__attribute__((target("avx512f,avx512vl,avx512dq"))) void gather_avx512_f32(const float* B, int n, int r, size_t ld,
                                                                          const float* qf, double* out) {
  int j = 0;
  // Nine rows at a time (an interior element's 18 rows in two passes): nine independent
  // accumulators, one load of q per nine rows.
  for (; j + 9 <= n; j += 9) {
    const float* b = B + size_t(j) * ld;
    __m512 a[9];
    for (int i = 0; i < 9; ++i) a[i] = _mm512_setzero_ps();
    for (int k = 0; k < r; k += 16) {
      const __mmask16 m = r - k >= 16 ? __mmask16(0xffff) : __mmask16((1u << (r - k)) - 1);
      const __m512 qv = _mm512_maskz_loadu_ps(m, qf + k);
      for (int i = 0; i < 9; ++i) a[i] = _mm512_fmadd_ps(_mm512_maskz_loadu_ps(m, b + size_t(i) * ld + k), qv, a[i]);
    }
    for (int i = 0; i < 9; ++i) out[j + i] = sum16(a[i]);
  }
  for (; j + 4 <= n; j += 4) {
    const float *b0 = B + size_t(j) * ld, *b1 = b0 + ld, *b2 = b1 + ld, *b3 = b2 + ld;
    __m512 a0 = _mm512_setzero_ps(), a1 = a0, a2 = a0, a3 = a0;
    for (int k = 0; k < r; k += 16) {
      const __mmask16 m = r - k >= 16 ? __mmask16(0xffff) : __mmask16((1u << (r - k)) - 1);
      const __m512 qv = _mm512_maskz_loadu_ps(m, qf + k);
      a0 = _mm512_fmadd_ps(_mm512_maskz_loadu_ps(m, b0 + k), qv, a0);
      a1 = _mm512_fmadd_ps(_mm512_maskz_loadu_ps(m, b1 + k), qv, a1);
      a2 = _mm512_fmadd_ps(_mm512_maskz_loadu_ps(m, b2 + k), qv, a2);
      a3 = _mm512_fmadd_ps(_mm512_maskz_loadu_ps(m, b3 + k), qv, a3);
    }
    out[j] = sum16(a0), out[j + 1] = sum16(a1), out[j + 2] = sum16(a2), out[j + 3] = sum16(a3);
  }
  for (; j < n; ++j) {
    const float* b = B + size_t(j) * ld;
    __m512 a = _mm512_setzero_ps();
    for (int k = 0; k < r; k += 16) {
      const __mmask16 m = r - k >= 16 ? __mmask16(0xffff) : __mmask16((1u << (r - k)) - 1);
      a = _mm512_fmadd_ps(_mm512_maskz_loadu_ps(m, b + k), _mm512_maskz_loadu_ps(m, qf + k), a);
    }
    out[j] = sum16(a);
  }
}

__attribute__((target("avx512f,avx512vl,avx512dq"))) void scatter_avx512_f32(const float* B, int n, int r, size_t ld,
                                                                           const double* c, double* f) {
  __m512 cf[21];
  for (int j = 0; j < n; ++j) cf[j] = _mm512_set1_ps(float(c[j]));
  int k = 0;
  for (; k + 64 <= r; k += 64) {
    __m512 a0 = _mm512_setzero_ps(), a1 = a0, a2 = a0, a3 = a0;
    for (int j = 0; j < n; ++j) {
      const float* b = B + size_t(j) * ld + k;
      a0 = _mm512_fmadd_ps(cf[j], _mm512_loadu_ps(b), a0);
      a1 = _mm512_fmadd_ps(cf[j], _mm512_loadu_ps(b + 16), a1);
      a2 = _mm512_fmadd_ps(cf[j], _mm512_loadu_ps(b + 32), a2);
      a3 = _mm512_fmadd_ps(cf[j], _mm512_loadu_ps(b + 48), a3);
    }
    add16(f + k, a0, 0xffff), add16(f + k + 16, a1, 0xffff), add16(f + k + 32, a2, 0xffff), add16(f + k + 48, a3, 0xffff);
  }
  for (; k < r; k += 16) {  // the last columns: three accumulators over the rows, for the same reason
    const __mmask16 m = r - k >= 16 ? __mmask16(0xffff) : __mmask16((1u << (r - k)) - 1);
    __m512 a0 = _mm512_setzero_ps(), a1 = a0, a2 = a0;
    int j = 0;
    for (; j + 3 <= n; j += 3) {
      a0 = _mm512_fmadd_ps(cf[j], _mm512_maskz_loadu_ps(m, B + size_t(j) * ld + k), a0);
      a1 = _mm512_fmadd_ps(cf[j + 1], _mm512_maskz_loadu_ps(m, B + size_t(j + 1) * ld + k), a1);
      a2 = _mm512_fmadd_ps(cf[j + 2], _mm512_maskz_loadu_ps(m, B + size_t(j + 2) * ld + k), a2);
    }
    for (; j < n; ++j) a0 = _mm512_fmadd_ps(cf[j], _mm512_maskz_loadu_ps(m, B + size_t(j) * ld + k), a0);
    add16(f + k, _mm512_add_ps(_mm512_add_ps(a0, a1), a2), m);
  }
}

#pragma GCC diagnostic pop

template <class T>
void gather_scalar(const T* B, int n, int r, const double* q, double* out) {
  for (int j = 0; j < n; ++j) {
    double s = 0;
    for (int k = 0; k < r; ++k) s += double(B[size_t(j) * r + k]) * q[k];
    out[j] = s;
  }
}
template <class T>
void scatter_scalar(const T* B, int n, int r, const double* c, double* f) {
  for (int j = 0; j < n; ++j)
    for (int k = 0; k < r; ++k) f[k] += c[j] * double(B[size_t(j) * r + k]);
}

// Static initializers may run before libgcc has probed the CPU: probe explicitly.
bool cpu_has(const char* what) {
  __builtin_cpu_init();
  if (std::string(what) == "avx2") return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl");
}
const bool kHaveAvx2 = cpu_has("avx2");

}  // namespace

const bool kHaveAvx512 = cpu_has("avx512");

template <class T>
void gather_rows(const T* B, int n, int r, const double* q, double* out) {
  if constexpr (std::is_same_v<T, double>)
    if (kHaveAvx512) return gather_avx512(B, n, r, q, out);
  if (kHaveAvx2) gather_avx2(B, n, r, q, out);
  else gather_scalar(B, n, r, q, out);
}
template <class T>
size_t cubature_row_stride(int r) {
  if (std::is_same_v<T, float> && kHaveAvx512) return (size_t(r) + 15) / 16 * 16;
  return size_t(r);
}
template <class T>
void gather_point(const T* B, int n, int r, size_t ld, const double* q, const float* qf, double* out) {
  if constexpr (std::is_same_v<T, float>)
    if (kHaveAvx512) return gather_avx512_f32(B, n, r, ld, qf, out);
  gather_rows(B, n, r, q, out);
}
template <class T>
void scatter_rows(const T* B, int n, int r, size_t ld, const double* c, double* f) {
  if (kHaveAvx512) {
    if constexpr (std::is_same_v<T, float>) scatter_avx512_f32(B, n, r, ld, c, f);
    else scatter_avx512(B, n, r, c, f);
  }
  else if (kHaveAvx2) scatter_avx2(B, n, r, c, f);
  else scatter_scalar(B, n, r, c, f);
}

// The instantiations the remainders use (exact_remainder.cpp, cubature_remainder.cpp).
template void gather_rows<double>(const double*, int, int, const double*, double*);
template size_t cubature_row_stride<double>(int);
template size_t cubature_row_stride<float>(int);
template void gather_point<double>(const double*, int, int, size_t, const double*, const float*, double*);
template void gather_point<float>(const float*, int, int, size_t, const double*, const float*, double*);
template void scatter_rows<double>(const double*, int, int, size_t, const double*, double*);
template void scatter_rows<float>(const float*, int, int, size_t, const double*, double*);

}  // namespace shellsound
