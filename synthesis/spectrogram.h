#pragma once
// Short-time power spectra of a rendered sound and their picture (for the report page): Hann
// windows through FFTW, levels in dB SPL, written as a PNG with a perceptual colour map.
#include <Eigen/Core>
#include <string>
#include <vector>

namespace shellsound {

// Levels below this (dB re (20 µPa)²) are clamped to it, so silence gives a finite picture
// (log10(0) would be -inf and poison the colour scale's maximum).
constexpr double kSpectrogramFloorDb = -200;

struct Spectrogram {
  int sample_rate = 0, fft_size = 0, hop = 0;
  // [bins = fft_size/2 + 1, frames]: one-sided power in dB re (20 µPa)², scaled so that a
  // sinusoid of amplitude A pascals centred on a bin reads its SPL, 10 log10((A²/2) / (20 µPa)²)
  // (off-centre it reads up to 1.4 dB less: the Hann window's scalloping loss).
  Eigen::MatrixXf power_db;
  double frequency(int bin) const;  // Hz, bin * sample_rate / fft_size
  double time(int frame) const;     // s, the centre of the frame's window
};

// Frame f covers samples [f*hop, f*hop + fft_size); the last frame is zero-padded so the tail is
// not dropped, and a signal shorter than one window gives one zero-padded frame. Throws
// InputError for no samples, a non-positive rate or hop, or an fft_size that is odd or < 16.
Spectrogram compute_spectrogram(const std::vector<double>& samples, int sample_rate, int fft_size = 2048,
                                int hop = 512);

// Writes the spectrogram as an RGB PNG, atomically: time left to right, 0 Hz at the bottom up
// to max_frequency (clamped to Nyquist) at the top, `height` rows; one column per frame, or
// at most 1600 columns each the maximum of its frames (so a short transient stays visible).
// Colours: magma from the loudest level shown (white-yellow) down dynamic_range_db (black).
// Throws InputError for an empty spectrogram, bad parameters or an unwritable path.
void write_spectrogram_png(const Spectrogram& s, const std::string& path, double max_frequency,
                           double dynamic_range_db = 80, int height = 400);

}  // namespace shellsound
