// Spectrograms (levels, decay slope, the PNG) and the self-contained report page, played by a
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
  EXPECT_NE(html.find("<pre># Report\n&lt;script&gt;alert(1)&lt;/script&gt;\n</pre>"), std::string::npos);
  EXPECT_EQ(html.find("<script>alert"), std::string::npos);
  EXPECT_EQ(html.find("file:"), std::string::npos);  // nothing refers outside the page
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
