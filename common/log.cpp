#include "common/log.h"

#include <spdlog/sinks/stdout_color_sinks.h>

#include <chrono>

namespace shellsound {

void set_log_level(const std::string& level) {
  static bool sink_set = false;
  if (!sink_set) {
    spdlog::set_default_logger(spdlog::stderr_color_mt("shellsound"));
    spdlog::set_pattern("[%l] %v");
    sink_set = true;
  }
  spdlog::set_level(spdlog::level::from_str(level));
}

double wall_seconds() {
  using clock = std::chrono::steady_clock;
  return std::chrono::duration<double>(clock::now().time_since_epoch()).count();
}

Progress::Progress(std::string what, long total, double interval_s)
    : what_(std::move(what)), total_(total), interval_s_(interval_s), start_(wall_seconds()),
      last_(start_) {}

void Progress::update(long done) {
  const double now = wall_seconds();
  if (now - last_ < interval_s_ && done < total_) return;
  last_ = now;
  const double elapsed = now - start_;
  const double left = done > 0 ? elapsed * double(total_ - done) / double(done) : 0.0;
  spdlog::info("{}: {} of {}, {:.1f} s elapsed, ~{:.1f} s left", what_, done, total_, elapsed, left);
}

}  // namespace shellsound
