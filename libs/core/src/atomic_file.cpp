#include "molten/core/atomic_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <string>
#include <system_error>

#include "molten/core/error.h"

namespace molten {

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
}

AtomicFile::~AtomicFile() {
  if (!committed_) {
    std::error_code ignored;
    std::filesystem::remove(temp_, ignored);
  }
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
