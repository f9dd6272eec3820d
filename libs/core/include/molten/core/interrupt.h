#pragma once
// SIGINT/SIGTERM for long runs: the first signal only sets a flag that the work polls (so it can
// finish what is in flight and save it); a second one ends the process at once, after removing
// the temporary files of AtomicFiles still being written, so no partial output is left behind.

#include <functional>
#include <stdexcept>
#include <string>

namespace molten {

// Work that polls a stop request and gives up before it has anything worth keeping (loading,
// set-up) throws this; what() says when, e.g. "while estimating the per-face light power".
// Nothing the work would have written was written. Tools exit with 128 + the signal.
class Interrupted : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Throws Interrupted("while " + what) when `stopRequested` is set and returns true.
void stopIfRequested(const std::function<bool()>& stopRequested, const char* what);

// Installs the handlers for SIGINT and SIGTERM (idempotent).
void installInterruptHandlers();

// 0 until a signal arrived, then its number (SIGINT or SIGTERM). Async-signal-safe.
int interruptSignal();

// "SIGINT", "SIGTERM" or "signal N".
const char* signalName(int signal);

// The exit code a shell reports for a process ended by `signal`: 128 + signal (130, 143).
inline int exitCodeForSignal(int signal) { return 128 + signal; }

}  // namespace molten
