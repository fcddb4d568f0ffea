// Spectrograms (levels, decay slope, the bare PNG, the figure's layout, axes, colour bar, panels
// and event markers) and the self-contained report page (its Markdown as HTML), played by a
// headless Chromium to check that every embedded WAV actually loads in a browser.
#include <gtest/gtest.h>
#include <png.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <random>

#include "common/error.h"
#include "synthesis/audio_file.h"
#include "synthesis/report_page.h"
#include "synthesis/spectrogram.h"
#include "tests/chromium_page.h"

using namespace shellsound;
using namespace shellsound_test;
namespace fs = std::filesystem;

namespace {

constexpr int kRate = 44100;
const double kPi = std::acos(-1.0);

std::vector<double> decaying_tone(double seconds, double frequency, double decay_per_s, double amplitude = 1.0) {
  std::vector<double> y(size_t(std::lround(seconds * kRate)));
  for (size_t n = 0; n < y.size(); ++n) {
    const double t = double(n) / kRate;
    y[n] = amplitude * std::exp(-decay_per_s * t) * std::sin(2 * kPi * frequency * t);
  }
  return y;
}

int peak_bin(const Spectrogram& s, int frame) {
  Eigen::Index k;
  s.power_db.col(frame).maxCoeff(&k);
  return int(k);
}

struct Png {
  int width = 0, height = 0;
  std::vector<unsigned char> rgb;  // row-major from the top
  const unsigned char* at(int row, int col) const { return &rgb[(size_t(row) * size_t(width) + size_t(col)) * 3]; }
};

// Reads an 8-bit RGB PNG back with libpng (the format write_spectrogram_png promises).
Png read_png(const std::string& path) {
  Png img;
  FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return img;
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, nullptr);
    std::fclose(f);
    return Png{};
  }
  png_init_io(png, f);
  png_read_info(png, info);
  const int w = int(png_get_image_width(png, info)), h = int(png_get_image_height(png, info));
  if (png_get_color_type(png, info) != PNG_COLOR_TYPE_RGB || png_get_bit_depth(png, info) != 8) {
    png_destroy_read_struct(&png, &info, nullptr);
    std::fclose(f);
    return Png{};
  }
  img.width = w;
  img.height = h;
  img.rgb.resize(size_t(w) * size_t(h) * 3);
  for (int r = 0; r < h; ++r) png_read_row(png, &img.rgb[size_t(r) * size_t(w) * 3], nullptr);
  png_read_end(png, nullptr);
  png_destroy_read_struct(&png, &info, nullptr);
  std::fclose(f);
  return img;
}

// ---- spectrogram ---------------------------------------------------------------------------

TEST(Spectrogram, PureToneIsItsNearestBinInEveryFrameAtItsSpl) {
  const Spectrogram s = compute_spectrogram(decaying_tone(1.0, 1000, 0), kRate);
  ASSERT_EQ(s.power_db.rows(), 1025);
  ASSERT_EQ(s.power_db.cols(), 1 + (kRate - 2048 + 511) / 512);  // 84: the tail frame is kept
  const int nearest = int(std::lround(1000.0 * 2048 / kRate));    // 46 (46.44)
  for (int f = 0; f < s.power_db.cols(); ++f) ASSERT_EQ(peak_bin(s, f), nearest) << "frame " << f;
  EXPECT_NEAR(s.frequency(nearest), 1000, 0.5 * kRate / 2048.0);
  EXPECT_NEAR(s.time(0), 1024.0 / kRate, 1e-12);

  // 1 Pa amplitude is 10 log10(0.5 / (20 µPa)²) = 90.97 dB SPL; 0.44 bins off centre the Hann
  // window reads 1.10 dB less.
  const double spl = 10 * std::log10(0.5 / (20e-6 * 20e-6));
  const double off = 1000.0 * 2048 / kRate - nearest;
  const double scallop = 20 * std::log10(std::sin(kPi * off) / (kPi * off) / (1 - off * off));
  EXPECT_NEAR(s.power_db(nearest, 10), spl + scallop, 0.02);

  // Centred on bin 50, the tone reads its SPL exactly.
  const Spectrogram c = compute_spectrogram(decaying_tone(1.0, 50.0 * kRate / 2048, 0), kRate);
  EXPECT_EQ(peak_bin(c, 10), 50);
  EXPECT_NEAR(c.power_db(50, 10), spl, 0.01);
  std::printf("1 kHz: bin %d, %.3f dB (expected %.3f); bin-centred: %.4f dB (SPL %.4f)\n", nearest,
              s.power_db(nearest, 10), spl + scallop, c.power_db(50, 10), spl);
}

TEST(Spectrogram, DecayingToneFallsAtTwentyLog10eTimesTheDecayRate) {
  const double d = 6.0;  // 1/s: -52.1 dB/s
  const Spectrogram s = compute_spectrogram(decaying_tone(2.0, 1000, d), kRate);
  // Least-squares slope of the 1 kHz bin over the full frames (the zero-padded tail frame has
  // less energy than the decay alone explains).
  const int bin = 46, frames = int(s.power_db.cols()) - 1;
  double st = 0, sl = 0, stt = 0, stl = 0;
  for (int f = 0; f < frames; ++f) {
    const double t = s.time(f), l = s.power_db(bin, f);
    st += t, sl += l, stt += t * t, stl += t * l;
  }
  const double slope = (frames * stl - st * sl) / (frames * stt - st * st);
  const double expected = -20 * std::log10(std::exp(1.0)) * d;
  EXPECT_NEAR(slope, expected, 0.002 * std::abs(expected));
  std::printf("decay %.1f/s: slope %.4f dB/s, expected %.4f dB/s\n", d, slope, expected);
}

TEST(Spectrogram, SilenceIsFlooredNotNan) {
  const Spectrogram s = compute_spectrogram(std::vector<double>(10000, 0.0), kRate);
  EXPECT_TRUE(s.power_db.allFinite());
  EXPECT_EQ(s.power_db.minCoeff(), float(kSpectrogramFloorDb));
  EXPECT_EQ(s.power_db.maxCoeff(), float(kSpectrogramFloorDb));
  TempDir dir;
  write_spectrogram_png(s, dir / "silence.png", 8000);
  const Png img = read_png(dir / "silence.png");
  EXPECT_EQ(img.width, s.power_db.cols());
  EXPECT_EQ(img.height, 400);
}

TEST(Spectrogram, PngReadsBackWithLowFrequenciesAtTheBottom) {
  TempDir dir;
  const Spectrogram s = compute_spectrogram(decaying_tone(1.0, 1000, 3), kRate);
  write_spectrogram_png(s, dir / "tone.png", 8000, 80, 400);
  const Png img = read_png(dir / "tone.png");
  ASSERT_EQ(img.width, s.power_db.cols());
  ASSERT_EQ(img.height, 400);
  bool varies = false;
  for (size_t i = 3; i < img.rgb.size() && !varies; ++i) varies = img.rgb[i] != img.rgb[i % 3];
  EXPECT_TRUE(varies);
  // The brightest row of a middle column is 1 kHz: 1/8 of the way up from the bottom.
  const int col = img.width / 2;
  int brightest = -1, best = -1;
  for (int r = 0; r < img.height; ++r) {
    const unsigned char* p = img.at(r, col);
    if (p[0] + p[1] + p[2] > best) best = p[0] + p[1] + p[2], brightest = r;
  }
  EXPECT_NEAR(brightest, 400 - 1 - 50, 1);
  std::printf("PNG %dx%d, brightest row %d (1 kHz expected at row 349)\n", img.width, img.height, brightest);

  // A long sound is resampled to at most 1600 columns.
  const Spectrogram l = compute_spectrogram(decaying_tone(20.0, 440, 0.1), kRate);
  ASSERT_GT(l.power_db.cols(), 1600);
  write_spectrogram_png(l, dir / "long.png", 4000, 60, 200);
  const Png long_img = read_png(dir / "long.png");
  EXPECT_EQ(long_img.width, 1600);
  EXPECT_EQ(long_img.height, 200);
}

TEST(Spectrogram, UnwritablePathThrowsAndLeavesNothing) {
  TempDir dir;
  const Spectrogram s = compute_spectrogram(decaying_tone(0.2, 1000, 0), kRate);
  const std::string missing_dir = dir / "no/such/dir/x.png";
  EXPECT_THROW(write_spectrogram_png(s, missing_dir, 8000), InputError);
  EXPECT_FALSE(fs::exists(dir / "no"));
  fs::create_directory(dir / "taken");
  EXPECT_THROW(write_spectrogram_png(s, dir / "taken", 8000), InputError);  // a directory
  EXPECT_TRUE(fs::is_empty(dir / "taken"));
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator()), 1);  // only taken/
  EXPECT_THROW(compute_spectrogram({}, kRate), InputError);
  EXPECT_THROW(compute_spectrogram({1.0}, kRate, 2047), InputError);
}

// ---- spectrogram figure --------------------------------------------------------------------

using Events = std::vector<std::pair<double, std::string>>;

bool is(const unsigned char* p, int r, int g, int b) { return p[0] == r && p[1] == g && p[2] == b; }
bool is_axis(const unsigned char* p) { return is(p, 0x33, 0x33, 0x33); }  // the header's axis grey
bool is_ink(const unsigned char* p) { return is(p, 0x22, 0x22, 0x22); }   // text
bool is_event(const unsigned char* p) { return is(p, 0x00, 0xE6, 0xFF); }

// Width and height from the IHDR chunk (bytes 16-23, big-endian), read as bytes, not by libpng.
std::pair<long, long> png_header_size(const std::string& path) {
  const std::string bytes = slurp(path);
  if (bytes.size() < 24 || bytes.compare(0, 8, "\x89PNG\r\n\x1a\n") != 0 || bytes.compare(12, 4, "IHDR") != 0)
    return {-1, -1};
  auto be32 = [&](size_t at) {
    long v = 0;
    for (size_t i = 0; i < 4; ++i) v = v << 8 | long((unsigned char)bytes[at + i]);
    return v;
  };
  return {be32(16), be32(20)};
}

TEST(SpectrogramFigure, SizeMatchesTheLayoutForOneAndTwoPanels) {
  TempDir dir;
  const Spectrogram a = compute_spectrogram(decaying_tone(1.0, 1000, 3), kRate);
  const Spectrogram b = compute_spectrogram(decaying_tone(1.0, 2000, 3), kRate);
  const Events events = {{0.2, "impact 1 (plate)"}};
  const SpectrogramFigureLayout one = spectrogram_figure_layout({a}, events, 600, 200);
  const SpectrogramFigureLayout two = spectrogram_figure_layout({a, b}, events, 600, 200);
  write_spectrogram_figure({a}, {"listener 1"}, events, dir / "one.png", 8000, 80, 600, 200);
  write_spectrogram_figure({a, b}, {"listener 1", "listener 2"}, events, dir / "two.png", 8000, 80, 600, 200);
  EXPECT_EQ(png_header_size(dir / "one.png"), std::make_pair(long(one.width), long(one.height)));
  EXPECT_EQ(png_header_size(dir / "two.png"), std::make_pair(long(two.width), long(two.height)));

  // The layout itself: panels stack with one fixed pitch and share the width; the plot, its
  // frame and the colour bar lie inside the image, the bar right of the plot.
  ASSERT_EQ(one.plot_top.size(), 1u);
  ASSERT_EQ(two.plot_top.size(), 2u);
  EXPECT_EQ(two.width, one.width);
  const int pitch = two.plot_top[1] - two.plot_top[0];
  EXPECT_GT(pitch, 200);
  EXPECT_EQ(two.height - one.height, pitch);
  EXPECT_EQ(one.plot_top[0], two.plot_top[0]);
  EXPECT_EQ(one.plot_width, 600);
  EXPECT_EQ(one.plot_height, 200);
  EXPECT_GE(one.plot_left, 16 + 4 * 12);  // room for the axis title and 4-character frequency labels
  EXPECT_GT(one.bar_left, one.plot_left + one.plot_width);
  EXPECT_LT(one.bar_left + one.bar_width, one.width);
  EXPECT_LT(two.plot_top[1] + 200, two.height);
  EXPECT_EQ(one.event_rows, 1);
  EXPECT_DOUBLE_EQ(one.seconds, 1.0);

  // Each panel grows the figure by its plot height; the plot width is the figure's width plus a
  // constant; without events the label strip goes.
  const SpectrogramFigureLayout taller = spectrogram_figure_layout({a, b}, events, 700, 250);
  EXPECT_EQ(taller.height - two.height, 2 * 50);
  EXPECT_EQ(taller.width - two.width, 100);
  const SpectrogramFigureLayout bare = spectrogram_figure_layout({a}, {}, 600, 200);
  EXPECT_EQ(bare.event_rows, 0);
  EXPECT_LT(bare.height, one.height);
  std::printf("1 panel %dx%d, 2 panels %dx%d, plot at x %d\n", one.width, one.height, two.width, two.height,
              one.plot_left);
}

TEST(SpectrogramFigure, AxesTicksLabelsAndColourBarEnds) {
  TempDir dir;
  const Spectrogram a = compute_spectrogram(decaying_tone(1.0, 1000, 3), kRate);
  const SpectrogramFigureLayout l = spectrogram_figure_layout({a, a}, {}, 500, 200);
  write_spectrogram_figure({a, a}, {"listener 1", "listener 2"}, {}, dir / "f.png", 8000, 80, 500, 200);
  const Png img = read_png(dir / "f.png");
  ASSERT_EQ(img.width, l.width);
  ASSERT_EQ(img.height, l.height);
  const int left = l.plot_left, right = l.plot_left + l.plot_width, H = l.plot_height;
  for (int p = 0; p < 2; ++p) {
    SCOPED_TRACE("panel " + std::to_string(p + 1));
    const int top = l.plot_top[size_t(p)], bottom = top + H;
    // The frame: the rows above and below the plot and the columns left and right of it.
    for (int x = left - 1; x <= right; ++x) {
      ASSERT_TRUE(is_axis(img.at(bottom, x))) << "bottom axis, x " << x;
      ASSERT_TRUE(is_axis(img.at(top - 1, x))) << "top edge, x " << x;
    }
    for (int y = top - 1; y <= bottom; ++y) {
      ASSERT_TRUE(is_axis(img.at(y, left - 1))) << "left axis, y " << y;
      ASSERT_TRUE(is_axis(img.at(y, right))) << "right edge, y " << y;
    }
    // Inside the frame: data, never the axis grey.
    EXPECT_FALSE(is_axis(img.at(top, left)));
    EXPECT_FALSE(is_axis(img.at(bottom - 1, right - 1)));
    // Ticks: 0 Hz at the bottom row, left of the frame; 0 s at the first column, below it.
    EXPECT_TRUE(is_axis(img.at(bottom - 1, left - 3)));
    EXPECT_TRUE(is_axis(img.at(bottom + 3, left)));
    // Tick labels: text in the left margin beside the plot and in the strip under it.
    int left_ink = 0, under_ink = 0;
    for (int y = top; y < bottom; ++y)
      for (int x = 30; x < left - 8; ++x) left_ink += is_ink(img.at(y, x));  // right of the axis title
    for (int y = bottom + 8; y < bottom + 30; ++y)
      for (int x = left - 10; x < right + 10; ++x) under_ink += is_ink(img.at(y, x));
    EXPECT_GT(left_ink, 50);
    EXPECT_GT(under_ink, 50);
    // The title strip above the plot holds the title's text.
    int title_ink = 0;
    for (int y = top - 26; y < top - 1; ++y)
      for (int x = left; x < left + 130; ++x) title_ink += is_ink(img.at(y, x));
    EXPECT_GT(title_ink, 50);
  }
  // The colour bar: magma's top (loudest) in its first row, its bottom (quietest) in its last,
  // framed, with labels right of it.
  const int top = l.plot_top[0];
  for (int x = l.bar_left; x < l.bar_left + l.bar_width; ++x) {
    EXPECT_TRUE(is(img.at(top, x), 252, 253, 191)) << "bar top, x " << x;
    EXPECT_TRUE(is(img.at(top + H - 1, x), 0, 0, 4)) << "bar bottom, x " << x;
  }
  EXPECT_TRUE(is_axis(img.at(top - 1, l.bar_left)));
  EXPECT_TRUE(is_axis(img.at(top + H, l.bar_left)));
  int bar_ink = 0;
  for (int y = top - 8; y < top + H + 8; ++y)
    for (int x = l.bar_left + l.bar_width + 1; x < l.width; ++x) bar_ink += is_ink(img.at(y, x));
  EXPECT_GT(bar_ink, 100);
  // Nothing but the bar there on the second panel's side.
  EXPECT_TRUE(is(img.at(l.plot_top[1] + H / 2, l.bar_left + 5), 255, 255, 255));
}

TEST(SpectrogramFigure, PanelsInOrderOnOneColourScaleWithTonesAtTheirFrequency) {
  TempDir dir;
  // Listener 2 hears 3 kHz 20 dB below listener 1's 1 kHz.
  const Spectrogram a = compute_spectrogram(decaying_tone(1.0, 1000, 0, 1.0), kRate);
  const Spectrogram b = compute_spectrogram(decaying_tone(1.0, 3000, 0, 0.1), kRate);
  const SpectrogramFigureLayout l = spectrogram_figure_layout({a, b}, {}, 400, 320);
  write_spectrogram_figure({a, b}, {"listener 1", "listener 2"}, {}, dir / "f.png", 8000, 80, 400, 320);
  const Png img = read_png(dir / "f.png");
  ASSERT_EQ(img.height, l.height);
  const int col = l.plot_left + 200;
  int bright_row[2], bright_sum[2];
  for (int p = 0; p < 2; ++p) {
    bright_row[p] = -1, bright_sum[p] = -1;
    for (int r = 0; r < 320; ++r) {
      const unsigned char* q = img.at(l.plot_top[size_t(p)] + r, col);
      if (q[0] + q[1] + q[2] > bright_sum[p]) bright_sum[p] = q[0] + q[1] + q[2], bright_row[p] = r;
    }
  }
  // 1 kHz is band floor(1000 / 8000 × 320) = 40 from the bottom, 3 kHz band 120.
  EXPECT_NEAR(bright_row[0], 319 - 40, 1);
  EXPECT_NEAR(bright_row[1], 319 - 120, 1);
  // One scale: the loudest pixel anywhere is listener 1's, at magma's top; listener 2's
  // brightest is 20 dB lower, a quarter of the way down an 80 dB range.
  EXPECT_TRUE(is(img.at(l.plot_top[0] + bright_row[0], col), 252, 253, 191));
  EXPECT_FALSE(is(img.at(l.plot_top[1] + bright_row[1], col), 252, 253, 191));
  EXPECT_LT(bright_sum[1], bright_sum[0] - 60);
  std::printf("brightest rows %d, %d (279, 199 expected); colour sums %d, %d\n", bright_row[0], bright_row[1],
              bright_sum[0], bright_sum[1]);
}

TEST(SpectrogramFigure, EventIsAMarkerColumnAtItsTimeInEveryPanel) {
  TempDir dir;
  const Spectrogram a = compute_spectrogram(decaying_tone(1.0, 1000, 3), kRate);
  // The second event lies past the sound's end (1 s) and is not drawn.
  const Events events = {{0.25, "impact 1 (can)"}, {5.0, "late"}};
  const SpectrogramFigureLayout l = spectrogram_figure_layout({a, a}, events, 800, 200);
  write_spectrogram_figure({a, a}, {"listener 1", "listener 2"}, events, dir / "f.png", 8000, 80, 800, 200);
  const Png img = read_png(dir / "f.png");
  ASSERT_EQ(img.width, l.width);
  const int x = l.plot_left + 200;  // 0.25 of the way along the 800 columns of 1 s
  EXPECT_EQ(l.time_column(0.25), x);
  EXPECT_EQ(l.time_column(5.0), -1);
  for (int p = 0; p < 2; ++p) {
    SCOPED_TRACE("panel " + std::to_string(p + 1));
    const int top = l.plot_top[size_t(p)];
    for (int r = 0; r < 10; ++r) EXPECT_TRUE(is_event(img.at(top + r, x))) << "tick row " << r;
    int dashes = 0;
    for (int r = 10; r < l.plot_height; ++r) dashes += is_event(img.at(top + r, x));
    EXPECT_GT(dashes, l.plot_height / 3);
    EXPECT_LT(dashes, l.plot_height - 10);  // dashed, so the data shows between the dashes
    int marked_columns = 0;
    for (int c = l.plot_left; c < l.plot_left + l.plot_width; ++c) marked_columns += is_event(img.at(top + 2, c));
    EXPECT_EQ(marked_columns, 1);
  }
  // The label strip above the first plot: the tick runs down to the frame, the label right of it.
  EXPECT_TRUE(is_event(img.at(l.plot_top[0] - 2, x)));
  int label_ink = 0;
  for (int y = l.plot_top[0] - 30; y < l.plot_top[0] - 1; ++y)
    for (int c = x + 1; c < x + 200; ++c) label_ink += is(img.at(y, c), 0x00, 0x69, 0x87);
  EXPECT_GT(label_ink, 50);
}

TEST(SpectrogramFigure, BadInputsThrowAndLeaveNothing) {
  TempDir dir;
  const Spectrogram a = compute_spectrogram(decaying_tone(0.2, 1000, 0), kRate);
  const Spectrogram other_rate = compute_spectrogram(decaying_tone(0.2, 1000, 0), 22050);
  EXPECT_THROW(write_spectrogram_figure({a, a}, {"only one"}, {}, dir / "f.png", 8000), InputError);
  EXPECT_THROW(write_spectrogram_figure({}, {}, {}, dir / "f.png", 8000), InputError);
  EXPECT_THROW(write_spectrogram_figure({a, other_rate}, {"1", "2"}, {}, dir / "f.png", 8000), InputError);
  EXPECT_THROW(write_spectrogram_figure({a}, {"1"}, {}, dir / "f.png", 0), InputError);
  EXPECT_THROW(write_spectrogram_figure({a}, {"1"}, {}, dir / "f.png", 8000, 80, 10, 300), InputError);
  EXPECT_THROW(write_spectrogram_figure({a}, {"1"}, {}, dir / "no/such/f.png", 8000), InputError);
  EXPECT_TRUE(fs::is_empty(dir.path()));
  // Text outside the font, and a title in UTF-8, still draw.
  write_spectrogram_figure({a}, {"listener 1 \xc2\xb5 ~{}"}, {{0.1, "\xe2\x86\x92 x"}}, dir / "f.png", 8000);
  EXPECT_GT(read_png(dir / "f.png").width, 1000);
}

// ---- report page ---------------------------------------------------------------------------

TEST(ReportPage, Base64AndEscaping) {
  EXPECT_EQ(base64_encode(""), "");
  EXPECT_EQ(base64_encode("f"), "Zg==");
  EXPECT_EQ(base64_encode("fo"), "Zm8=");
  EXPECT_EQ(base64_encode("foo"), "Zm9v");
  EXPECT_EQ(base64_encode("foobar"), "Zm9vYmFy");
  EXPECT_EQ(base64_encode(std::string("\xff\x00\xfe", 3)), "/wD+");
  EXPECT_EQ(html_escape("a<b>&\"c'"), "a&lt;b&gt;&amp;&quot;c&#39;");
}

// Writes a WAV of a decaying tone and its spectrogram; returns the entry.
ReportEntry render(const TempDir& dir, const std::string& name, double seconds, double frequency) {
  const std::vector<double> y = decaying_tone(seconds, frequency, 4, 0.2);
  write_wav(dir / (name + ".wav"), y, kRate);
  write_spectrogram_png(compute_spectrogram(y, kRate), dir / (name + ".png"), 8000);
  return {name, dir / (name + ".wav"), dir / (name + ".png"), "tone <" + name + "> & co"};
}

TEST(ReportPage, EmbedsEverythingAndEscapesText) {
  TempDir dir;
  const ReportEntry e = render(dir, "a", 0.5, 660);
  write_report_page(dir / "page.html", "Plate & <shell>", {e}, "# Report\n<script>alert(1)</script>\n");
  const std::string html = slurp(dir / "page.html");
  EXPECT_NE(html.find("<audio controls preload=\"auto\" src=\"data:audio/wav;base64," +
                      base64_encode(slurp(e.wav_path)) + "\">"),
            std::string::npos);
  EXPECT_NE(html.find("src=\"data:image/png;base64," + base64_encode(slurp(e.png_path)) + "\""), std::string::npos);
  EXPECT_NE(html.find("<title>Plate &amp; &lt;shell&gt;</title>"), std::string::npos);
  EXPECT_NE(html.find("<p>tone &lt;a&gt; &amp; co</p>"), std::string::npos);
  EXPECT_NE(html.find("<div class=\"report\">\n<h2>Report</h2>\n<p>&lt;script&gt;alert(1)&lt;/script&gt;</p>\n</div>"),
            std::string::npos);
  EXPECT_EQ(html.find("<script>alert"), std::string::npos);
  EXPECT_EQ(html.find("file:"), std::string::npos);  // nothing refers outside the page
}

size_t count(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + what.size())) ++n;
  return n;
}

TEST(ReportPage, MarkdownTablesBecomeHtmlTables) {
  const std::string md =
      "# shellsound synth scene.json\n\n## scene (out.wav)\n\n### Plan\n\n"
      "| object | stage | estimate (s) |\n|---|---|---|\n| can | modes | 12 |\n| bowl | drop | 3 |\n| ball | hit |\n\n"
      "### Time per stage\n\n| stage | seconds |\n|:---|---:|\n| modes | 1.25 |\n\n"
      "### Warnings\n\n- first `warning`\n- second\n";
  const std::string html = markdown_to_html(md);
  EXPECT_EQ(count(html, "<table>"), 2u);
  EXPECT_EQ(count(html, "</table>"), 2u);
  EXPECT_EQ(count(html, "<thead>"), 2u);
  EXPECT_EQ(count(html, "<tbody>"), 2u);
  EXPECT_EQ(count(html, "<tr>"), 4u + 2u);  // header and 3 body rows, header and 1 body row
  EXPECT_EQ(count(html, "</th>"), 3u + 2u);
  EXPECT_EQ(count(html, "</td>"), 9u + 2u);  // the short row is padded to 3 cells
  EXPECT_EQ(html.find("---"), std::string::npos);
  EXPECT_EQ(html.find('|'), std::string::npos);
  // The column of numbers is right-aligned, its header too; the others are not.
  EXPECT_NE(html.find("<tr><th>object</th><th>stage</th><th class=\"num\">estimate (s)</th></tr>"), std::string::npos);
  EXPECT_NE(html.find("<tr><td>can</td><td>modes</td><td class=\"num\">12</td></tr>"), std::string::npos);
  EXPECT_NE(html.find("<tr><td>ball</td><td>hit</td><td class=\"num\"></td></tr>"), std::string::npos);
  // The delimiter row's colons align the columns.
  EXPECT_NE(html.find("<td style=\"text-align:left\">modes</td><td style=\"text-align:right\">1.25</td>"),
            std::string::npos);
  EXPECT_NE(html.find("<h2>shellsound synth scene.json</h2>"), std::string::npos);
  EXPECT_NE(html.find("<h3>scene (out.wav)</h3>"), std::string::npos);
  EXPECT_NE(html.find("<h4>Plan</h4>"), std::string::npos);
  EXPECT_NE(html.find("<ul>\n<li>first <code>warning</code></li>\n<li>second</li>\n</ul>"), std::string::npos);
  EXPECT_EQ(html.find("#"), std::string::npos);
}

TEST(ReportPage, MarkdownTextIsEscapedInCellsHeadingsAndCode) {
  const std::string html = markdown_to_html(
      "## a <b> & c\n\n| k | v |\n|---|---|\n| <script>x</script> | a \\| b & `<i>|</i>` |\n\n"
      "Text with `<code>` and **bold <u>**.\n");
  EXPECT_NE(html.find("<h3>a &lt;b&gt; &amp; c</h3>"), std::string::npos);
  EXPECT_NE(html.find("<td>&lt;script&gt;x&lt;/script&gt;</td>"), std::string::npos);
  // \| is a literal pipe, and a pipe inside `code` does not split the cell.
  EXPECT_NE(html.find("<td>a | b &amp; <code>&lt;i&gt;|&lt;/i&gt;</code></td>"), std::string::npos);
  EXPECT_EQ(count(html, "</td>"), 2u);
  EXPECT_NE(html.find("<p>Text with <code>&lt;code&gt;</code> and <strong>bold &lt;u&gt;</strong>.</p>"),
            std::string::npos);
  for (const char* raw : {"<b>", "<script>", "<i>", "<u>"}) EXPECT_EQ(html.find(raw), std::string::npos) << raw;
}

TEST(ReportPage, IndentedSummariesStayPreformattedAndParagraphsJoin) {
  const std::string html = markdown_to_html(
      "### Objects\n\n  can        shell, linear\n             transfer: monopole\n  cache: 1 hit(s)\n\n"
      "One line\nand the next.\n\n```\n| not | a table |\n|---|---|\n```\n");
  EXPECT_NE(html.find("<pre>  can        shell, linear\n             transfer: monopole\n  cache: 1 hit(s)\n</pre>"),
            std::string::npos);
  EXPECT_NE(html.find("<p>One line and the next.</p>"), std::string::npos);
  EXPECT_NE(html.find("<pre><code>| not | a table |\n|---|---|\n</code></pre>"), std::string::npos);
  EXPECT_EQ(html.find("<table>"), std::string::npos);
}

TEST(ReportPage, PageRendersTheReportsTables) {
  TempDir dir;
  const ReportEntry e = render(dir, "a", 0.2, 660);
  write_report_page(dir / "page.html", "t", {e}, "### Cache\n\n| object | hit |\n|---|---|\n| <plate> | miss |\n");
  const std::string html = slurp(dir / "page.html");
  EXPECT_NE(html.find("<div class=\"report\">\n<h4>Cache</h4>\n<table>"), std::string::npos);
  EXPECT_NE(html.find("<td>&lt;plate&gt;</td><td>miss</td>"), std::string::npos);
  EXPECT_EQ(html.find("|---|"), std::string::npos);
  EXPECT_EQ(html.find("---"), std::string::npos);
  EXPECT_EQ(count(html, "<tr>"), 2u);  // the header and one body row, not the delimiter row
  EXPECT_EQ(html.find("<pre>"), std::string::npos);
  // The status element is as documented.
  EXPECT_NE(html.find("<div id=\"audio-status\" data-total=\"1\" data-loaded=\"0\" data-failed=\"0\" "
                      "data-done=\"false\" data-durations=\"\">"),
            std::string::npos);
}

TEST(ReportPage, MissingInputThrowsNamingItAndWritesNothing) {
  TempDir dir;
  ReportEntry e = render(dir, "a", 0.2, 660);
  e.png_path = dir / "absent.png";
  try {
    write_report_page(dir / "page.html", "t", {e}, "");
    FAIL() << "no InputError";
  } catch (const InputError& err) {
    EXPECT_NE(std::string(err.what()).find("absent.png"), std::string::npos) << err.what();
  }
  EXPECT_FALSE(fs::exists(dir / "page.html"));
  e = render(dir, "b", 0.2, 660);
  e.wav_path = dir / "absent.wav";
  EXPECT_THROW(write_report_page(dir / "page.html", "t", {e}, ""), InputError);
  EXPECT_FALSE(fs::exists(dir / "page.html"));
  EXPECT_THROW(write_report_page(dir / "no/dir/page.html", "t", {render(dir, "c", 0.2, 660)}, ""), InputError);
}

TEST(ReportPage, ChromiumLoadsEveryPlayerWithTheWavDurations) {
  TempDir dir;
  const std::vector<ReportEntry> entries = {render(dir, "short", 0.5, 660), render(dir, "longer", 0.75, 1320)};
  write_report_page(dir / "page.html", "Two tones", entries, "two decaying tones");
  const std::optional<AudioStatus> s = play_in_chromium(dir, dir / "page.html");
  ASSERT_TRUE(s);
  EXPECT_TRUE(s->done);
  EXPECT_EQ(s->total, 2);
  EXPECT_EQ(s->loaded, 2);
  EXPECT_EQ(s->failed, 0);
  ASSERT_EQ(s->durations.size(), 2u);
  for (size_t i = 0; i < entries.size(); ++i) {
    const WavData w = read_wav(entries[i].wav_path);
    const double expected = double(w.samples.size()) / w.sample_rate;
    const double got = std::atof(s->durations[i].c_str());
    EXPECT_NEAR(got, expected, 0.01 * expected) << entries[i].title;
    std::printf("%s: browser %.6f s, WAV %.6f s\n", entries[i].title.c_str(), got, expected);
  }
}

TEST(ReportPage, ChromiumReportsACorruptWavAsFailed) {
  TempDir dir;
  ReportEntry bad = render(dir, "bad", 0.5, 660);
  std::mt19937 rng(7);
  std::string noise(40000, '\0');
  for (char& c : noise) c = char(rng() & 0xff);
  std::ofstream(bad.wav_path, std::ios::binary) << noise;
  const std::vector<ReportEntry> entries = {render(dir, "good", 0.5, 660), bad};
  write_report_page(dir / "page.html", "One corrupt", entries, "");
  const std::optional<AudioStatus> s = play_in_chromium(dir, dir / "page.html");
  ASSERT_TRUE(s);
  EXPECT_TRUE(s->done);
  EXPECT_EQ(s->loaded, 1);
  EXPECT_EQ(s->failed, 1);
  ASSERT_EQ(s->durations.size(), 2u);
  EXPECT_NEAR(std::atof(s->durations[0].c_str()), 0.5, 0.005);
  EXPECT_EQ(s->durations[1], "");
}

}  // namespace
