#pragma once
// The transfer fallback (acoustics/radiation_estimate.h) against FEM maps, mode by mode: its
// radiation damping and its far-field level at 48 fixed directions, as a table per ka and a CSV
// (`shellsound validate fallback --models A.modes.h5 … --maps A.ffat.h5 …`; docs/performance.md,
// "The fallback against the maps").
#include <string>
#include <vector>

namespace shellsound {

struct FallbackCheckRow {
  std::string object;  // the modal file's stem
  int mode = 0;
  double frequency_hz = 0, ka = 0;
  double map_damping = 0, estimate_damping = 0, calibration_db = 0;  // d_rad (1/s); the estimate's calibration
  double power_error_db = 0;       // 10 log10(estimate / map) of d_rad
  double direction_error_db = 0;   // the far field's level, estimate against map, rms over the 48 directions
};

// Reads each pair (the maps must belong to their model), compares every mapped mode.
std::vector<FallbackCheckRow> run_fallback_check(const std::vector<std::string>& models, const std::vector<std::string>& maps);
std::string fallback_check_csv(const std::vector<FallbackCheckRow>& rows);
// Per object and ka band: modes, and the median, 10th and 90th percentiles of both errors.
std::string fallback_check_markdown(const std::vector<FallbackCheckRow>& rows);

}  // namespace shellsound
