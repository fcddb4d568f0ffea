#include "synthesis/planner.h"

#include <cstdio>

#include "common/format.h"

namespace shellsound {

double Plan::estimated_seconds() const {
  double t = 0;
  for (const auto& s : steps) t += s.estimated_seconds;
  return t;
}

std::string Plan::describe() const {
  std::string out;
  char line[1200];
  for (const auto& s : steps) {
    std::snprintf(line, sizeof line, "  %-10s %-10s %-8s %s\n  %-10s %-10s %-8s   because %s%s\n", s.object.c_str(),
                  s.stage.c_str(), s.action.c_str(), s.detail.c_str(), "", "", "", s.reason.c_str(),
                  s.estimated_seconds > 0 ? (" (about " + fmt("%.0f", s.estimated_seconds) + " s)").c_str() : "");
    out += line;
  }
  for (const auto& w : warnings) out += "  warning: " + w + "\n";
  std::snprintf(line, sizeof line, "  estimated time: about %.0f s\n", estimated_seconds());
  out += line;
  return out;
}

}  // namespace shellsound
