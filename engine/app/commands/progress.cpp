/// \file
/// The progress line of the long commands (progress.hpp).

#include "engine/app/commands/progress.hpp"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <utility>

#include <fmt/format.h>

namespace torsim::engine {

ProgressLine::ProgressLine() : ProgressLine(stderr, isatty(fileno(stderr)) != 0, Clock::now) {}

ProgressLine::ProgressLine(std::FILE* out, bool terminal, std::function<Clock::time_point()> now)
    : out_(out), terminal_(terminal), now_(std::move(now)), started_(now_()) {}

ProgressLine::~ProgressLine() {
  finish();
}

void ProgressLine::update(const std::function<std::string()>& text) {
  if (!terminal_) return;
  const std::lock_guard lock(mutex_);
  if (finished_) return;
  const Clock::time_point now = now_();
  if (now - started_ < kProgressAfter || (shown_ && now - last_ < kProgressEvery)) return;
  last_ = now;
  const std::string line = text();
  // Blanks over the rest of a longer previous line.
  const std::size_t pad = width_ > line.size() ? width_ - line.size() : 0;
  std::fprintf(out_, "\r%s%*s", line.c_str(), static_cast<int>(pad), "");
  std::fflush(out_);
  width_ = line.size();
  shown_ = true;
}

void ProgressLine::finish() {
  const std::lock_guard lock(mutex_);
  if (shown_ && !finished_) {
    std::fprintf(out_, "\n");
    std::fflush(out_);
  }
  finished_ = true;
}

ProgressLine::Clock::duration ProgressLine::elapsed() const {
  return now_() - started_;
}

std::string progress_duration(double seconds) {
  const long s = std::lround(std::max(0.0, seconds));
  if (s >= 3600) return fmt::format("{} h {:02} min", s / 3600, (s % 3600) / 60);
  if (s >= 60) return fmt::format("{} min {:02} s", s / 60, s % 60);
  return fmt::format("{} s", s);
}

}  // namespace torsim::engine
