// Real pbrt-v4 scenes (the shared killeroos), rendered unmodified and compared with pbrt-v4's
// own images of them (../shared/data/pbrt-v4-scenes/README.md gives their spp and pbrt-v4's
// own error). Skipped where the shared data is absent, as in a user's fresh clone.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "molten/image/image.h"
#include "molten/render/renderer.h"
#include "molten/render/scene.h"

using namespace molten::render;
using molten::ChannelStats;
using molten::diffImages;
using molten::Image;
using molten::imageStats;
using molten::readExr;

namespace {

const std::filesystem::path kScenes =
    std::filesystem::path(MOLTEN_SHARED_DATA_DIR) / "pbrt-v4-scenes";

std::array<double, 3> channelMeans(const Image& image, const std::array<int, 4>& crop) {
  std::array<double, 3> sum{};
  for (int y = crop[2]; y < crop[3]; ++y)
    for (int x = crop[0]; x < crop[1]; ++x)
      for (int c = 0; c < 3; ++c) sum[c] += image.at(x, y, c);
  const double n = double(crop[1] - crop[0]) * (crop[3] - crop[2]);
  return {sum[0] / n, sum[1] / n, sum[2] / n};
}

}  // namespace

TEST(PbrtV4Scenes, KillerooSimpleMatchesPbrtV4) {
  const std::filesystem::path scene = kScenes / "killeroos" / "killeroo-simple-small.pbrt";
  const std::filesystem::path reference = kScenes / "refs" / "killeroo-simple-1024.exr";
  if (!std::filesystem::exists(scene) || !std::filesystem::exists(reference))
    GTEST_SKIP() << "no shared pbrt-v4 scenes at " << kScenes;
  RenderOptions options;
  options.samplesPerPixel = 64;  // pbrt-v4's own 64-spp image has relMSE 0.00122 (README)
  options.quiet = true;
  Scene s = Scene::load(scene);
  const Image image = render(s, options);
  const Image ref = readExr(reference);
  ASSERT_EQ(image.width, ref.width);
  ASSERT_EQ(image.height, ref.height);
  for (const ChannelStats& c : imageStats(image)) {
    EXPECT_EQ(c.nanCount, 0u) << c.name;
    EXPECT_EQ(c.infCount, 0u) << c.name;
  }
  // The bounds: channel means within 2%, relMSE at most 1.5x pbrt-v4's own at 64 spp.
  const std::array<int, 4> whole{0, image.width, 0, image.height};
  const auto mean = channelMeans(image, whole), refMean = channelMeans(ref, whole);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(mean[c] / refMean[c], 1, 0.02) << c;
  EXPECT_LT(diffImages(image, ref).relMse, 1.5 * 0.00122);
  // The light sphere dominates those means; the two coateddiffuse killeroos (roughness 0.15,
  // left, and 0.025, right) get 1%: pbrt-v4's own 64-spp image is within 0.05% of its 1024-spp
  // one on both, and a rough coat whose MIS weight differs from pbrt-v4's is 3% off on the left.
  for (const std::array<int, 4>& crop :
       {std::array<int, 4>{50, 210, 135, 255}, std::array<int, 4>{200, 320, 150, 300}}) {
    const auto m = channelMeans(image, crop), r = channelMeans(ref, crop);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(m[c] / r[c], 1, 0.01) << crop[0] << " " << c;
  }
}
