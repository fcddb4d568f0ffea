#pragma once
// Gather u = B q and scatter f += Bᵀ c for a block of rows B of the reduced basis (n rows of r
// values, row-major): the exact remainder's u = U q and force = Uᵀ g over all rows, and each
// cubature point's u_e = U_e q and force += w U_eᵀ ρ over its rows. AVX-512 or AVX2/FMA versions
// when the CPU has them (the build targets baseline x86-64; those functions carry their own target
// attributes and are chosen at run time), else scalar. T is double or float (the row storage).
#include <cstddef>

namespace shellsound {

// The CPU has AVX-512F and AVX-512VL (probed once, at static initialization): selects the AVX-512
// gathers and scatters, and the remainders' packed element kernel (remainder_kernel_avx512.cpp).
extern const bool kHaveAvx512;

// out = B q, B of stride r.
template <class T>
void gather_rows(const T* B, int n, int r, const double* q, double* out);
// The row stride of a cubature point's rows: float rows on AVX-512 start on 64-byte lines (r
// rounded up to 16 values), so that no 16-lane load straddles two lines; otherwise r.
template <class T>
size_t cubature_row_stride(int r);
// A cubature point's gather: float rows on AVX-512 use float arithmetic, with qf = float(q).
// ld is cubature_row_stride<T>(r).
template <class T>
void gather_point(const T* B, int n, int r, size_t ld, const double* q, const float* qf, double* out);
// f += Bᵀ c; ld as for gather_point (the rows of the exact remainder's U have stride r).
template <class T>
void scatter_rows(const T* B, int n, int r, size_t ld, const double* c, double* f);

}  // namespace shellsound
