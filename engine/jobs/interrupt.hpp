#pragma once
/// \file
/// SIGINT/SIGTERM during long commands ("nothing lost"): the handler only records the
/// signal; the job checks between its stages (and the run-up after each working cycle), writes
/// what it finished with results.json marked `"complete": false`, and stops with Interrupted,
/// which main() reports on stderr with exit code 130 (128 + SIGINT, the shell convention).

#include <stdexcept>
#include <string>

namespace torsim::engine {

/// Thrown when a signal asked the job to stop; the message says what was kept.
class Interrupted : public std::runtime_error {
 public:
  explicit Interrupted(const std::string& what) : std::runtime_error(what) {}
};

inline constexpr int kExitInterrupted = 130;

/// Installs the SIGINT and SIGTERM handlers (idempotent).
void install_interrupt_handlers();
/// The signal number received since installation, or 0.
int interrupt_signal();
/// For tests: as if `signal` had been received (0 clears).
void set_interrupt_signal_for_testing(int signal);

}  // namespace torsim::engine
