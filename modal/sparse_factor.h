#pragma once
// Sparse symmetric factorizations behind the shift-invert eigen-solve, through CHOLMOD
// (SuiteSparse, on OpenBLAS): supernodal LLᵀ for positive-definite K - σM (shift below the
// spectrum) and simplicial LDLᵀ for indefinite ones (shift inside it), whose pivots also give
// the inertia — the number of eigenvalues below σ (Sylvester's law).
#include <Eigen/SparseCore>
#include <memory>

namespace shellsound {

class CholmodFactor {
 public:
  enum class Kind { supernodal_llt, simplicial_ldlt };
  explicit CholmodFactor(Kind kind);
  ~CholmodFactor();
  CholmodFactor(const CholmodFactor&) = delete;
  CholmodFactor& operator=(const CholmodFactor&) = delete;

  // Factorizes the symmetric matrix A (only its lower triangle is read). Throws NumericalError
  // when A is not positive definite (LLᵀ) or has a zero pivot (LDLᵀ).
  void factor(const Eigen::SparseMatrix<double>& A);
  void solve(const double* b, double* x) const;
  // Negative pivots of D (simplicial LDLᵀ only).
  int negative_pivots() const;
  long long factor_nonzeros() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace shellsound
