#pragma once
// Numbers as text for messages, plans and reports.
#include <cstdio>
#include <sstream>
#include <string>

namespace shellsound {

// One number through a printf format: fmt("%.3g", x).
inline std::string fmt(const char* printf_format, double value) {
  char text[64];
  std::snprintf(text, sizeof text, printf_format, value);
  return text;
}

// Four significant digits, as an ostream writes them (0.1, 2.5e-05): for sizes in error messages.
inline std::string short_number(double x) {
  std::ostringstream s;
  s.precision(4);
  s << x;
  return s.str();
}

}  // namespace shellsound
