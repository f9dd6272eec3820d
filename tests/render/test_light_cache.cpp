// The light cache file (libs/render/src/light_cache.h): face powers written once are read back
// without estimating again, and a file made for other content, with another number of lights,
// truncated or of another kind is rejected with a message naming it.

#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <string>

#include "light_cache.h"

namespace {

using molten::FileLocation;
using molten::InputError;
using molten::render::ContentHash;
using molten::render::FacePowers;
using molten::render::LightCache;

std::filesystem::path tempFile(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("molten_light_cache_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::filesystem::remove(dir / name);
  return dir / name;
}

const FileLocation kWhere{"scene.pbrt", 7, 3};

FacePowers powers(std::vector<float> power, double relativeStandardError = 0.25) {
  FacePowers p;
  p.power = std::move(power);
  for (float v : p.power) p.total += v;
  p.relativeStandardError = relativeStandardError;
  return p;
}

// Writes one light with powers {1, 2, 3} under `key`.
void writeCache(const std::filesystem::path& file, std::uint64_t key) {
  LightCache cache(file, false);
  EXPECT_EQ(cache.facePowers(0, key, 3, kWhere, [] { return powers({1, 2, 3}); }).power,
            (std::vector<float>{1, 2, 3}));
  cache.finish(1);
}

std::string staleMessage(const std::filesystem::path& file, std::uint64_t key,
                         std::size_t lights) {
  try {
    LightCache cache(file, false);
    cache.facePowers(0, key, 3, kWhere, [] { return powers({0, 0, 0}); });
    cache.finish(lights);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(LightCache, ValuesWrittenOnceAreReadWithoutEstimating) {
  const auto file = tempFile("round.cache");
  writeCache(file, 42);
  LightCache cache(file, false);
  ASSERT_TRUE(cache.wasRead());
  const FacePowers read = cache.facePowers(0, 42, 3, kWhere, [] {
    ADD_FAILURE() << "estimated although the cache holds the powers";
    return powers({0, 0, 0});
  });
  EXPECT_EQ(read.power, (std::vector<float>{1, 2, 3}));
  EXPECT_EQ(read.total, 6.0);
  EXPECT_EQ(read.relativeStandardError, 0.25);
  cache.finish(1);
}

TEST(LightCache, RewriteEstimatesAgain) {
  const auto file = tempFile("rewrite.cache");
  writeCache(file, 42);
  LightCache cache(file, true);
  EXPECT_FALSE(cache.wasRead());
  EXPECT_EQ(cache.facePowers(0, 43, 3, kWhere, [] { return powers({4, 5, 6}); }).power,
            (std::vector<float>{4, 5, 6}));
  cache.finish(1);
  EXPECT_EQ(staleMessage(file, 43, 1), "");
}

TEST(LightCache, StaleFilesAreRejectedByName) {
  const auto file = tempFile("stale.cache");
  writeCache(file, 42);
  const std::string otherKey = staleMessage(file, 41, 1);
  EXPECT_NE(otherKey.find(file.string() + ": stale light cache, not used"), std::string::npos)
      << otherKey;
  EXPECT_NE(otherKey.find("VolumeLight at scene.pbrt:7:3"), std::string::npos) << otherKey;
  const std::string moreLights = staleMessage(file, 42, 2);
  EXPECT_NE(moreLights.find("it holds 1 VolumeLights, the scene has 2"), std::string::npos)
      << moreLights;
}

TEST(LightCache, ForeignAndTruncatedFilesAreRejected) {
  const auto foreign = tempFile("foreign.cache");
  std::ofstream(foreign) << "P3 2 2 255\n";
  EXPECT_NE(staleMessage(foreign, 1, 1).find("not a molten light cache"), std::string::npos);
  const auto file = tempFile("truncated.cache");
  writeCache(file, 42);
  std::filesystem::resize_file(file, std::filesystem::file_size(file) - 4);
  EXPECT_NE(staleMessage(file, 42, 1).find("truncated light cache"), std::string::npos);
}

TEST(LightCache, ContentHashSeesEveryByte) {
  const auto a = tempFile("a.bin"), b = tempFile("b.bin");
  std::ofstream(a) << "emission 1.0";
  std::ofstream(b) << "emission 1.5";
  EXPECT_NE(ContentHash().file(a).digest(), ContentHash().file(b).digest());
  const std::string text = "emission 1.0";
  EXPECT_EQ(ContentHash().file(a).digest(), ContentHash().bytes(text.data(), text.size()).digest());
  EXPECT_NE(ContentHash().value(1.0f).digest(), ContentHash().value(1.0000001f).digest());
  EXPECT_THROW(ContentHash().file(tempFile("missing.bin")), InputError);
}

}  // namespace
