#include "molten/core/progress.h"

#include <unistd.h>

#include <algorithm>
#include <cstdio>

namespace molten {

Progress::Progress(std::string label, std::uint64_t total, std::string unit, double scale,
                   bool quiet)
    : label_(std::move(label)),
      unit_(std::move(unit)),
      total_(total),
      scale_(scale),
      enabled_(!quiet && ::isatty(STDERR_FILENO)),
      start_(std::chrono::steady_clock::now()),
      lastDraw_(start_) {}

Progress::~Progress() { finish(); }

void Progress::add(std::uint64_t amount) { maybeDraw(done_ += amount); }

void Progress::set(std::uint64_t done) {
  done_ = done;
  maybeDraw(done);
}

void Progress::maybeDraw(std::uint64_t done) {
  if (!enabled_) return;
  std::unique_lock lock(drawMutex_, std::try_to_lock);
  if (!lock.owns_lock()) return;
  const auto now = std::chrono::steady_clock::now();
  if (now - lastDraw_ < std::chrono::milliseconds(100)) return;
  lastDraw_ = now;
  draw(done);
}

void Progress::draw(std::uint64_t done) {
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double fraction = total_ ? std::min(1.0, double(done) / double(total_)) : 0.0;
  const double rate = seconds > 0 ? double(done) / scale_ / seconds : 0.0;
  const double eta = fraction > 0 ? seconds * (1.0 - fraction) / fraction : 0.0;
  std::fprintf(stderr, "\r%s: %5.1f%%  %.1f %s/s  ETA %.0fs   ", label_.c_str(), 100.0 * fraction,
               rate, unit_.c_str(), eta);
  std::fflush(stderr);
}

void Progress::finish() {
  if (!enabled_ || finished_) return;
  finished_ = true;
  std::lock_guard lock(drawMutex_);
  draw(done_);
  std::fprintf(stderr, "\n");
}

}  // namespace molten
