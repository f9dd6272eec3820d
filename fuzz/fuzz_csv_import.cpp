// libFuzzer target: the CSV reader behind molten-csv2vdb. Any input may be rejected with an
// InputError or UsageError; nothing may crash, hang, leak or trip a sanitizer.
// The first byte chooses options, so that every layout and policy is reached (bit 5 both sizes
// the dense box and asks for decimal commas).

#include <sys/mman.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <string>

#include "molten/core/error.h"
#include "molten/grid/csv_import.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::uint8_t flags = data[0];
  const int fd = ::memfd_create("fuzz.csv", 0);
  if (fd < 0) return 0;
  if (::write(fd, data + 1, size - 1) != ssize_t(size - 1)) {
    ::close(fd);
    return 0;
  }
  molten::CsvImportOptions opt;
  opt.quiet = true;
  opt.layout = flags & 1 ? molten::CsvLayout::Dense : molten::CsvLayout::Auto;
  opt.allowNegative = flags & 2;
  opt.duplicates = static_cast<molten::DuplicatePolicy>((flags >> 2) & 3);
  if (flags & 16) opt.dims = std::array<std::int64_t, 3>{1 + (flags >> 5 & 1), 2, 3};
  opt.decimalComma = flags & 32;
  if (flags & 64) opt.voxelSize = molten::Vec3d(0.5, 0.5, 0.25);
  if (flags & 128) opt.tolerance = 0.5;
  try {
    molten::importCsv("/proc/self/fd/" + std::to_string(fd), opt);
  } catch (const molten::InputError&) {
  } catch (const molten::UsageError&) {
  }
  ::close(fd);
  return 0;
}
