#include "synthesis/audio_file.h"

#include <sndfile.h>

#include <cmath>
#include <stdexcept>

#include "common/atomic_file.h"
#include "common/error.h"

namespace shellsound {

bool supported_sample_rate(int rate) { return rate == 44100 || rate == 48000 || rate == 96000; }

void write_wav(const std::string& path, const std::vector<double>& samples, int sample_rate) {
  write_wav(path, std::vector<std::vector<double>>{samples}, sample_rate);
}

void write_wav(const std::string& path, const std::vector<std::vector<double>>& channels, int sample_rate) {
  if (channels.empty()) throw std::invalid_argument("write_wav: no channels");
  const size_t frames = channels[0].size(), nc = channels.size();
  std::vector<double> interleaved(frames * nc);
  for (size_t c = 0; c < nc; ++c) {
    if (channels[c].size() != frames) throw std::invalid_argument("write_wav: channels of different lengths");
    for (size_t n = 0; n < frames; ++n) {
      if (!std::isfinite(channels[c][n]))
        throw NumericalError("sample " + std::to_string(n) + " of channel " + std::to_string(c) + " is not finite: no WAV written");
      interleaved[n * nc + c] = channels[c][n];
    }
  }
  require_writable_output(path);
  write_atomically(path, [&](const std::string& tmp) {
    SF_INFO info{};
    info.samplerate = sample_rate;
    info.channels = int(nc);
    info.format = SF_FORMAT_WAV | SF_FORMAT_FLOAT;
    SNDFILE* f = sf_open(tmp.c_str(), SFM_WRITE, &info);
    if (!f) throw InputError(path + ": cannot open for writing (" + sf_strerror(nullptr) + ")", "choose a writable path");
    // libsndfile's PEAK chunk stamps the write time: off, so the same sound is the same file.
    sf_command(f, SFC_SET_ADD_PEAK_CHUNK, nullptr, SF_FALSE);
    const sf_count_t n = sf_writef_double(f, interleaved.data(), sf_count_t(frames));
    const int err = sf_close(f);
    if (n != sf_count_t(frames) || err != 0)
      throw InputError(path + ": writing the WAV failed (disk full?)", "free space or choose another path");
  });
}

WavData read_wav(const std::string& path) {
  SF_INFO info{};
  SNDFILE* f = sf_open(path.c_str(), SFM_READ, &info);
  if (!f) throw InputError(path + ": not a readable sound file (" + sf_strerror(nullptr) + ")", "give a WAV file");
  std::vector<double> all(size_t(info.frames) * size_t(info.channels));
  sf_readf_double(f, all.data(), info.frames);
  sf_close(f);
  WavData w;
  w.sample_rate = info.samplerate;
  w.channels = info.channels;
  w.samples.resize(size_t(info.frames));
  for (sf_count_t n = 0; n < info.frames; ++n) w.samples[size_t(n)] = all[size_t(n) * size_t(info.channels)];
  w.channel_samples.assign(size_t(info.channels), std::vector<double>(size_t(info.frames)));
  for (sf_count_t n = 0; n < info.frames; ++n)
    for (int c = 0; c < info.channels; ++c) w.channel_samples[size_t(c)][size_t(n)] = all[size_t(n) * size_t(info.channels) + size_t(c)];
  return w;
}

}  // namespace shellsound
