#pragma once
// Atomic output: write to a temporary file beside the target, then rename it into place, so a
// failed or interrupted run never leaves a truncated file where a good one should be.

#include <filesystem>

namespace molten {

class AtomicFile {
 public:
  // Reserves a temporary file in the target's directory; throws InputError when it cannot.
  explicit AtomicFile(std::filesystem::path target);
  ~AtomicFile();  // removes the temporary file unless commit() succeeded
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  // Where the writer should write. Keeps the target's extension, for writers that look at it.
  const std::filesystem::path& tempPath() const { return temp_; }
  const std::filesystem::path& target() const { return target_; }

  // Flushes the temporary file to disk and renames it over the target.
  void commit();

 private:
  std::filesystem::path target_;
  std::filesystem::path temp_;
  bool committed_ = false;
  int slot_ = -1;  // entry in the table removeAtomicTemporaries() reads
};

// Removes the temporary files of all live AtomicFiles. Async-signal-safe: for a handler that ends
// the process at once (interrupt.h), which runs no destructors.
void removeAtomicTemporaries() noexcept;

}  // namespace molten
