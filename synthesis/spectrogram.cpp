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
  const int bins = int(s.power_db.rows()), frames = int(s.power_db.cols());
  if (frames == 0 || s.sample_rate <= 0 || s.fft_size < 2 || bins != s.fft_size / 2 + 1)
    throw InputError("spectrogram PNG " + path + ": the spectrogram is empty or inconsistent",
                     "make it with compute_spectrogram");
  if (!(max_frequency > 0) || !std::isfinite(max_frequency))
    throw InputError("spectrogram PNG " + path + ": maximum frequency " + std::to_string(max_frequency) + " Hz",
                     "give a positive frequency, e.g. 8000");
  if (!(dynamic_range_db > 0) || !std::isfinite(dynamic_range_db))
    throw InputError("spectrogram PNG " + path + ": dynamic range " + std::to_string(dynamic_range_db) + " dB",
                     "give a positive range, e.g. 80");
  if (height < 1 || height > kMaxHeight)
    throw InputError("spectrogram PNG " + path + ": height " + std::to_string(height) + " px",
                     "give a height between 1 and " + std::to_string(kMaxHeight));
  require_writable_output(path);

  const double top_frequency = std::min(max_frequency, 0.5 * s.sample_rate);
  const double bin_width = double(s.sample_rate) / s.fft_size;
  const int width = std::min(frames, kMaxColumns);

  // Columns first: each the maximum over its frames.
  Eigen::MatrixXf columns(bins, width);
  for (int c = 0; c < width; ++c) {
    const int f0 = int((long long)c * frames / width), f1 = int((long long)(c + 1) * frames / width);
    columns.col(c) = s.power_db.middleCols(f0, std::max(1, f1 - f0)).rowwise().maxCoeff();
  }
  // Then rows, bottom up: the maximum of the bins inside a row's band, or, where rows are finer
  // than bins, the level interpolated linearly at the band's centre.
  Eigen::MatrixXf image(height, width);
  for (int y = 0; y < height; ++y) {
    const double b0 = y * top_frequency / height / bin_width, b1 = (y + 1) * top_frequency / height / bin_width;
    const int k0 = int(std::ceil(b0)), k1 = std::min(int(std::floor(b1)), bins - 1);
    const int row = height - 1 - y;
    if (k0 <= k1) {
      image.row(row) = columns.middleRows(k0, k1 - k0 + 1).colwise().maxCoeff();
    } else {
      const double bc = std::min(0.5 * (b0 + b1), double(bins - 1));
      const int k = std::min(int(bc), bins - 2);
      const float u = float(bc - k);
      image.row(row) = (1 - u) * columns.row(k) + u * columns.row(k + 1);
    }
  }
  const double loudest = image.maxCoeff();
  std::vector<unsigned char> rgb(size_t(width) * size_t(height) * 3);
  for (int r = 0; r < height; ++r)
    for (int c = 0; c < width; ++c)
      magma(1 + (image(r, c) - loudest) / dynamic_range_db, &rgb[(size_t(r) * size_t(width) + size_t(c)) * 3]);

  write_atomically(path, [&](const std::string& tmp) {
    FILE* f = std::fopen(tmp.c_str(), "wb");
    if (!f) throw InputError("spectrogram PNG " + path + ": cannot open for writing", "choose a writable path");
    const bool ok = write_png_rgb(f, width, height, rgb.data());
    const bool closed = std::fclose(f) == 0;
    if (!ok || !closed)
      throw InputError("spectrogram PNG " + path + ": writing failed (disk full?)", "free space or choose another path");
  });
}

}  // namespace shellsound
