#include "molten/core/atomic_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <string>
#include <system_error>

#include "molten/core/error.h"

namespace molten {
namespace {

// The temporaries of live AtomicFiles in fixed slots (no allocation or lock, so a signal handler
// can read them); a slot's path is complete while its state is kReady.
enum SlotState : int { kFree, kFilling, kReady };
struct TempSlot {
  std::atomic<int> state{kFree};
  char path[4096];
};
TempSlot tempSlots[32];

int registerTemporary(const std::string& path) {
  if (path.size() >= sizeof(TempSlot::path)) return -1;
  for (int i = 0; i < int(std::size(tempSlots)); ++i) {
    int expected = kFree;
    if (tempSlots[i].state.compare_exchange_strong(expected, kFilling)) {
      std::memcpy(tempSlots[i].path, path.c_str(), path.size() + 1);
      tempSlots[i].state.store(kReady);
      return i;
    }
  }
  return -1;  // more files open at once than slots: that one is not removed on abort
}

void unregisterTemporary(int slot) {
  if (slot >= 0) tempSlots[slot].state.store(kFree);
}

}  // namespace

void removeAtomicTemporaries() noexcept {
  for (TempSlot& slot : tempSlots)
    if (slot.state.load() == kReady) ::unlink(slot.path);
}

AtomicFile::AtomicFile(std::filesystem::path target) : target_(std::move(target)) {
  const std::filesystem::path dir = target_.has_parent_path() ? target_.parent_path() : ".";
  const std::string ext = target_.extension().string();
  std::string pattern = (dir / ("." + target_.stem().string() + ".tmp-XXXXXX")).string() + ext;
  const int fd = ::mkstemps(pattern.data(), static_cast<int>(ext.size()));
  if (fd < 0) {
    throw InputError(target_.string() + ": cannot create an output file here: " +
                     std::strerror(errno));
  }
  // mkstemps makes the file private (0600); give it the permissions an ordinary file would get.
  const mode_t mask = ::umask(0);
  ::umask(mask);
  ::fchmod(fd, 0666 & ~mask);
  ::close(fd);
  temp_ = pattern;
  slot_ = registerTemporary(pattern);
}

AtomicFile::~AtomicFile() {
  if (!committed_) {
    std::error_code ignored;
    std::filesystem::remove(temp_, ignored);
  }
  unregisterTemporary(slot_);
}

void AtomicFile::commit() {
  const int fd = ::open(temp_.c_str(), O_RDONLY);
  if (fd >= 0) {
    ::fsync(fd);
    ::close(fd);
  }
  std::error_code ec;
  std::filesystem::rename(temp_, target_, ec);
  if (ec) throw InputError(target_.string() + ": cannot write the output file: " + ec.message());
  committed_ = true;
}

}  // namespace molten
