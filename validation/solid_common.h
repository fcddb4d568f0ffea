#pragma once
// What the solid validation's files share: π, and fmt (common/format.h) for their Markdown tables.
#include "common/format.h"

namespace shellsound {

constexpr double kPi = 3.141592653589793238462643383279502884;

}  // namespace shellsound
