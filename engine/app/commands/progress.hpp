#pragma once
/// \file
/// The progress line of the long commands on stderr (docs/cli.md "Progress"): `run` stage by
/// stage, `sweep` (cases done, rate, time left), `simulate` and `runup`. Shown only when stderr
/// is a terminal (never in a pipe, a log file or a test) and only once the command has run for
/// kProgressAfter, redrawn in place ("\r") at most every kProgressEvery, ended by a newline before
/// anything else is printed (finish(), or the destructor when an exception passes).

#include <chrono>
#include <cstdio>
#include <functional>
#include <mutex>
#include <string>

namespace torsim::engine {

class ProgressLine {
 public:
  using Clock = std::chrono::steady_clock;
  /// Commands that finish sooner show nothing.
  static constexpr std::chrono::milliseconds kProgressAfter{2000};
  static constexpr std::chrono::milliseconds kProgressEvery{250};

  /// On stderr when it is a terminal.
  ProgressLine();
  /// On `out`, shown when `terminal`; `now` is the clock (tests give their own).
  ProgressLine(std::FILE* out, bool terminal, std::function<Clock::time_point()> now);
  ~ProgressLine();
  ProgressLine(const ProgressLine&) = delete;
  ProgressLine& operator=(const ProgressLine&) = delete;

  /// Redraws the line with text() when it is due (text() is only called then). Thread-safe:
  /// the sweep's workers call it.
  void update(const std::function<std::string()>& text);
  /// Ends the line with a newline if it was shown; later updates draw nothing.
  void finish();
  /// Time since construction.
  Clock::duration elapsed() const;

 private:
  std::FILE* out_;
  bool terminal_;
  std::function<Clock::time_point()> now_;
  Clock::time_point started_;
  Clock::time_point last_{};
  std::size_t width_ = 0;  ///< of the last line drawn (blanked when a shorter one follows).
  bool shown_ = false;
  bool finished_ = false;
  std::mutex mutex_;
};

/// "1 h 02 min", "3 min 20 s", "12 s": a duration for a progress line.
std::string progress_duration(double seconds);

}  // namespace torsim::engine
