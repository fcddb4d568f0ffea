// Compact FFAT maps (make_compact, docs/theory.md §2.5): every map of a file or of a transfer's
// sidecar directory made compact as `shellsound transfer` does (bicubic on the coarsest subgrid
// that holds Ψ1 and the innermost pressure to the tolerance, 32-bit floats), written out, and
// timed against the bilinear maps in the same process:
//
//   ./build/benchmarks/bench_ffat_compact MAPS [OUT.ffat.h5] [TOLERANCE=1e-3]
//
// MAPS: a *.ffat.h5 file, or a `*.partial/` sidecar of mode_*.h5 files (a run's finished modes).
// Prints the bytes of Ψ stored before and after, the largest compaction error over the maps, the
// file sizes, and the evaluation time per mode and point of both forms (median of 5, the
// machine's load beside it). The held-out directions of a transfer are not in the files, so the
// check here is the subgrid's dropped nodes (the transfer adds its 48 held-out directions).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <random>
#include <string>
#include <vector>

#include "acoustics/ffat_map.h"
#include "bench_util.h"
#include "common/h5.h"

using namespace shellsound;
using namespace shellsound::acoustics;
namespace fs = std::filesystem;

namespace {

std::vector<FfatModeMap> read_maps(const std::string& path) {
  std::vector<FfatModeMap> maps;
  if (fs::is_directory(path)) {
    std::vector<std::string> files;
    for (const auto& e : fs::directory_iterator(path))
      if (e.path().filename().string().rfind("mode_", 0) == 0) files.push_back(e.path().string());
    std::sort(files.begin(), files.end());
    for (const auto& f : files) maps.push_back(read_ffat_mode(h5::File::open_read(f), 0));
  } else {
    maps = read_ffat_file(path).modes;
  }
  return maps;
}

// Seconds per mode and point over `points` directions at 2 m.
double seconds_per_evaluation(const std::vector<FfatModeMap>& maps, const std::vector<Eigen::Vector3d>& points) {
  std::vector<double> runs;
  std::complex<double> sink = 0;
  for (int r = 0; r < 5; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    for (const auto& m : maps)
      for (const auto& x : points) sink += m.pressure(x);
    runs.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() /
                   double(maps.size() * points.size()));
  }
  if (!std::isfinite(std::abs(sink))) std::cerr << "non-finite pressure\n";
  return bench::median(runs);
}

long long psi_values(const std::vector<FfatModeMap>& maps) {
  long long n = 0;
  for (const auto& m : maps) n += (long long)m.terms() * (long long)m.theta.size() * (long long)m.phi.size();
  return n;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << "usage: bench_ffat_compact MAPS [OUT.ffat.h5] [TOLERANCE=1e-3]\n";
    return 2;
  }
  const std::string in = argv[1], out = argc > 2 ? argv[2] : "";
  const double tolerance = argc > 3 ? std::stod(argv[3]) : 1e-3;
  const std::vector<FfatModeMap> fine = read_maps(in);
  std::vector<FfatModeMap> compact = fine;
  double worst = 0;
  int coarser = 0;
  for (auto& m : compact) {
    const size_t nodes = m.theta.size() * m.phi.size();
    worst = std::max(worst, make_compact(&m, {}, {}, tolerance));
    coarser += m.theta.size() * m.phi.size() < nodes;
  }
  std::mt19937 rng(1);
  std::normal_distribution<double> normal;
  std::vector<Eigen::Vector3d> points(2000);
  for (auto& x : points) x = 2.0 * Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized();
  const double t_fine = seconds_per_evaluation(fine, points), t_compact = seconds_per_evaluation(compact, points);
  std::printf("load %s\n", bench::loadavg().c_str());
  std::printf("%zu maps: %lld values of psi (%.1f MB as complex doubles) -> %lld (%.1f MB as complex floats); %d of "
              "them on a coarser grid; largest compaction error %.2e (tolerance %.0e)\n",
              fine.size(), psi_values(fine), 16e-6 * double(psi_values(fine)), psi_values(compact),
              8e-6 * double(psi_values(compact)), coarser, worst, tolerance);
  std::printf("evaluation per mode and point: bilinear %.3f us, compact bicubic %.3f us (%.2fx)\n", 1e6 * t_fine,
              1e6 * t_compact, t_compact / t_fine);
  if (!out.empty()) {
    FfatMaps maps;
    maps.center = Eigen::Vector3d::Zero();
    maps.bounding_radius = HUGE_VAL;  // the file needs one inside every map's innermost radius
    for (const auto& m : compact) maps.bounding_radius = std::min(maps.bounding_radius, 0.999 * m.radii.front());
    maps.modes = compact;
    maps.radiation_damping.assign(compact.size(), 0.0);
    maps.source_modes_sha256 = "benchmark";
    maps.code_version = "benchmark";
    write_ffat_file(maps, out);
    std::printf("wrote %s: %.1f MB\n", out.c_str(), double(fs::file_size(out)) / 1e6);
  }
  return 0;
}
