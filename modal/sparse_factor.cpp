#include "modal/sparse_factor.h"

#include <cholmod.h>

#include <cstring>
#include <string>

#include "common/error.h"

namespace shellsound {

struct CholmodFactor::Impl {
  Kind kind;
  cholmod_common common;
  cholmod_factor* L = nullptr;
  mutable cholmod_dense* workspace_y = nullptr;
  mutable cholmod_dense* workspace_e = nullptr;
  int n = 0;
};

CholmodFactor::CholmodFactor(Kind kind) : impl_(new Impl) {
  impl_->kind = kind;
  cholmod_start(&impl_->common);
  impl_->common.print = 0;
  if (kind == Kind::simplicial_ldlt) {
    impl_->common.supernodal = CHOLMOD_SIMPLICIAL;
    impl_->common.final_ll = 0;
  } else {
    impl_->common.supernodal = CHOLMOD_SUPERNODAL;
  }
}

CholmodFactor::~CholmodFactor() {
  if (impl_->workspace_y) cholmod_free_dense(&impl_->workspace_y, &impl_->common);
  if (impl_->workspace_e) cholmod_free_dense(&impl_->workspace_e, &impl_->common);
  if (impl_->L) cholmod_free_factor(&impl_->L, &impl_->common);
  cholmod_finish(&impl_->common);
}

void CholmodFactor::factor(const Eigen::SparseMatrix<double>& A_in) {
  Eigen::SparseMatrix<double> A = A_in;  // compressed, column-major, int indices
  A.makeCompressed();
  cholmod_sparse view;
  std::memset(&view, 0, sizeof(view));
  view.nrow = view.ncol = size_t(A.rows());
  view.nzmax = size_t(A.nonZeros());
  view.p = A.outerIndexPtr();
  view.i = A.innerIndexPtr();
  view.x = A.valuePtr();
  view.stype = -1;  // symmetric, lower part used
  view.itype = CHOLMOD_INT;
  view.xtype = CHOLMOD_REAL;
  view.dtype = CHOLMOD_DOUBLE;
  view.sorted = 1;
  view.packed = 1;
  cholmod_common* c = &impl_->common;
  if (!impl_->L || impl_->n != int(A.rows())) {
    if (impl_->L) cholmod_free_factor(&impl_->L, c);
    impl_->L = cholmod_analyze(&view, c);
    if (!impl_->L) throw NumericalError("CHOLMOD analysis failed (status " + std::to_string(c->status) + ")");
    impl_->n = int(A.rows());
  }
  cholmod_factorize(&view, impl_->L, c);
  if (c->status == CHOLMOD_NOT_POSDEF || impl_->L->minor < impl_->L->n)
    throw NumericalError(std::string("CHOLMOD factorization of K - sigma M failed: ") +
                         (impl_->kind == Kind::supernodal_llt ? "not positive definite" : "zero pivot") +
                         " at column " + std::to_string(impl_->L->minor) +
                         " (a shift on an eigenvalue, or a mechanism in the mesh)");
  if (c->status < 0) throw NumericalError("CHOLMOD factorization failed (status " + std::to_string(c->status) + ")");
}

void CholmodFactor::solve(const double* b, double* x) const {
  cholmod_common* c = &impl_->common;
  cholmod_dense B;
  std::memset(&B, 0, sizeof(B));
  B.nrow = size_t(impl_->n);
  B.ncol = 1;
  B.nzmax = B.d = size_t(impl_->n);
  B.x = const_cast<double*>(b);
  B.xtype = CHOLMOD_REAL;
  B.dtype = CHOLMOD_DOUBLE;
  cholmod_dense* X = nullptr;
  // cholmod_solve2 reuses its workspaces across calls: no allocation per Lanczos step.
  if (!cholmod_solve2(CHOLMOD_A, impl_->L, &B, nullptr, &X, nullptr, &impl_->workspace_y, &impl_->workspace_e, c))
    throw NumericalError("CHOLMOD solve failed");
  std::memcpy(x, X->x, sizeof(double) * size_t(impl_->n));
  cholmod_free_dense(&X, c);
}

int CholmodFactor::negative_pivots() const {
  const cholmod_factor* L = impl_->L;
  if (!L || L->is_super || L->is_ll) throw NumericalError("negative_pivots needs a simplicial LDL' factor");
  const int* p = static_cast<const int*>(L->p);
  const double* x = static_cast<const double*>(L->x);
  int count = 0;
  for (size_t j = 0; j < L->n; ++j)
    if (x[p[j]] < 0) ++count;  // the diagonal entry D_jj is the first of column j
  return count;
}

long long CholmodFactor::factor_nonzeros() const {
  return impl_->L ? static_cast<long long>(impl_->common.lnz) : 0;
}

}  // namespace shellsound
