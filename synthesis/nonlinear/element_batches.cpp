#include "synthesis/nonlinear/element_batches.h"

#include <cstddef>

namespace shellsound {

namespace {

bool has_all_flaps(const ShellElementRest& r) { return r.has_flap[0] && r.has_flap[1] && r.has_flap[2]; }

}  // namespace

// ElementRestT<F> is F fields, then has_flap, then ShellBendingRestT<F> (F fields only): both
// runs of F are copied lane by lane.
ElementRestT<Lane8> pack_rests(const ShellElementRest* const rests[8]) {
  constexpr size_t head = offsetof(ShellElementRest, has_flap) / sizeof(double);
  constexpr size_t tail = sizeof(ShellBendingRest) / sizeof(double);
  static_assert(offsetof(ElementRestT<Lane8>, has_flap) == head * sizeof(Lane8), "rest layout");
  static_assert(sizeof(ShellBendingRestT<Lane8>) == tail * sizeof(Lane8), "bending rest layout");
  ElementRestT<Lane8> out;
  for (int l = 0; l < 8; ++l) {
    const double* src = &rests[l]->x[0][0];
    Lane8* dst = &out.x[0][0];
    for (size_t i = 0; i < head; ++i) dst[i].v[l] = src[i];
    src = &rests[l]->bend.c[0];
    dst = &out.bend.c[0];
    for (size_t i = 0; i < tail; ++i) dst[i].v[l] = src[i];
  }
  for (int k = 0; k < 3; ++k) out.has_flap[k] = 1;
  return out;
}

ElementBatches make_batches(const ShellRemainderKernel& kernel, const std::vector<int>& elements) {
  ElementBatches b;
  std::vector<int> full, rest;
  for (size_t i = 0; i < elements.size(); ++i)
    (has_all_flaps(kernel.rest(elements[i])) ? full : rest).push_back(int(i));
  const size_t batched = full.size() / 8 * 8;
  b.order.assign(full.begin(), full.begin() + std::ptrdiff_t(batched));
  b.order.insert(b.order.end(), full.begin() + std::ptrdiff_t(batched), full.end());
  b.order.insert(b.order.end(), rest.begin(), rest.end());
  for (size_t i = 0; i < batched; i += 8) {
    const ShellElementRest* eight[8];
    for (int l = 0; l < 8; ++l) eight[l] = &kernel.rest(elements[size_t(b.order[i + size_t(l)])]);
    b.packed.push_back(pack_rests(eight));
  }
  return b;
}

}  // namespace shellsound
