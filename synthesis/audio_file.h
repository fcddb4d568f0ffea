#pragma once
// Audio output: mono 32-bit float WAV through libsndfile, samples in pascals (no clipping, no
// normalization: float WAV holds values beyond ±1), written atomically.
#include <string>
#include <vector>

namespace shellsound {

// Sample rates the synthesizer writes (the 44.1, 48 and 96 kHz).
bool supported_sample_rate(int rate);

// Writes to a temporary name and renames; throws InputError (unwritable path) or
// NumericalError (non-finite samples: nothing is written).
void write_wav(const std::string& path, const std::vector<double>& samples, int sample_rate);
// One channel per listener (all the same length), interleaved.
void write_wav(const std::string& path, const std::vector<std::vector<double>>& channels, int sample_rate);

struct WavData {
  std::vector<double> samples;  // first channel
  std::vector<std::vector<double>> channel_samples;  // every channel
  int sample_rate = 0, channels = 0;
};
WavData read_wav(const std::string& path);

}  // namespace shellsound
