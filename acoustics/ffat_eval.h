#pragma once
// `shellsound ffat-eval obj.ffat.h5 --points points.csv [--mode i] -o values.csv`
// (docs/command-line.md, "Synopsis"): the maps' complex pressure at listener points.
#include <Eigen/Core>
#include <string>
#include <vector>

namespace shellsound::acoustics {

// Reads `x,y,z` rows (metres) after a header line `x,y,z`; blank lines are skipped. Throws
// InputError naming the file and line for a missing header, a malformed or non-finite row, or no
// rows at all.
std::vector<Eigen::Vector3d> read_points_csv(const std::string& points_csv);

// Evaluates mode `mode` (0-based; -1 = every mode) at every point and writes, atomically,
// `x,y,z,mode,re,im,abs` rows (header line, %.17g; for -1 all modes of a point, then the next
// point). Points on or inside the bounding sphere (|x - center| <= bounding_radius), where the
// expansion does not hold (docs/theory.md §2.2), are refused with InputError, as are a mode out of
// range and a bad maps file; no output is left behind then.
void ffat_eval_csv(const std::string& ffat_path, const std::string& points_csv, int mode, const std::string& out_csv);

}  // namespace shellsound::acoustics
