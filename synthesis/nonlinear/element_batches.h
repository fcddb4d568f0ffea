#pragma once
// Packed evaluation: elements with three flaps (all but the boundary's) go through the AVX-512
// kernel (packed_element_remainder) eight at a time; a batch's rest data is the eight elements'
// fields side by side. Both remainders (exact_remainder.cpp, cubature_remainder.cpp) order their
// elements this way.
#include <vector>

#include "synthesis/nonlinear/element_kernel.h"

namespace shellsound {

// Eight elements' rest data side by side (all must have three flaps).
ElementRestT<Lane8> pack_rests(const ShellElementRest* const rests[8]);

// The order in which to evaluate `elements` (batched ones first) and the batches' rest data:
// positions 0 .. 8·packed.size() − 1 of `order` are the packed batches, in order.
struct ElementBatches {
  std::vector<int> order;
  std::vector<ElementRestT<Lane8>> packed;
};
ElementBatches make_batches(const ShellRemainderKernel& kernel, const std::vector<int>& elements);

}  // namespace shellsound
