#include "engine/jobs/interrupt.hpp"

#include <csignal>

namespace torsim::engine {

namespace {
volatile std::sig_atomic_t g_signal = 0;
extern "C" void record_signal(int signal) {
  g_signal = signal;
}
}  // namespace

void install_interrupt_handlers() {
  std::signal(SIGINT, record_signal);
  std::signal(SIGTERM, record_signal);
}

int interrupt_signal() {
  return static_cast<int>(g_signal);
}

void set_interrupt_signal_for_testing(int signal) {
  g_signal = signal;
}

}  // namespace torsim::engine
