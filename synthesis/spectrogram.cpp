#include "synthesis/spectrogram.h"

#include <fftw3.h>
#include <png.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <csetjmp>
#include <cstdio>
#include <mutex>

#include "common/atomic_file.h"
#include "common/error.h"

namespace shellsound {
namespace {

constexpr double kReferencePressure = 20e-6;  // Pa: the SPL reference, so levels are dB SPL
constexpr int kMaxColumns = 1600;             // wider pictures only make the report page heavy
constexpr int kMaxHeight = 8192;

// FFTW's planner keeps global state: creating or destroying plans from two threads at once
// corrupts it (fftw_execute on distinct buffers is safe).
std::mutex fftw_planner_mutex;

struct R2cPlan {
  int n;
  double* in;
  fftw_complex* out;
  fftw_plan plan;
  explicit R2cPlan(int n_) : n(n_) {
    std::lock_guard<std::mutex> lock(fftw_planner_mutex);
    in = fftw_alloc_real(size_t(n));
    out = fftw_alloc_complex(size_t(n / 2 + 1));
    // FFTW_ESTIMATE: measuring would overwrite the buffers and take longer than the transforms.
    plan = fftw_plan_dft_r2c_1d(n, in, out, FFTW_ESTIMATE);
  }
  ~R2cPlan() {
    std::lock_guard<std::mutex> lock(fftw_planner_mutex);
    fftw_destroy_plan(plan);
    fftw_free(out);
    fftw_free(in);
  }
  R2cPlan(const R2cPlan&) = delete;
  R2cPlan& operator=(const R2cPlan&) = delete;
};

// matplotlib's magma at entries 0, 16, ..., 240, 255 of its 256; linear between them is within
// 1/255 of the full table.
struct ColourStop {
  double t, r, g, b;
};
constexpr std::array<ColourStop, 17> kMagma{{
    {0 / 255.0, 0.001462, 0.000466, 0.013866},   {16 / 255.0, 0.039608, 0.031090, 0.133515},
    {32 / 255.0, 0.113094, 0.065492, 0.276784},  {48 / 255.0, 0.211718, 0.061992, 0.418647},
    {64 / 255.0, 0.316654, 0.071690, 0.485380},  {80 / 255.0, 0.414709, 0.110431, 0.504662},
    {96 / 255.0, 0.512831, 0.148179, 0.507648},  {112 / 255.0, 0.613617, 0.181811, 0.498536},
    {128 / 255.0, 0.716387, 0.214982, 0.475290}, {144 / 255.0, 0.816914, 0.255895, 0.436461},
    {160 / 255.0, 0.904281, 0.319610, 0.388137}, {176 / 255.0, 0.960949, 0.418323, 0.359630},
    {192 / 255.0, 0.986700, 0.535582, 0.382210}, {208 / 255.0, 0.996096, 0.653659, 0.446213},
    {224 / 255.0, 0.996898, 0.769591, 0.534892}, {240 / 255.0, 0.992440, 0.884330, 0.640099},
    {255 / 255.0, 0.987053, 0.991438, 0.749504},
}};

void magma(double t, unsigned char* rgb) {
  t = std::clamp(t, 0.0, 1.0);
  size_t k = 1;
  while (k + 1 < kMagma.size() && kMagma[k].t < t) ++k;
  const ColourStop &a = kMagma[k - 1], &b = kMagma[k];
  const double u = (t - a.t) / (b.t - a.t);
  auto channel = [&](double ca, double cb) {
    return static_cast<unsigned char>(std::lround(255 * (ca + u * (cb - ca))));
  };
  rgb[0] = channel(a.r, b.r);
  rgb[1] = channel(a.g, b.g);
  rgb[2] = channel(a.b, b.b);
}

// libpng reports errors by longjmp, which must not cross C++ frames with destructors: this
// function holds only plain locals and returns false on any libpng error.
bool write_png_rgb(FILE* f, int width, int height, const unsigned char* rgb) {
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  if (!png) return false;
  png_infop info = png_create_info_struct(png);
  if (!info) {
    png_destroy_write_struct(&png, nullptr);
    return false;
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return false;
  }
  png_init_io(png, f);
  png_set_IHDR(png, info, png_uint_32(width), png_uint_32(height), 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  for (int r = 0; r < height; ++r)
    png_write_row(png, const_cast<png_bytep>(rgb + size_t(r) * size_t(width) * 3));
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  return true;
}

// ---- text: a 5×7 pixel font ----------------------------------------------------------------
// Each glyph is 5 columns by 8 rows: capitals and digits fill rows 0-6, lower case has its
// x-height in rows 2-6 and descenders in row 7. Rows not given are blank. Characters outside
// the table are drawn as '?'.
struct Glyph {
  char c;
  const char* rows[8];
};
constexpr Glyph kFont[] = {
    {' ', {}},
    {'!', {"  #  ", "  #  ", "  #  ", "  #  ", "  #  ", "     ", "  #  "}},
    {'"', {" # # ", " # # "}},
    {'#', {" # # ", " # # ", "#####", " # # ", "#####", " # # ", " # # "}},
    {'%', {"##   ", "##  #", "   # ", "  #  ", " #   ", "#  ##", "   ##"}},
    {'&', {" ##  ", "#  # ", "# #  ", " #   ", "# # #", "#  # ", " ## #"}},
    {'\'', {"  #  ", "  #  ", " #   "}},
    {'(', {"   # ", "  #  ", " #   ", " #   ", " #   ", "  #  ", "   # "}},
    {')', {" #   ", "  #  ", "   # ", "   # ", "   # ", "  #  ", " #   "}},
    {'*', {"     ", "  #  ", "# # #", " ### ", "# # #", "  #  "}},
    {'+', {"     ", "  #  ", "  #  ", "#####", "  #  ", "  #  "}},
    {',', {"     ", "     ", "     ", "     ", "     ", " ##  ", "  #  ", " #   "}},
    {'-', {"     ", "     ", "     ", " ### "}},
    {'.', {"     ", "     ", "     ", "     ", "     ", " ##  ", " ##  "}},
    {'/', {"     ", "    #", "   # ", "  #  ", " #   ", "#    "}},
    {'0', {" ### ", "#   #", "#  ##", "# # #", "##  #", "#   #", " ### "}},
    {'1', {"  #  ", " ##  ", "  #  ", "  #  ", "  #  ", "  #  ", " ### "}},
    {'2', {" ### ", "#   #", "    #", "   # ", "  #  ", " #   ", "#####"}},
    {'3', {"#####", "   # ", "  #  ", "   # ", "    #", "#   #", " ### "}},
    {'4', {"   # ", "  ## ", " # # ", "#  # ", "#####", "   # ", "   # "}},
    {'5', {"#####", "#    ", "#### ", "    #", "    #", "#   #", " ### "}},
    {'6', {"  ## ", " #   ", "#    ", "#### ", "#   #", "#   #", " ### "}},
    {'7', {"#####", "    #", "   # ", "  #  ", " #   ", " #   ", " #   "}},
    {'8', {" ### ", "#   #", "#   #", " ### ", "#   #", "#   #", " ### "}},
    {'9', {" ### ", "#   #", "#   #", " ####", "    #", "   # ", " ##  "}},
    {':', {"     ", " ##  ", " ##  ", "     ", " ##  ", " ##  "}},
    {';', {"     ", " ##  ", " ##  ", "     ", " ##  ", "  #  ", " #   "}},
    {'<', {"   # ", "  #  ", " #   ", "#    ", " #   ", "  #  ", "   # "}},
    {'=', {"     ", "     ", "#####", "     ", "#####"}},
    {'>', {" #   ", "  #  ", "   # ", "    #", "   # ", "  #  ", " #   "}},
    {'?', {" ### ", "#   #", "    #", "   # ", "  #  ", "     ", "  #  "}},
    {'@', {" ### ", "#   #", "# ###", "# # #", "# ###", "#    ", " ####"}},
    {'A', {" ### ", "#   #", "#   #", "#####", "#   #", "#   #", "#   #"}},
    {'B', {"#### ", "#   #", "#   #", "#### ", "#   #", "#   #", "#### "}},
    {'C', {" ### ", "#   #", "#    ", "#    ", "#    ", "#   #", " ### "}},
    {'D', {"#### ", "#   #", "#   #", "#   #", "#   #", "#   #", "#### "}},
    {'E', {"#####", "#    ", "#    ", "#### ", "#    ", "#    ", "#####"}},
    {'F', {"#####", "#    ", "#    ", "#### ", "#    ", "#    ", "#    "}},
    {'G', {" ### ", "#   #", "#    ", "# ###", "#   #", "#   #", " ####"}},
    {'H', {"#   #", "#   #", "#   #", "#####", "#   #", "#   #", "#   #"}},
    {'I', {" ### ", "  #  ", "  #  ", "  #  ", "  #  ", "  #  ", " ### "}},
    {'J', {"  ###", "   # ", "   # ", "   # ", "   # ", "#  # ", " ##  "}},
    {'K', {"#   #", "#  # ", "# #  ", "##   ", "# #  ", "#  # ", "#   #"}},
    {'L', {"#    ", "#    ", "#    ", "#    ", "#    ", "#    ", "#####"}},
    {'M', {"#   #", "## ##", "# # #", "# # #", "#   #", "#   #", "#   #"}},
    {'N', {"#   #", "#   #", "##  #", "# # #", "#  ##", "#   #", "#   #"}},
    {'O', {" ### ", "#   #", "#   #", "#   #", "#   #", "#   #", " ### "}},
    {'P', {"#### ", "#   #", "#   #", "#### ", "#    ", "#    ", "#    "}},
    {'Q', {" ### ", "#   #", "#   #", "#   #", "# # #", "#  # ", " ## #"}},
    {'R', {"#### ", "#   #", "#   #", "#### ", "# #  ", "#  # ", "#   #"}},
    {'S', {" ####", "#    ", "#    ", " ### ", "    #", "    #", "#### "}},
    {'T', {"#####", "  #  ", "  #  ", "  #  ", "  #  ", "  #  ", "  #  "}},
    {'U', {"#   #", "#   #", "#   #", "#   #", "#   #", "#   #", " ### "}},
    {'V', {"#   #", "#   #", "#   #", "#   #", "#   #", " # # ", "  #  "}},
    {'W', {"#   #", "#   #", "#   #", "# # #", "# # #", "# # #", " # # "}},
    {'X', {"#   #", "#   #", " # # ", "  #  ", " # # ", "#   #", "#   #"}},
    {'Y', {"#   #", "#   #", " # # ", "  #  ", "  #  ", "  #  ", "  #  "}},
    {'Z', {"#####", "    #", "   # ", "  #  ", " #   ", "#    ", "#####"}},
    {'[', {" ### ", " #   ", " #   ", " #   ", " #   ", " #   ", " ### "}},
    {'\\', {"     ", "#    ", " #   ", "  #  ", "   # ", "    #"}},
    {']', {" ### ", "   # ", "   # ", "   # ", "   # ", "   # ", " ### "}},
    {'^', {"  #  ", " # # ", "#   #"}},
    {'_', {"     ", "     ", "     ", "     ", "     ", "     ", "#####"}},
    {'`', {" #   ", "  #  "}},
    {'a', {"     ", "     ", " ### ", "    #", " ####", "#   #", " ####"}},
    {'b', {"#    ", "#    ", "# ## ", "##  #", "#   #", "#   #", "#### "}},
    {'c', {"     ", "     ", " ### ", "#    ", "#    ", "#   #", " ### "}},
    {'d', {"    #", "    #", " ## #", "#  ##", "#   #", "#   #", " ####"}},
    {'e', {"     ", "     ", " ### ", "#   #", "#####", "#    ", " ### "}},
    {'f', {"  ## ", " #  #", " #   ", "###  ", " #   ", " #   ", " #   "}},
    {'g', {"     ", "     ", " ####", "#   #", "#   #", " ####", "    #", " ### "}},
    {'h', {"#    ", "#    ", "# ## ", "##  #", "#   #", "#   #", "#   #"}},
    {'i', {"  #  ", "     ", " ##  ", "  #  ", "  #  ", "  #  ", " ### "}},
    {'j', {"   # ", "     ", "  ## ", "   # ", "   # ", "   # ", "#  # ", " ##  "}},
    {'k', {"#    ", "#    ", "#  # ", "# #  ", "##   ", "# #  ", "#  # "}},
    {'l', {" ##  ", "  #  ", "  #  ", "  #  ", "  #  ", "  #  ", " ### "}},
    {'m', {"     ", "     ", "## # ", "# # #", "# # #", "#   #", "#   #"}},
    {'n', {"     ", "     ", "# ## ", "##  #", "#   #", "#   #", "#   #"}},
    {'o', {"     ", "     ", " ### ", "#   #", "#   #", "#   #", " ### "}},
    {'p', {"     ", "     ", "#### ", "#   #", "#   #", "#### ", "#    ", "#    "}},
    {'q', {"     ", "     ", " ####", "#   #", "#   #", " ####", "    #", "    #"}},
    {'r', {"     ", "     ", "# ## ", "##  #", "#    ", "#    ", "#    "}},
    {'s', {"     ", "     ", " ####", "#    ", " ### ", "    #", "#### "}},
    {'t', {" #   ", " #   ", "###  ", " #   ", " #   ", " #  #", "  ## "}},
    {'u', {"     ", "     ", "#   #", "#   #", "#   #", "#  ##", " ## #"}},
    {'v', {"     ", "     ", "#   #", "#   #", "#   #", " # # ", "  #  "}},
    {'w', {"     ", "     ", "#   #", "#   #", "# # #", "# # #", " # # "}},
    {'x', {"     ", "     ", "#   #", " # # ", "  #  ", " # # ", "#   #"}},
    {'y', {"     ", "     ", "#   #", "#   #", "#   #", " ####", "    #", " ### "}},
    {'z', {"     ", "     ", "#####", "   # ", "  #  ", " #   ", "#####"}},
    {'{', {"   # ", "  #  ", "  #  ", " #   ", "  #  ", "  #  ", "   # "}},
    {'|', {"  #  ", "  #  ", "  #  ", "  #  ", "  #  ", "  #  ", "  #  "}},
    {'}', {" #   ", "  #  ", "  #  ", "   # ", "  #  ", "  #  ", " #   "}},
    {'~', {"     ", "     ", " #   ", "# # #", "   # "}},
};

constexpr int kGlyphColumns = 5, kGlyphRows = 8;
constexpr int kTextScale = 2;                       // each font pixel is 2 × 2 image pixels
constexpr int kAdvance = (kGlyphColumns + 1) * kTextScale;  // one blank column between glyphs
constexpr int kTextHeight = kGlyphRows * kTextScale;

const Glyph& glyph(char c) {
  static const std::array<const Glyph*, 128> table = [] {
    std::array<const Glyph*, 128> t{};
    for (const Glyph& g : kFont) t[size_t((unsigned char)g.c)] = &g;
    return t;
  }();
  const unsigned char u = (unsigned char)c;
  const Glyph* g = u < 128 ? table[u] : nullptr;
  return g ? *g : *table['?'];
}

// One character per code point: a UTF-8 sequence (lead byte and its continuation bytes) is
// one '?', so "µs" takes two cells, not three.
std::string printable(const std::string& text) {
  std::string out;
  for (char c : text) {
    const unsigned char u = (unsigned char)c;
    if (u >= 0x80 && u < 0xC0) continue;
    out += u < 0x80 ? c : '?';
  }
  return out;
}

int text_width(const std::string& text) {
  const size_t n = printable(text).size();
  return n == 0 ? 0 : int(n) * kAdvance - kTextScale;
}

struct Rgb {
  unsigned char r, g, b;
};
constexpr Rgb kWhite{255, 255, 255}, kInk{34, 34, 34}, kAxis{51, 51, 51}, kEvent{0, 230, 255},
    kEventInk{0, 105, 135};

struct Canvas {
  int width, height;
  std::vector<unsigned char> rgb;
  Canvas(int w, int h) : width(w), height(h), rgb(size_t(w) * size_t(h) * 3, 255) {}
  unsigned char* at(int x, int y) { return &rgb[(size_t(y) * size_t(width) + size_t(x)) * 3]; }
  void set(int x, int y, Rgb c) {
    if (x < 0 || y < 0 || x >= width || y >= height) return;
    unsigned char* p = at(x, y);
    p[0] = c.r, p[1] = c.g, p[2] = c.b;
  }
  void fill(int x0, int y0, int w, int h, Rgb c) {
    for (int y = y0; y < y0 + h; ++y)
      for (int x = x0; x < x0 + w; ++x) set(x, y, c);
  }
  // Horizontal text with its top-left corner at (x, y).
  void text(int x, int y, const std::string& s, Rgb c) {
    const std::string t = printable(s);
    for (size_t i = 0; i < t.size(); ++i) {
      const Glyph& g = glyph(t[i]);
      for (int gy = 0; gy < kGlyphRows; ++gy) {
        if (!g.rows[gy]) continue;
        for (int gx = 0; gx < kGlyphColumns && g.rows[gy][gx]; ++gx)
          if (g.rows[gy][gx] == '#')
            fill(x + int(i) * kAdvance + gx * kTextScale, y + gy * kTextScale, kTextScale, kTextScale, c);
      }
    }
  }
  // Text turned a quarter turn anticlockwise (read bottom to top): its baseline runs up the
  // image, the glyphs' tops face left, and (x, y) is the bottom-left corner of its box.
  void text_up(int x, int y, const std::string& s, Rgb c) {
    const std::string t = printable(s);
    for (size_t i = 0; i < t.size(); ++i) {
      const Glyph& g = glyph(t[i]);
      for (int gy = 0; gy < kGlyphRows; ++gy) {
        if (!g.rows[gy]) continue;
        for (int gx = 0; gx < kGlyphColumns && g.rows[gy][gx]; ++gx)
          if (g.rows[gy][gx] == '#') {
            const int along = int(i) * kAdvance + gx * kTextScale;  // from the start of the text
            fill(x + gy * kTextScale, y - along - kTextScale + 1, kTextScale, kTextScale, c);
          }
      }
    }
  }
};

// ---- rasterising -------------------------------------------------------------------------

void check_spectrogram(const Spectrogram& s, const std::string& what) {
  const int bins = int(s.power_db.rows()), frames = int(s.power_db.cols());
  if (frames == 0 || s.sample_rate <= 0 || s.fft_size < 2 || s.hop <= 0 || bins != s.fft_size / 2 + 1)
    throw InputError(what + ": the spectrogram is empty or inconsistent", "make it with compute_spectrogram");
}

void check_levels(double max_frequency, double dynamic_range_db, const std::string& what) {
  if (!(max_frequency > 0) || !std::isfinite(max_frequency))
    throw InputError(what + ": maximum frequency " + std::to_string(max_frequency) + " Hz",
                     "give a positive frequency, e.g. 8000");
  if (!(dynamic_range_db > 0) || !std::isfinite(dynamic_range_db))
    throw InputError(what + ": dynamic range " + std::to_string(dynamic_range_db) + " dB",
                     "give a positive range, e.g. 80");
}

// The picture's levels, [height, columns.size()], top row first: column c is the maximum over
// frames [columns[c].first, columns[c].second); then rows, bottom up, the maximum of the bins
// inside a row's band (0 to top_frequency in `height` bands) or, where rows are finer than bins,
// the level interpolated linearly at the band's centre.
Eigen::MatrixXf raster(const Spectrogram& s, const std::vector<std::pair<int, int>>& columns, double top_frequency,
                       int height) {
  const int bins = int(s.power_db.rows()), width = int(columns.size());
  const double bin_width = double(s.sample_rate) / s.fft_size;
  Eigen::MatrixXf by_column(bins, width);
  for (int c = 0; c < width; ++c) {
    const auto [f0, f1] = columns[size_t(c)];
    by_column.col(c) = s.power_db.middleCols(f0, std::max(1, f1 - f0)).rowwise().maxCoeff();
  }
  Eigen::MatrixXf image(height, width);
  for (int y = 0; y < height; ++y) {
    const double b0 = y * top_frequency / height / bin_width, b1 = (y + 1) * top_frequency / height / bin_width;
    const int k0 = int(std::ceil(b0)), k1 = std::min(int(std::floor(b1)), bins - 1);
    const int row = height - 1 - y;
    if (k0 <= k1) {
      image.row(row) = by_column.middleRows(k0, k1 - k0 + 1).colwise().maxCoeff();
    } else {
      const double bc = std::min(0.5 * (b0 + b1), double(bins - 1));
      const int k = std::min(int(bc), bins - 2);
      const float u = float(bc - k);
      image.row(row) = (1 - u) * by_column.row(k) + u * by_column.row(k + 1);
    }
  }
  return image;
}

void write_png_file(const std::string& path, int width, int height, const std::vector<unsigned char>& rgb,
                    const std::string& what) {
  write_atomically(path, [&](const std::string& tmp) {
    FILE* f = std::fopen(tmp.c_str(), "wb");
    if (!f) throw InputError(what + ": cannot open for writing", "choose a writable path");
    const bool ok = write_png_rgb(f, width, height, rgb.data());
    const bool closed = std::fclose(f) == 0;
    if (!ok || !closed) throw InputError(what + ": writing failed (disk full?)", "free space or choose another path");
  });
}

// ---- the figure --------------------------------------------------------------------------

// Margins and strips, in pixels (text is kTextHeight = 16 tall).
constexpr int kTopMargin = 8;
constexpr int kTitleStrip = 26;       // above each plot: the panel's title
constexpr int kEventRow = 18;         // one row of event labels
constexpr int kEventStripPad = 6;     // below the event labels, where their ticks run down
constexpr int kTick = 6;              // tick length outside the frame
constexpr int kAxisStrip = 1 + kTick + 4 + kTextHeight + 8;  // below each plot: frame, ticks, labels
constexpr int kBottomMargin = kTextHeight + 10;              // "time (s)" under the last panel
constexpr int kTickLabelChars = 4;  // "1800" (Hz), "0.25" (kHz)
constexpr int kPlotLeft = 8 + kTextHeight + 12 + kTickLabelChars * kAdvance + 4 + kTick + 1;
constexpr int kBarGap = 28, kBarWidth = 20;
constexpr int kRightMargin = 1 + kTick + 4 + 4 * kAdvance + 10;  // bar frame, ticks, "-120"
constexpr int kMaxEventRows = 3;
constexpr int kMaxPanels = 16;
constexpr int kMaxPlotSide = 4000;

double duration_of(const Spectrogram& s) {
  const long long n = s.samples > 0 ? s.samples : (long long)(s.power_db.cols() - 1) * s.hop + s.fft_size;
  return double(n) / s.sample_rate;
}

struct EventLabel {
  int column, x, row;  // the marker's column, the label's left edge, its row in the strip
  std::string text;
};

// Each labelled event inside the time axis, in time order, in the first row where it clears
// the labels already there (its text starts right of the marker, or ends left of it where it
// would run past the plot, so that labels stay clear of the colour bar's unit); where no row is
// clear, the row whose last label ends first.
std::vector<EventLabel> place_event_labels(const SpectrogramFigureLayout& l,
                                           const std::vector<std::pair<double, std::string>>& events) {
  std::vector<std::pair<double, std::string>> sorted = events;
  std::stable_sort(sorted.begin(), sorted.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<EventLabel> out;
  std::vector<int> row_end;
  for (const auto& [t, label] : sorted) {
    const int column = l.time_column(t);
    if (column < 0 || label.empty()) continue;
    const int w = text_width(label);
    int x = column + 4;
    if (x + w > l.plot_left + l.plot_width) x = std::max(0, column - 4 - w);
    const int left = std::min(x, column);
    int row = -1;
    for (size_t r = 0; r < row_end.size() && row < 0; ++r)
      if (row_end[r] + 8 <= left) row = int(r);
    if (row < 0 && int(row_end.size()) < kMaxEventRows) {
      row = int(row_end.size());
      row_end.push_back(0);
    }
    if (row < 0) row = int(std::min_element(row_end.begin(), row_end.end()) - row_end.begin());
    row_end[size_t(row)] = std::max(x + w, column);
    out.push_back({column, x, row, label});
  }
  return out;
}

double nice_step(double span, int count) {
  const double raw = span / std::max(1, count);
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0})
    if (m * magnitude >= raw * (1 - 1e-9)) return m * magnitude;
  return 10 * magnitude;
}

// v with as many decimals as `step` needs (0.5 -> 1, 0.05 -> 2, 20 -> 0), never "-0".
std::string tick_label(double v, double step) {
  const int decimals = std::max(0, int(std::ceil(-std::log10(step) - 1e-9)));
  if (std::abs(v) < 1e-6 * step) v = 0;
  char text[64];
  std::snprintf(text, sizeof text, "%.*f", decimals, v);
  return text;
}

// Multiples of step in [lo, hi].
std::vector<double> ticks(double lo, double hi, double step) {
  std::vector<double> out;
  for (long long k = (long long)std::ceil(lo / step - 1e-9); k * step <= hi + 1e-9 * step; ++k) out.push_back(k * step);
  return out;
}

}  // namespace

double Spectrogram::frequency(int bin) const { return double(bin) * sample_rate / fft_size; }

double Spectrogram::time(int frame) const { return (double(frame) * hop + 0.5 * fft_size) / sample_rate; }

Spectrogram compute_spectrogram(const std::vector<double>& samples, int sample_rate, int fft_size, int hop) {
  if (samples.empty())
    throw InputError("spectrogram: the signal has no samples", "render a sound of non-zero duration first");
  if (sample_rate <= 0)
    throw InputError("spectrogram: sample rate " + std::to_string(sample_rate) + " Hz", "give a positive rate");
  if (fft_size < 16 || fft_size % 2 != 0)
    throw InputError("spectrogram: FFT size " + std::to_string(fft_size) + " is odd or below 16",
                     "use an even size such as 1024, 2048 or 4096");
  if (hop <= 0)
    throw InputError("spectrogram: hop " + std::to_string(hop) + " samples", "give a positive hop, e.g. fft_size/4");

  const long long total = (long long)samples.size();
  const int frames =
      total <= fft_size ? 1 : 1 + int((total - fft_size + hop - 1) / hop);  // ceil: keep the tail
  const int bins = fft_size / 2 + 1;

  Spectrogram s;
  s.sample_rate = sample_rate;
  s.fft_size = fft_size;
  s.hop = hop;
  s.samples = total;
  s.power_db.resize(bins, frames);

  // Periodic Hann: its sum is exactly fft_size/2 and a bin-centred tone leaks into exactly two
  // neighbours.
  std::vector<double> window(static_cast<size_t>(fft_size));
  double window_sum = 0;
  for (int i = 0; i < fft_size; ++i) {
    window[size_t(i)] = 0.5 - 0.5 * std::cos(2 * M_PI * i / fft_size);
    window_sum += window[size_t(i)];
  }
  // |X_k| of A sin(...) centred on bin k is A Σw / 2: the one-sided factor 2 (not at DC or
  // Nyquist, which have no mirror) makes 2|X_k|²/(Σw)² = A²/2, the tone's mean square.
  const double scale = 1.0 / (window_sum * window_sum * kReferencePressure * kReferencePressure);
  const double floor_power = std::pow(10.0, kSpectrogramFloorDb / 10);

  R2cPlan fft(fft_size);
  for (int f = 0; f < frames; ++f) {
    const long long start = (long long)f * hop;
    for (int i = 0; i < fft_size; ++i) {
      const long long n = start + i;
      fft.in[i] = n < total ? window[size_t(i)] * samples[size_t(n)] : 0.0;
    }
    fftw_execute(fft.plan);
    for (int k = 0; k < bins; ++k) {
      const double re = fft.out[k][0], im = fft.out[k][1];
      const double one_sided = (k == 0 || k == bins - 1) ? 1.0 : 2.0;
      const double power = one_sided * (re * re + im * im) * scale;
      // !(power > floor) also catches NaN from a non-finite sample, which would otherwise
      // propagate into the colour scale.
      s.power_db(k, f) = float(10 * std::log10(power > floor_power ? power : floor_power));
    }
  }
  return s;
}

void write_spectrogram_png(const Spectrogram& s, const std::string& path, double max_frequency,
                           double dynamic_range_db, int height) {
  const std::string what = "spectrogram PNG " + path;
  check_spectrogram(s, what);
  check_levels(max_frequency, dynamic_range_db, what);
  if (height < 1 || height > kMaxHeight)
    throw InputError(what + ": height " + std::to_string(height) + " px",
                     "give a height between 1 and " + std::to_string(kMaxHeight));
  require_writable_output(path);

  const int frames = int(s.power_db.cols()), width = std::min(frames, kMaxColumns);
  std::vector<std::pair<int, int>> columns(static_cast<size_t>(width));
  for (int c = 0; c < width; ++c)
    columns[size_t(c)] = {int((long long)c * frames / width), int((long long)(c + 1) * frames / width)};
  const Eigen::MatrixXf image = raster(s, columns, std::min(max_frequency, 0.5 * s.sample_rate), height);
  const double loudest = image.maxCoeff();
  std::vector<unsigned char> rgb(size_t(width) * size_t(height) * 3);
  for (int r = 0; r < height; ++r)
    for (int c = 0; c < width; ++c)
      magma(1 + (image(r, c) - loudest) / dynamic_range_db, &rgb[(size_t(r) * size_t(width) + size_t(c)) * 3]);
  write_png_file(path, width, height, rgb, what);
}

int SpectrogramFigureLayout::time_column(double t) const {
  if (!(t >= 0) || t > seconds || seconds <= 0) return -1;
  return plot_left + std::min(plot_width - 1, int(std::floor(t / seconds * plot_width)));
}

SpectrogramFigureLayout spectrogram_figure_layout(const std::vector<Spectrogram>& panels,
                                                  const std::vector<std::pair<double, std::string>>& events,
                                                  int plot_width, int plot_height) {
  const std::string what = "spectrogram figure";
  if (panels.empty() || int(panels.size()) > kMaxPanels)
    throw InputError(what + ": " + std::to_string(panels.size()) + " panels",
                     "give between 1 and " + std::to_string(kMaxPanels) + " spectrograms");
  for (const Spectrogram& s : panels) check_spectrogram(s, what);
  for (const Spectrogram& s : panels)
    if (s.sample_rate != panels[0].sample_rate)
      throw InputError(what + ": panels at " + std::to_string(panels[0].sample_rate) + " and " +
                           std::to_string(s.sample_rate) + " Hz",
                       "compute every panel's spectrogram at one sample rate (they share the frequency axis)");
  for (int side : {plot_width, plot_height})
    if (side < 50 || side > kMaxPlotSide)
      throw InputError(what + ": plot size " + std::to_string(plot_width) + " x " + std::to_string(plot_height) + " px",
                       "give sides between 50 and " + std::to_string(kMaxPlotSide) + " px");
  SpectrogramFigureLayout l;
  l.plot_left = kPlotLeft;
  l.plot_width = plot_width;
  l.plot_height = plot_height;
  l.bar_left = kPlotLeft + plot_width + 1 + kBarGap;
  l.bar_width = kBarWidth;
  l.width = l.bar_left + kBarWidth + kRightMargin;
  for (const Spectrogram& s : panels) l.seconds = std::max(l.seconds, duration_of(s));
  for (const EventLabel& e : place_event_labels(l, events)) l.event_rows = std::max(l.event_rows, e.row + 1);
  int y = kTopMargin;
  for (size_t p = 0; p < panels.size(); ++p) {
    y += kTitleStrip;
    if (p == 0 && l.event_rows > 0) y += l.event_rows * kEventRow + kEventStripPad;
    y += 1;  // the frame's top row
    l.plot_top.push_back(y);
    y += plot_height + kAxisStrip;
  }
  l.height = y + kBottomMargin;
  return l;
}

void write_spectrogram_figure(const std::vector<Spectrogram>& panels, const std::vector<std::string>& panel_titles,
                              const std::vector<std::pair<double, std::string>>& events, const std::string& path,
                              double max_frequency, double dynamic_range_db, int plot_width, int plot_height) {
  const std::string what = "spectrogram figure " + path;
  const SpectrogramFigureLayout l = spectrogram_figure_layout(panels, events, plot_width, plot_height);
  if (panel_titles.size() != panels.size())
    throw InputError(what + ": " + std::to_string(panel_titles.size()) + " titles for " +
                         std::to_string(panels.size()) + " panels",
                     "give one title per panel");
  check_levels(max_frequency, dynamic_range_db, what);
  require_writable_output(path);

  const int W = plot_width, H = plot_height;
  const Spectrogram& first = panels[0];
  const double top_frequency = std::min(max_frequency, 0.5 * first.sample_rate);

  // Column c covers [c, c + 1) × seconds / W: the frames whose window centres lie inside it, or
  // the nearest frame where none does.
  std::vector<Eigen::MatrixXf> images;
  for (const Spectrogram& s : panels) {
    const int frames = int(s.power_db.cols());
    const double half = 0.5 * s.fft_size, rate = s.sample_rate;
    auto first_frame_from = [&](double t) {  // the first frame whose centre is at or after t
      return int(std::clamp(std::ceil((t * rate - half) / s.hop), 0.0, double(frames)));
    };
    std::vector<std::pair<int, int>> columns(static_cast<size_t>(W));
    for (int c = 0; c < W; ++c) {
      const double a = c * l.seconds / W, b = (c + 1) * l.seconds / W;
      int f0 = first_frame_from(a), f1 = first_frame_from(b);
      if (f0 >= f1) {
        f0 = int(std::clamp(std::lround((0.5 * (a + b) * rate - half) / s.hop), 0L, long(frames - 1)));
        f1 = f0 + 1;
      }
      columns[size_t(c)] = {f0, f1};
    }
    images.push_back(raster(s, columns, top_frequency, H));
  }
  double loudest = images[0].maxCoeff();
  for (const Eigen::MatrixXf& image : images) loudest = std::max(loudest, double(image.maxCoeff()));
  const double quietest = loudest - dynamic_range_db;

  Canvas canvas(l.width, l.height);
  auto frame = [&](int x0, int y0, int w, int h) {  // one pixel outside the w × h box
    canvas.fill(x0 - 1, y0 - 1, w + 2, 1, kAxis);
    canvas.fill(x0 - 1, y0 + h, w + 2, 1, kAxis);
    canvas.fill(x0 - 1, y0, 1, h, kAxis);
    canvas.fill(x0 + w, y0, 1, h, kAxis);
  };

  const bool khz = top_frequency >= 2000;
  const double unit = khz ? 1000 : 1;
  const double f_step = nice_step(top_frequency / unit, H / 50);
  const double t_step = nice_step(l.seconds, W / 100);
  const std::vector<EventLabel> labels = place_event_labels(l, events);
  std::vector<int> event_columns;
  for (const auto& e : events)
    if (l.time_column(e.first) >= 0) event_columns.push_back(l.time_column(e.first));

  for (size_t p = 0; p < panels.size(); ++p) {
    const int top = l.plot_top[p];
    // Title, and above the first panel the colour bar's unit.
    const int strip = p == 0 ? kTopMargin : top - 1 - kTitleStrip;  // the title strip's top
    canvas.text(l.plot_left, strip + 5, panel_titles[p], kInk);
    // Data.
    const Eigen::MatrixXf& image = images[p];
    for (int r = 0; r < H; ++r)
      for (int c = 0; c < W; ++c)
        magma((image(r, c) - quietest) / dynamic_range_db, canvas.at(l.plot_left + c, top + r));
    frame(l.plot_left, top, W, H);
    // Frequency axis: ticks left of the frame, labels right-aligned against them.
    for (double f : ticks(0, top_frequency / unit, f_step)) {
      const int row = top + H - 1 - std::clamp(int(std::floor(f * unit / top_frequency * H)), 0, H - 1);
      canvas.fill(l.plot_left - 1 - kTick, row, kTick, 1, kAxis);
      const std::string label = tick_label(f, f_step);
      canvas.text(l.plot_left - 1 - kTick - 4 - text_width(label), row - 7, label, kInk);
    }
    const std::string f_title = khz ? "frequency (kHz)" : "frequency (Hz)";
    const std::string f_axis = text_width(f_title) <= H ? f_title : (khz ? "kHz" : "Hz");
    canvas.text_up(8, top + (H + text_width(f_axis)) / 2, f_axis, kInk);
    // Time axis: ticks below the frame, labels centred under them.
    for (double t : ticks(0, l.seconds, t_step)) {
      const int column = l.time_column(t);
      if (column < 0) continue;
      canvas.fill(column, top + H + 1, 1, kTick, kAxis);
      const std::string label = tick_label(t, t_step);
      canvas.text(column - text_width(label) / 2, top + H + 1 + kTick + 4, label, kInk);
    }
    // Events: a solid tick at the top of the plot, then a dashed line down through it.
    for (int column : event_columns)
      for (int r = 0; r < H; ++r)
        if (r < 10 || r % 8 < 4) canvas.set(column, top + r, kEvent);
  }
  const std::string t_title = "time (s)";
  canvas.text(l.plot_left + (W - text_width(t_title)) / 2, l.plot_top.back() + H + kAxisStrip, t_title, kInk);

  // Event labels above the first plot, each with a tick from its row down to the frame.
  const int strip_top = l.plot_top[0] - 1 - l.event_rows * kEventRow - kEventStripPad;
  for (const EventLabel& e : labels) {
    const int y = strip_top + e.row * kEventRow;
    canvas.fill(e.column, y, 1, l.plot_top[0] - 1 - y, kEvent);
    canvas.text(e.x, y + 1, e.text, kEventInk);
  }

  // The colour bar beside the first panel: loudest at the top, quietest at the bottom, ticks at
  // round levels in dB SPL.
  const int bar_top = l.plot_top[0];
  for (int r = 0; r < H; ++r) {
    unsigned char rgb[3];
    magma(1 - double(r) / (H - 1), rgb);
    canvas.fill(l.bar_left, bar_top + r, l.bar_width, 1, {rgb[0], rgb[1], rgb[2]});
  }
  frame(l.bar_left, bar_top, l.bar_width, H);
  canvas.text(l.bar_left, bar_top - 1 - kTitleStrip + 5, "dB SPL", kInk);
  const double db_step = nice_step(dynamic_range_db, H / 40);
  for (double v : ticks(quietest, loudest, db_step)) {
    const int row = bar_top + int(std::lround((loudest - v) / dynamic_range_db * (H - 1)));
    canvas.fill(l.bar_left + l.bar_width + 1, row, kTick, 1, kAxis);
    canvas.text(l.bar_left + l.bar_width + 1 + kTick + 4, row - 7, tick_label(v, db_step), kInk);
  }

  write_png_file(path, l.width, l.height, canvas.rgb, what);
}

}  // namespace shellsound
