// The studies' error-against-time PNG (validation/error_time_plot.h).
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "common/error.h"
#include "validation/error_time_plot.h"

namespace fs = std::filesystem;
using namespace shellsound;

namespace {

fs::path temp_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("shellsound_plot_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

// Width and height from the PNG's IHDR chunk (big-endian at bytes 16..23), after its signature.
bool png_size(const fs::path& p, int* w, int* h) {
  std::ifstream f(p, std::ios::binary);
  unsigned char b[24] = {};
  if (!f.read(reinterpret_cast<char*>(b), 24)) return false;
  const unsigned char sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  for (int i = 0; i < 8; ++i)
    if (b[i] != sig[i]) return false;
  *w = (b[16] << 24) | (b[17] << 16) | (b[18] << 8) | b[19];
  *h = (b[20] << 24) | (b[21] << 16) | (b[22] << 8) | b[23];
  return true;
}

}  // namespace

TEST(ErrorTimePlot, WritesAPngOfTheRequestedSizeAndSkipsUnplottablePoints) {
  const fs::path d = temp_dir("ok");
  ErrorTimePlot plot;
  plot.title = "test";
  plot.marker_names = {"n = 0", "n = 1"};
  plot.target = 1e-2;
  plot.points = {{0.5, 3e-3, "standard", 0}, {2.0, 4e-4, "reference", 1}, {0.1, 2e-2, "draft", 0},
                 {0.0, 1e-3, "draft", 1} /* no time: left out */};
  const fs::path png = d / "plot.png";
  write_error_time_png(plot, png.string(), 640, 480);
  int w = 0, h = 0;
  ASSERT_TRUE(png_size(png, &w, &h));
  EXPECT_EQ(w, 640);
  EXPECT_EQ(h, 480);
  EXPECT_FALSE(fs::exists(png.string() + ".tmp"));
  fs::remove_all(d);
}

TEST(ErrorTimePlot, NothingToPlotOrAnUnwritablePathIsAnErrorAndLeavesNoFile) {
  const fs::path d = temp_dir("bad");
  ErrorTimePlot empty;
  empty.points = {{-1.0, 1e-3, "a", 0}, {1.0, 0.0, "a", 0}};
  EXPECT_THROW(write_error_time_png(empty, (d / "e.png").string()), InputError);
  EXPECT_FALSE(fs::exists(d / "e.png"));
  ErrorTimePlot one;
  one.points = {{1.0, 1e-3, "a", 0}};
  EXPECT_THROW(write_error_time_png(one, (d / "missing_dir" / "p.png").string()), InputError);
  EXPECT_FALSE(fs::exists(d / "missing_dir"));
  fs::remove_all(d);
}
