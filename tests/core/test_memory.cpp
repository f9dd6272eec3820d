// Memory sizes as --max-memory reads them and as the size checks print them.

#include <gtest/gtest.h>

#include "molten/core/error.h"
#include "molten/core/peak_memory.h"

using molten::formatBytes;
using molten::parseMemorySize;

TEST(Memory, ParsesSizesWithBinarySuffixes) {
  EXPECT_EQ(parseMemorySize("1000000", "--max-memory"), 1000000u);
  EXPECT_EQ(parseMemorySize("512M", "--max-memory"), 512ull << 20);
  EXPECT_EQ(parseMemorySize("8G", "--max-memory"), 8ull << 30);
  EXPECT_EQ(parseMemorySize("8gb", "--max-memory"), 8ull << 30);
  EXPECT_EQ(parseMemorySize("1.5GiB", "--max-memory"), 3ull << 29);
  EXPECT_EQ(parseMemorySize("2T", "--max-memory"), 2ull << 40);
  EXPECT_EQ(parseMemorySize("64K", "--max-memory"), 64ull << 10);
}

TEST(Memory, RefusesNonSizes) {
  for (const char* bad : {"", "abc", "-1G", "0", "12X", "G", "1e30T", "nan"}) {
    try {
      parseMemorySize(bad, "--max-memory");
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const molten::UsageError& e) {
      EXPECT_NE(std::string(e.what()).find("--max-memory must be a positive size"),
                std::string::npos);
    }
  }
}

TEST(Memory, FormatsAndMeasures) {
  EXPECT_EQ(formatBytes(512), "512 B");
  EXPECT_EQ(formatBytes(3 * 1024 * 1024), "3 MiB");
  EXPECT_EQ(formatBytes(1.5 * 1024 * 1024 * 1024), "1.5 GiB");
  EXPECT_GT(molten::availableMemoryBytes(), 1u << 20);  // Linux: /proc/meminfo
  EXPECT_GT(molten::peakMemoryMiB(), 0.1);
}
