#include "validation/fallback_check.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>

#include "acoustics/ffat_map.h"
#include "acoustics/radiation_estimate.h"
#include "acoustics/source_hash.h"
#include "common/error.h"
#include "modal/modal_model.h"

namespace shellsound {
namespace {

// 48 directions drawn once (fixed seed), as the transfer's held-out checks are.
std::vector<Eigen::Vector3d> held_out_directions() {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> g;
  std::vector<Eigen::Vector3d> d;
  for (int i = 0; i < 48; ++i) {
    Eigen::Vector3d v(g(rng), g(rng), g(rng));
    d.push_back(v.normalized());
  }
  return d;
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const double x = p * double(v.size() - 1);
  const size_t i = size_t(x);
  return i + 1 < v.size() ? v[i] + (x - double(i)) * (v[i + 1] - v[i]) : v.back();
}

}  // namespace

std::vector<FallbackCheckRow> run_fallback_check(const std::vector<std::string>& models, const std::vector<std::string>& maps) {
  if (models.empty() || models.size() != maps.size())
    throw InputError("validate fallback needs as many --maps as --models (" + std::to_string(models.size()) + " and " +
                         std::to_string(maps.size()) + ")",
                     "pass each modal file with --models and its FFAT file, in the same order, with --maps");
  std::vector<FallbackCheckRow> rows;
  const std::vector<Eigen::Vector3d> directions = held_out_directions();
  for (size_t p = 0; p < models.size(); ++p) {
    const ModalModel model = read_modal_model(models[p]);
    const acoustics::FfatMaps f = acoustics::read_ffat_file(maps[p]);
    acoustics::require_ffat_source(f, source_modes_sha256(model), maps[p]);
    acoustics::RadiationEstimateOptions o;
    o.sound_speed = f.sound_speed, o.air_density = f.air_density;
    const acoustics::RadiationEstimate estimate(model, f.center, o);
    const Eigen::VectorXd d_rad = estimate.radiation_dampings();
    std::string stem = std::filesystem::path(models[p]).filename().string();
    stem = stem.substr(0, stem.find('.'));
    const int n = std::min(model.num_modes(), int(f.modes.size()));
    for (int i = 0; i < n; ++i) {
      FallbackCheckRow r;
      r.object = stem;
      r.mode = i;
      r.frequency_hz = model.frequency_hz(i);
      const double k = std::sqrt(model.eigenvalues[i]) / f.sound_speed;
      r.ka = k * estimate.radius();
      r.map_damping = f.radiation_damping[size_t(i)];
      r.estimate_damping = d_rad[i];
      r.calibration_db = estimate.calibration_db(r.ka);
      r.power_error_db = 10 * std::log10(r.estimate_damping / r.map_damping);
      // Far field at R = 1000 a: both expansions' leading term.
      const double R = 1000 * estimate.radius();
      double sum = 0;
      for (const Eigen::Vector3d& d : directions) {
        const double pe = std::abs(estimate.pressure(i, f.center + R * d)), pm = std::abs(f.modes[size_t(i)].pressure(R * d));
        const double e = 20 * std::log10(std::max(pe, 1e-300) / std::max(pm, 1e-300));
        sum += e * e;
      }
      r.direction_error_db = std::sqrt(sum / double(directions.size()));
      rows.push_back(r);
    }
  }
  return rows;
}

std::string fallback_check_csv(const std::vector<FallbackCheckRow>& rows) {
  std::string s = "object,mode,frequency_hz,ka,map_damping,estimate_damping,calibration_db,power_error_db,direction_rms_error_db\n";
  char line[300];
  for (const auto& r : rows) {
    std::snprintf(line, sizeof line, "%s,%d,%.3f,%.4f,%.6e,%.6e,%.3f,%.3f,%.3f\n", r.object.c_str(), r.mode, r.frequency_hz,
                  r.ka, r.map_damping, r.estimate_damping, r.calibration_db, r.power_error_db, r.direction_error_db);
    s += line;
  }
  return s;
}

std::string fallback_check_markdown(const std::vector<FallbackCheckRow>& rows) {
  std::string s =
      "# The transfer fallback against the FEM maps\n\n"
      "Per mode: the radiated power's error 10 log10(d_rad estimate / d_rad map), and the rms over 48 fixed "
      "directions of the far field's level error 20 log10(|p estimate| / |p map|) (dB).\n\n"
      "| object | ka | modes | power error: median | 10th pct | 90th pct | direction rms: median | 90th pct |\n"
      "|---|---|---|---|---|---|---|---|\n";
  std::vector<std::string> objects;
  for (const auto& r : rows)
    if (std::find(objects.begin(), objects.end(), r.object) == objects.end()) objects.push_back(r.object);
  const double edges[] = {0, 1, 2, 4, 6, 8, 10, 12, 16, 24, 1e9};
  char line[300];
  for (const auto& obj : objects)
    for (size_t b = 0; b + 1 < std::size(edges); ++b) {
      std::vector<double> power, direction;
      for (const auto& r : rows)
        if (r.object == obj && r.ka >= edges[b] && r.ka < edges[b + 1]) power.push_back(r.power_error_db), direction.push_back(r.direction_error_db);
      if (power.empty()) continue;
      char band[40];
      if (edges[b + 1] > 1e8) std::snprintf(band, sizeof band, "%.0f and above", edges[b]);
      else std::snprintf(band, sizeof band, "%.0f-%.0f", edges[b], edges[b + 1]);
      std::snprintf(line, sizeof line, "| %s | %s | %zu | %+.1f | %+.1f | %+.1f | %.1f | %.1f |\n", obj.c_str(), band,
                    power.size(), percentile(power, 0.5), percentile(power, 0.1), percentile(power, 0.9),
                    percentile(direction, 0.5), percentile(direction, 0.9));
      s += line;
    }
  return s;
}

}  // namespace shellsound
