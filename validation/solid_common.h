#pragma once
// What the solid validation's files share: π and the printf-style formatting of one number for
// their Markdown tables.
#include <cstdio>
#include <string>

namespace shellsound {

constexpr double kPi = 3.141592653589793238462643383279502884;

inline std::string fmt(const char* f, double x) {
  char b[64];
  std::snprintf(b, sizeof b, f, x);
  return b;
}

}  // namespace shellsound
