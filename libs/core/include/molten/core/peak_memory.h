#pragma once
// Memory of this process and of the machine, for tools' reports and up-front size checks.

#include <cstdint>
#include <string>

namespace molten {

// Linux's VmHWM in MiB; 0 where it is unknown.
double peakMemoryMiB();

// MemAvailable from /proc/meminfo, in bytes; 0 where it is unknown.
std::uint64_t availableMemoryBytes();

// "512 B", "3.2 MiB", "1.5 GiB", "931 TiB".
std::string formatBytes(double bytes);

// A --max-memory value: a number with an optional suffix K, M, G, T (powers of 1024; "KiB", "GB"
// and lower case are read the same), e.g. "8G", "512M", "1.5GiB", "1000000" (bytes). Throws
// UsageError naming `option` otherwise.
std::uint64_t parseMemorySize(const std::string& text, const std::string& option);

// The limit a tool enforces: `text` parsed by parseMemorySize, or when empty the available memory
// (0, meaning no limit, where that is unknown).
std::uint64_t memoryLimit(const std::string& text, const std::string& option);

}  // namespace molten
