#include "molten/core/interrupt.h"

#include <signal.h>

#include <atomic>
#include <csignal>
#include <cstdio>

#include "molten/core/atomic_file.h"

namespace molten {
namespace {

std::atomic<int> received{0};
static_assert(std::atomic<int>::is_always_lock_free, "the signal handler needs a lock-free flag");

void onSignal(int signal) {
  int expected = 0;
  if (received.compare_exchange_strong(expected, signal)) return;
  // Second signal: the user does not want to wait for the in-flight work.
  removeAtomicTemporaries();
  std::signal(signal, SIG_DFL);
  std::raise(signal);
}

}  // namespace

void installInterruptHandlers() {
  struct sigaction action {};
  action.sa_handler = onSignal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = SA_RESTART;
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

int interruptSignal() { return received.load(); }

void stopIfRequested(const std::function<bool()>& stopRequested, const char* what) {
  if (stopRequested && stopRequested()) throw Interrupted(std::string("while ") + what);
}

const char* signalName(int signal) {
  if (signal == SIGINT) return "SIGINT";
  if (signal == SIGTERM) return "SIGTERM";
  static char buf[32];
  std::snprintf(buf, sizeof buf, "signal %d", signal);
  return buf;
}

}  // namespace molten
