#include "molten/core/peak_memory.h"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>

#include "molten/core/error.h"

namespace molten {
namespace {

// The value of `key` (e.g. "VmHWM:") in a /proc file of "key value kB" lines, in KiB; -1 if absent.
double procKib(const char* file, const std::string& key) {
  std::ifstream in(file);
  std::string word;
  while (in >> word) {
    if (word == key) {
      double kib = 0;
      in >> kib;
      return kib;
    }
    in.ignore(1 << 12, '\n');
  }
  return -1;
}

}  // namespace

double peakMemoryMiB() {
  const double kib = procKib("/proc/self/status", "VmHWM:");
  return kib < 0 ? 0 : kib / 1024.0;
}

std::uint64_t availableMemoryBytes() {
  const double kib = procKib("/proc/meminfo", "MemAvailable:");
  return kib < 0 ? 0 : std::uint64_t(kib * 1024.0);
}

std::string formatBytes(double bytes) {
  const char* units[] = {"B", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"};
  int u = 0;
  while (bytes >= 1024 && u + 1 < int(std::size(units))) bytes /= 1024, ++u;
  char buf[48];
  std::snprintf(buf, sizeof buf, u == 0 ? "%.0f %s" : "%.3g %s", bytes, units[u]);
  return buf;
}

std::uint64_t parseMemorySize(const std::string& text, const std::string& option) {
  std::size_t end = 0;
  double value = -1;
  try {
    value = std::stod(text, &end);
  } catch (const std::exception&) {
    end = 0;
  }
  std::string suffix = text.substr(end);
  for (char& c : suffix) c = char(std::toupper(static_cast<unsigned char>(c)));
  if (suffix.size() > 1 && suffix.back() == 'B') suffix.pop_back();
  if (suffix.size() > 1 && suffix.back() == 'I') suffix.pop_back();
  const std::string units = "KMGT";
  double scale = 1;
  if (suffix.size() == 1 && units.find(suffix[0]) != std::string::npos)
    scale = std::exp2(10.0 * double(units.find(suffix[0]) + 1));
  else if (!suffix.empty() && suffix != "B")
    end = 0;
  if (end == 0 || !(value > 0) || !std::isfinite(value * scale) || value * scale >= 1.8e19)
    throw UsageError(option +
                     " must be a positive size such as 512M, 8G or 1000000 (bytes) (got '" + text +
                     "')");
  return std::uint64_t(value * scale);
}

std::uint64_t memoryLimit(const std::string& text, const std::string& option) {
  return text.empty() ? availableMemoryBytes() : parseMemorySize(text, option);
}

}  // namespace molten
