#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "molten/core/error.h"
#include "molten/image/image.h"

using namespace molten;

namespace {
std::filesystem::path tempDir() {
  auto dir =
      std::filesystem::temp_directory_path() / ("molten_image_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  return dir;
}
}  // namespace

TEST(Image, ExrRoundTripKeepsPixelsWindowAndMetadata) {
  Image image(5, 3, {"R", "G", "B", "A", "Z"});
  image.fullWidth = 10;
  image.fullHeight = 8;
  image.x0 = 2;
  image.y0 = 4;
  for (std::size_t i = 0; i < image.pixels.size(); ++i) image.pixels[i] = float(i) * 0.25f - 3;
  image.metadata[kSamplesKey] = "7";
  const auto file = tempDir() / "roundtrip.exr";
  writeExr(image, file);
  const Image back = readExr(file);
  EXPECT_EQ(back.width, 5);
  EXPECT_EQ(back.height, 3);
  EXPECT_EQ(back.x0, 2);
  EXPECT_EQ(back.y0, 4);
  EXPECT_EQ(back.fullWidth, 10);
  EXPECT_EQ(back.channels, image.channels);
  EXPECT_EQ(back.pixels, image.pixels);
  EXPECT_EQ(back.metadata.at(kSamplesKey), "7");
  std::filesystem::remove_all(file.parent_path());
}

TEST(Image, DiffMetrics) {
  Image a(2, 1, {"R", "G", "B"}), b(2, 1, {"R", "G", "B"});
  b.pixels = {1, 1, 1, 1, 1, 1};
  a.pixels = {1, 1, 1, 1, 1, 4};  // one channel of one pixel off by 3
  const ImageDifference d = diffImages(a, b);
  EXPECT_DOUBLE_EQ(d.mse, 9.0 / 6);
  EXPECT_DOUBLE_EQ(d.mae, 3.0 / 6);
  EXPECT_DOUBLE_EQ(d.maxAbs, 3);
  const std::array<int, 4> crop{0, 1, 0, 1};
  EXPECT_DOUBLE_EQ(diffImages(a, b, &crop).mse, 0);
}

TEST(Image, MergeWeightsBySampleCount) {
  Image a(1, 1, {"R"}), b(1, 1, {"R"});
  a.pixels = {1};
  b.pixels = {4};
  a.metadata[kSamplesKey] = "1";
  b.metadata[kSamplesKey] = "3";
  const Image m = mergeImages({a, b});
  EXPECT_FLOAT_EQ(m.pixels[0], 3.25f);
  EXPECT_EQ(m.metadata.at(kSamplesKey), "4");
  b.metadata.erase(kSamplesKey);
  EXPECT_THROW(mergeImages({a, b}), molten::InputError);
}

TEST(Image, MergeAssemblesTilesAndRejectsGaps) {
  // Two 1x1 tiles of a 2x1 display window, the left one in two sample ranges.
  Image left(1, 1, {"R"}), leftMore(1, 1, {"R"}), right(1, 1, {"R"});
  for (Image* tile : {&left, &leftMore, &right}) tile->fullWidth = 2;
  right.x0 = 1;
  left.pixels = {1};
  leftMore.pixels = {3};
  right.pixels = {5};
  left.metadata[kSamplesKey] = leftMore.metadata[kSamplesKey] = "2";
  right.metadata[kSamplesKey] = "4";
  const Image m = mergeImages({left, right, leftMore});
  ASSERT_EQ(m.width, 2);
  EXPECT_EQ(m.x0, 0);
  EXPECT_FLOAT_EQ(m.at(0, 0, 0), 2.f);
  EXPECT_FLOAT_EQ(m.at(1, 0, 0), 5.f);
  EXPECT_EQ(m.metadata.at(kSamplesKey), "4");
  try {
    mergeImages({left, right});  // the left pixel lacks the second range
    FAIL() << "an uneven cover must be rejected";
  } catch (const molten::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("pixel (1, 0) has 4 samples but pixel (0, 0) has 2"),
              std::string::npos)
        << e.what();
  }
}

TEST(Image, PngPreviewIsWrittenAtomically) {
  Image image(4, 2, {"R", "G", "B", "A"});
  std::fill(image.pixels.begin(), image.pixels.end(), 0.5f);
  const auto dir = tempDir();
  writePng(image, dir / "preview.png", 1);
  EXPECT_GT(std::filesystem::file_size(dir / "preview.png"), 0u);
  std::size_t files = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir)) ++files;
  EXPECT_EQ(files, 1u) << "no temporary file left behind";
  std::filesystem::remove_all(dir);
}
