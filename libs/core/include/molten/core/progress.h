#pragma once
// Progress on stderr for long work: percentage, rate and ETA on one line, redrawn at most ten
// times a second. Silent when stderr is not a terminal or when quiet.

#include <atomic>
#include <chrono>
#include <cstdint>
#include <mutex>
#include <string>

namespace molten {

class Progress {
 public:
  // `unit` names what is counted ("MB", "rows", "faces"); `scale` divides counts for display.
  Progress(std::string label, std::uint64_t total, std::string unit = "", double scale = 1.0,
           bool quiet = false);
  ~Progress();  // finishes the line

  void add(std::uint64_t amount);  // thread-safe
  void set(std::uint64_t done);    // thread-safe
  void finish();

 private:
  void maybeDraw(std::uint64_t done);
  void draw(std::uint64_t done);

  std::string label_, unit_;
  std::uint64_t total_;
  double scale_;
  bool enabled_;
  bool finished_ = false;
  std::atomic<std::uint64_t> done_{0};
  std::chrono::steady_clock::time_point start_, lastDraw_;
  std::mutex drawMutex_;
};

}  // namespace molten
