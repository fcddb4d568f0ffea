#include "synthesis/audio_file.h"

#include <sndfile.h>

#include <cmath>

#include "common/atomic_file.h"
#include "common/error.h"

namespace shellsound {

bool supported_sample_rate(int rate) { return rate == 44100 || rate == 48000 || rate == 96000; }

void write_wav(const std::string& path, const std::vector<double>& samples, int sample_rate) {
  for (size_t n = 0; n < samples.size(); ++n)
    if (!std::isfinite(samples[n]))
      throw NumericalError("sample " + std::to_string(n) + " is not finite: no WAV written");
  require_writable_output(path);
  write_atomically(path, [&](const std::string& tmp) {
    SF_INFO info{};
    info.samplerate = sample_rate;
    info.channels = 1;
    info.format = SF_FORMAT_WAV | SF_FORMAT_FLOAT;
    SNDFILE* f = sf_open(tmp.c_str(), SFM_WRITE, &info);
    if (!f) throw InputError(path + ": cannot open for writing (" + sf_strerror(nullptr) + ")", "choose a writable path");
    const sf_count_t n = sf_write_double(f, samples.data(), sf_count_t(samples.size()));
    const int err = sf_close(f);
    if (n != sf_count_t(samples.size()) || err != 0)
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
  return w;
}

}  // namespace shellsound
