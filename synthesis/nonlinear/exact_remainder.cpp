#include "synthesis/nonlinear/reduced_forces.h"

#include <string>
#include <vector>

#include "common/error.h"
#include "synthesis/nonlinear/element_batches.h"
#include "synthesis/nonlinear/element_kernel.h"
#include "synthesis/nonlinear/row_gather_scatter.h"

namespace shellsound {

namespace {

// ---------------------------------------------------------------------------------------------
// The exact remainder: all elements, weight 1, through the full displacement u = U q.
// ---------------------------------------------------------------------------------------------
class ExactRemainder final : public ReducedRemainder {
 public:
  ExactRemainder(const ModalModel& model, const ReducedBasis& basis) : kernel_(model), U_(basis.U) {
    if (U_.rows() != kernel_.num_dofs())
      throw InputError("reduced basis has " + std::to_string(U_.rows()) + " rows, the shell model has " +
                           std::to_string(kernel_.num_dofs()) + " dofs",
                       "build the basis with modal_basis() from the same modal model");
    std::vector<int> all(size_t(kernel_.num_elements()));
    for (int e = 0; e < kernel_.num_elements(); ++e) all[size_t(e)] = e;
    batches_ = make_batches(kernel_, all);
  }
  int dimension() const override { return int(U_.cols()); }
  // u = U q and force = Uᵀ g with the same row kernels as the cubature (U row-major).
  double evaluate(const Eigen::VectorXd& q, Eigen::VectorXd* force) const override {
    const int r = int(U_.cols()), n = int(U_.rows());
    Eigen::VectorXd u(n);
    gather_rows(U_.data(), n, r, q.data(), u.data());
    Eigen::VectorXd g;
    if (force) g = Eigen::VectorXd::Zero(n);
    double V = 0, ue[21], rho[21];
    size_t i = 0;
    if (kHaveAvx512) {
      alignas(64) Lane8 u8[21], rho8[21], V8;
      for (size_t b = 0; b < batches_.packed.size(); ++b) {
        for (int l = 0; l < 8; ++l) {
          const std::array<int, 21>& dofs = kernel_.element_dofs(batches_.order[8 * b + size_t(l)]);
          for (int j = 0; j < 21; ++j) u8[j].v[l] = u[dofs[size_t(j)]];  // all 21 slots used
        }
        V += packed_element_remainder(batches_.packed[b], u8, force ? rho8 : nullptr, &V8);
        if (!force) continue;
        for (int l = 0; l < 8; ++l) {
          const std::array<int, 21>& dofs = kernel_.element_dofs(batches_.order[8 * b + size_t(l)]);
          for (int j = 0; j < 21; ++j) g[dofs[size_t(j)]] += rho8[j].v[l];
        }
      }
      i = 8 * batches_.packed.size();
    }
    for (; i < batches_.order.size(); ++i) {
      const int e = batches_.order[i];
      const std::array<int, 21>& dofs = kernel_.element_dofs(e);
      for (int j = 0; j < 21; ++j) ue[j] = dofs[size_t(j)] >= 0 ? u[dofs[size_t(j)]] : 0.0;
      V += ShellRemainderKernel::remainder(kernel_.rest(e), ue, force ? rho : nullptr);
      if (force)
        for (int j = 0; j < 21; ++j)
          if (dofs[size_t(j)] >= 0) g[dofs[size_t(j)]] += rho[j];
    }
    if (force) {
      force->setZero(r);
      scatter_rows(U_.data(), n, r, size_t(r), g.data(), force->data());
    }
    return V;
  }

 private:
  ShellRemainderKernel kernel_;
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> U_;
  ElementBatches batches_;  // all elements (order[i] is an element index)
};

}  // namespace

std::unique_ptr<ReducedRemainder> make_exact_remainder(const ModalModel& model, const ReducedBasis& basis) {
  return std::make_unique<ExactRemainder>(model, basis);
}

}  // namespace shellsound
