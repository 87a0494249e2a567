#include "validation/cli/interrupt.h"

#include <csignal>

namespace omnilivo::cli {
namespace {

// The one piece of process state a signal handler may touch (async-signal-safe: a lock-free
// sig_atomic_t store); it cannot live in an object the handler has no pointer to.
volatile std::sig_atomic_t g_received_signal = 0;

struct sigaction g_previous_int, g_previous_term;

extern "C" void recordSignal(int signal) { g_received_signal = signal; }

}  // namespace

InterruptGuard::InterruptGuard() {
  g_received_signal = 0;
  struct sigaction action = {};
  action.sa_handler = recordSignal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESETHAND;  // a second signal takes the default action (terminates)
  sigaction(SIGINT, &action, &g_previous_int);
  sigaction(SIGTERM, &action, &g_previous_term);
}

InterruptGuard::~InterruptGuard() {
  sigaction(SIGINT, &g_previous_int, nullptr);
  sigaction(SIGTERM, &g_previous_term, nullptr);
}

int InterruptGuard::signal() const { return g_received_signal; }

const char* signalName(int signal) {
  switch (signal) {
    case SIGINT:
      return "SIGINT";
    case SIGTERM:
      return "SIGTERM";
    default:
      return "a signal";
  }
}

}  // namespace omnilivo::cli
