#include "synthesis/nonlinear/reduced_forces.h"

#include <immintrin.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <type_traits>
#include <vector>

#include "common/error.h"
#include "synthesis/nonlinear/element_batches.h"
#include "synthesis/nonlinear/element_kernel.h"
#include "synthesis/nonlinear/row_gather_scatter.h"

namespace shellsound {

namespace {

// ---------------------------------------------------------------------------------------------
// The cubature remainder. Layout: arena_ holds, point after point, that point's used rows of U
// (n_p ≤ 18 rows × r values, row-major, 64-byte aligned starts); rest_ the points' rest data in
// the same order; slots_ which local slot each row feeds. One evaluation streams arena_ once.
//
// The rows are stored relative to the element's first vertex: for vertex slot s, U_s − U_{s mod 3}
// (slots 0–2 are that vertex's x, y, z), so the element sees u' = u − t with t its first vertex's
// displacement. Nothing changes in exact arithmetic: the element energy is invariant under
// translation, K_e annihilates translations, so ρ(u') = ρ(u), and Σ_{s ≡ c} ρ_s = 0 for each
// component c, so Σ_s U_sᵀ ρ_s = Σ_{s ≥ 3} (U_s − U_{s mod 3})ᵀ ρ_s. Slots 0–2 are then zero and
// not stored: 18 rows instead of 21, 14 % less to stream per evaluation. The differences of
// neighbouring rows are also smaller than the rows, so float32 rounds them less in absolute terms.
// ---------------------------------------------------------------------------------------------
constexpr int kFirstStoredSlot = 3;  // slots 0..2 (first vertex) are zero in the relative rows
template <class T>
class CubatureRemainder final : public ReducedRemainder {
 public:
  CubatureRemainder(const ModalModel& model, const ReducedBasis& basis, const CubatureRule& rule) : r_(basis.dimension()) {
    if (rule.elements.size() != rule.weights.size())
      throw InputError("cubature rule: " + std::to_string(rule.elements.size()) + " elements but " +
                           std::to_string(rule.weights.size()) + " weights",
                       "retrain it with `shellsound cubature`");
    if (rule.num_modes != 0 && rule.num_modes != r_)
      throw InputError("cubature rule trained for r = " + std::to_string(rule.num_modes) +
                           " modes, the reduced basis has " + std::to_string(r_),
                       "use the same number of modes as the cubature file (or retrain with `shellsound cubature "
                       "--modes " + std::to_string(r_) + "`)");
    if (!rule.mode_index.empty() && rule.mode_index != basis.mode_index)
      throw InputError("cubature rule trained for another basis (its mode list differs from the basis's)",
                       "retrain it with `shellsound cubature` for this basis");
    const ShellRemainderKernel kernel(model);
    if (basis.U.rows() != kernel.num_dofs())
      throw InputError("reduced basis has " + std::to_string(basis.U.rows()) + " rows, the shell model has " +
                           std::to_string(kernel.num_dofs()) + " dofs",
                       "build the basis with modal_basis() from the same modal model");
    const size_t stride_align = 64 / sizeof(T);  // values per 64 bytes
    size_t total = 0;
    for (size_t p = 0; p < rule.elements.size(); ++p) {
      const int e = rule.elements[p];
      if (e < 0 || e >= kernel.num_elements())
        throw InputError("cubature rule: element " + std::to_string(e) + " is out of range (the model has " +
                             std::to_string(kernel.num_elements()) + " elements)",
                         "retrain it with `shellsound cubature` for this model");
    }
    // Points in batch order (synthesis/nonlinear/remainder_kernel.h): batches_.order[i] is a rule index.
    batches_ = make_batches(kernel, rule.elements);
    std::vector<int> elements(rule.elements.size());  // points_[i]'s element
    for (size_t i = 0; i < batches_.order.size(); ++i) {
      const size_t p = size_t(batches_.order[i]);
      const int e = rule.elements[p];
      elements[i] = e;
      if (!(rule.weights[p] >= 0) || !std::isfinite(rule.weights[p]))
        throw InputError("cubature rule: weight " + std::to_string(p) + " is negative or not finite",
                         "retrain it with `shellsound cubature`");
      Point pt;
      pt.weight = rule.weights[p];
      pt.offset = total;
      const std::array<int, 21>& dofs = kernel.element_dofs(e);
      for (int slot = kFirstStoredSlot; slot < 21; ++slot)
        if (dofs[size_t(slot)] >= 0) pt.slots[pt.rows++] = slot;
      total += (size_t(pt.rows) * ld_ + stride_align - 1) / stride_align * stride_align;
      points_.push_back(pt);
      rest_.push_back(kernel.rest(e));
    }
    arena_storage_.assign(total + stride_align, 0.0);
    // 64-byte aligned base.
    const size_t mis = (reinterpret_cast<uintptr_t>(arena_storage_.data()) / sizeof(T)) % stride_align;
    arena_ = arena_storage_.data() + (mis ? stride_align - mis : 0);
    for (size_t p = 0; p < points_.size(); ++p) {
      const std::array<int, 21>& dofs = kernel.element_dofs(elements[p]);
      T* B = arena_ + points_[p].offset;
      for (int j = 0; j < points_[p].rows; ++j) {
        const int slot = points_[p].slots[j], dof = dofs[size_t(slot)];
        // Vertex slots relative to the element's first vertex (slots 0–2: its x, y, z); the
        // director angles (slots 18–20) as they are.
        const int origin = slot < 18 ? dofs[size_t(slot % 3)] : -1;
        for (int k = 0; k < r_; ++k)
          B[size_t(j) * ld_ + size_t(k)] = T(basis.U(dof, k) - (origin >= 0 ? basis.U(origin, k) : 0.0));
      }
    }
  }
  int dimension() const override { return r_; }
  double evaluate(const Eigen::VectorXd& q, Eigen::VectorXd* force) const override {
    if (force) force->setZero(r_);
    double V = 0, rows[21], u[21], rho[21], c[21];
    std::vector<float> qf;
    if constexpr (std::is_same_v<T, float>) qf.assign(q.data(), q.data() + r_);
    size_t p = 0;
    if (kHaveAvx512) {
      alignas(64) Lane8 u8[21], rho8[21], V8;
      for (size_t b = 0; b < batches_.packed.size(); ++b) {
        for (int l = 0; l < 8; ++l) {
          const Point& pt = points_[8 * b + size_t(l)];
          gather_point(arena_ + pt.offset, pt.rows, r_, ld_, q.data(), qf.data(), rows);  // 18 rows, slots 3..20
          for (int j = 0; j < kFirstStoredSlot; ++j) u8[j].v[l] = 0.0;
          for (int j = kFirstStoredSlot; j < 21; ++j) u8[j].v[l] = rows[j - kFirstStoredSlot];
        }
        packed_element_remainder(batches_.packed[b], u8, force ? rho8 : nullptr, &V8);
        for (int l = 0; l < 8; ++l) V += points_[8 * b + size_t(l)].weight * V8.v[l];
        if (!force) continue;
        for (int l = 0; l < 8; ++l) {
          const Point& pt = points_[8 * b + size_t(l)];
          for (int j = kFirstStoredSlot; j < 21; ++j) c[j - kFirstStoredSlot] = pt.weight * rho8[j].v[l];
          scatter_rows(arena_ + pt.offset, pt.rows, r_, ld_, c, force->data());
        }
      }
      p = 8 * batches_.packed.size();
    }
    for (; p < points_.size(); ++p) {
      const Point& pt = points_[p];
      const T* B = arena_ + pt.offset;
      gather_point(B, pt.rows, r_, ld_, q.data(), qf.data(), rows);
      // Ask for the next point's rows now, so that memory works while the kernel computes.
      if (p + 1 < points_.size()) prefetch_points(p + 1, 1);
      for (int i = 0; i < 21; ++i) u[i] = 0.0;
      for (int j = 0; j < pt.rows; ++j) u[pt.slots[j]] = rows[j];
      V += pt.weight * ShellRemainderKernel::remainder(rest_[p], u, force ? rho : nullptr);
      if (!force) continue;
      for (int j = 0; j < pt.rows; ++j) c[j] = pt.weight * rho[pt.slots[j]];
      scatter_rows(B, pt.rows, r_, ld_, c, force->data());
    }
    return V;
  }

 private:
  struct Point {
    size_t offset = 0;
    int rows = 0;
    int slots[21];
    double weight = 0;
  };
  // Points first .. first + count − 1 into L2 while the kernel computes.
  void prefetch_points(size_t first, size_t count) const {
    for (size_t p = first; p < std::min(first + count, points_.size()); ++p) {
      const char* next = reinterpret_cast<const char*>(arena_ + points_[p].offset);
      const size_t bytes = size_t(points_[p].rows) * ld_ * sizeof(T);
      for (size_t b = 0; b < bytes; b += 64) _mm_prefetch(next + b, _MM_HINT_T1);
    }
  }

  int r_;
  size_t ld_ = cubature_row_stride<T>(r_);  // row stride in the arena
  std::vector<Point> points_;  // in batch order
  ElementBatches batches_;
  std::vector<ShellElementRest> rest_;
  std::vector<T> arena_storage_;
  T* arena_ = nullptr;
};

}  // namespace

std::unique_ptr<ReducedRemainder> make_cubature_remainder(const ModalModel& model, const ReducedBasis& basis,
                                                          const CubatureRule& rule, CubatureStorage storage) {
  if (storage == CubatureStorage::float32) return std::make_unique<CubatureRemainder<float>>(model, basis, rule);
  return std::make_unique<CubatureRemainder<double>>(model, basis, rule);
}

}  // namespace shellsound
