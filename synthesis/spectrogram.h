#pragma once
// Short-time power spectra of a rendered sound and their picture (for the report page): Hann
// windows through FFTW, levels in dB SPL, drawn with a perceptual colour map either as bare
// pixels or as a figure with axes, a colour bar, one panel per listener and event markers.
#include <Eigen/Core>
#include <string>
#include <utility>
#include <vector>

namespace shellsound {

// Levels below this (dB re (20 µPa)²) are clamped to it, so silence gives a finite picture
// (log10(0) would be -inf and poison the colour scale's maximum).
constexpr double kSpectrogramFloorDb = -200;

struct Spectrogram {
  int sample_rate = 0, fft_size = 0, hop = 0;
  // The signal's length: the figure's time axis spans [0, samples / sample_rate] (0: up to the
  // end of the last window).
  long long samples = 0;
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

// Writes the spectrogram alone (no axes or labels) as an RGB PNG, atomically: time left to
// right, 0 Hz at the bottom up to max_frequency (clamped to Nyquist) at the top, `height` rows;
// one column per frame, or at most 1600 columns each the maximum of its frames (so a short
// transient stays visible).
// Colours: magma from the loudest level shown (white-yellow) down dynamic_range_db (black).
// Throws InputError for an empty spectrogram, bad parameters or an unwritable path.
void write_spectrogram_png(const Spectrogram& s, const std::string& path, double max_frequency,
                           double dynamic_range_db = 80, int height = 400);

// Where write_spectrogram_figure puts things, in pixels from the image's top-left corner. Each
// panel's plot is plot_width × plot_height data pixels inside a one-pixel axis frame (the frame
// is the row above and below the plot and the column left and right of it). Time runs from 0 at
// the plot's left column to `seconds` past its right one: time t is column
// plot_left + floor(t / seconds × plot_width). The colour bar is bar_width × plot_height
// pixels beside the first panel, the loudest level in its top row and the quietest in its
// bottom row. Panel titles sit in a strip above each plot, event labels in a strip between the
// first title and the first plot, with as many rows (at most 3) as keep the labels apart.
struct SpectrogramFigureLayout {
  int width = 0, height = 0;
  int plot_left = 0, plot_width = 0, plot_height = 0;
  std::vector<int> plot_top;  // per panel, the first data row
  int bar_left = 0, bar_width = 0;
  int event_rows = 0;         // rows of event labels
  double seconds = 0;         // the time axis's end: the longest panel's duration
  // The column of time t, or -1 where t lies outside [0, seconds].
  int time_column(double t) const;
};

// The layout of a figure of these panels and events at this plot size (see the figure's checks
// for what throws).
SpectrogramFigureLayout spectrogram_figure_layout(const std::vector<Spectrogram>& panels,
                                                  const std::vector<std::pair<double, std::string>>& events,
                                                  int plot_width = 1000, int plot_height = 300);

// Writes a figure of one spectrogram panel per listener, stacked top to bottom, as an RGB PNG,
// atomically: each panel titled (panel_titles, one per panel), its time axis in seconds and its
// frequency axis (0 to max_frequency, clamped to Nyquist) in Hz, or in kHz from 2 kHz up, with
// ticks and labels; one colour bar labelled in dB SPL, the colour scale shared by all panels
// (magma from the loudest level of any panel down dynamic_range_db); and each event (time in s,
// label) as a dashed cyan line through every panel, a solid cyan tick at the top of each plot
// and its label above the first panel (an empty label draws the line and ticks only). Columns
// take the maximum over the frames whose window centres fall inside them, or the nearest frame
// where none does. Text is a built-in 5×7 pixel font (ASCII; other characters show as '?'),
// each font pixel 2 × 2. Colours: white background, axes and ticks #333333, text #222222,
// event lines and ticks #00E6FF, event labels #006987.
// Throws InputError for no panels, an empty or inconsistent spectrogram, panels of different
// sample rates, a title count that does not match, bad parameters or an unwritable path.
void write_spectrogram_figure(const std::vector<Spectrogram>& panels, const std::vector<std::string>& panel_titles,
                              const std::vector<std::pair<double, std::string>>& events, const std::string& path,
                              double max_frequency, double dynamic_range_db = 80, int plot_width = 1000,
                              int plot_height = 300);

}  // namespace shellsound
