#pragma once
// Logging with levels (spdlog). Messages go to stderr so that tables on stdout stay clean.
#include <spdlog/spdlog.h>

#include <string>

namespace shellsound {

// level: "trace", "debug", "info", "warn", "error", "off".
void set_log_level(const std::string& level);

// Reports progress of long loops ("mode 12 of 200, 3.1 s elapsed, ~40 s left") at most every
// `interval_s` seconds.
class Progress {
 public:
  Progress(std::string what, long total, double interval_s = 2.0);
  void update(long done);

 private:
  std::string what_;
  long total_;
  double interval_s_, start_, last_;
};

double wall_seconds();

}  // namespace shellsound
