#pragma once
// Shared by the benchmarks: the median of repeated timings and the machine's load (this machine is
// shared, so every figure is reported with it).
#include <algorithm>
#include <fstream>
#include <string>
#include <vector>

namespace shellsound::bench {

inline double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

inline std::string loadavg() {
  std::ifstream in("/proc/loadavg");
  std::string a, b, c;
  in >> a >> b >> c;
  return a + " " + b + " " + c;
}

}  // namespace shellsound::bench
