#pragma once
// What accuracy costs: error against time as a PNG (issue 3's sphere study), drawn with cairo.
#include <string>
#include <vector>

namespace shellsound {

// One case of a study: where it falls on the plot, and which series it belongs to.
struct ErrorTimePoint {
  double seconds = 0;     // x: time of the case (s)
  double error = 0;       // y: its error (relative)
  std::string series;     // colour and legend entry (e.g. the preset)
  int marker = 0;         // 0 circle, 1 square, 2 triangle, 3 diamond (e.g. the order n)
};

struct ErrorTimePlot {
  std::string title, x_label = "time per case (s)", y_label = "error";
  std::vector<std::string> marker_names;  // legend of the markers, index = marker
  double target = 0;                       // a dashed horizontal line at this error (0: none)
  std::vector<ErrorTimePoint> points;
};

// Log–log scatter of the points, axes spanning whole decades around them, one colour per series
// (in order of first appearance), a legend of series and markers. Points with a non-positive or
// non-finite time or error are left out (and counted in the caption). Written atomically (a
// temporary file renamed into place). Throws InputError when nothing can be plotted or the path
// cannot be written.
void write_error_time_png(const ErrorTimePlot& plot, const std::string& path, int width = 900, int height = 600);

}  // namespace shellsound
