// Real pbrt-v4 scenes (the shared killeroos), rendered unmodified and compared with pbrt-v4's
// own images of them (../shared/data/pbrt-v4-scenes/README.md gives their spp and pbrt-v4's
// own error); skipped where the shared data is absent, as in a user's fresh clone. Small scenes
// of single features with pbrt-v4's images of them are in data (bump maps, normal maps, alpha)
// and data/pbrt-v4 (layered materials, texture mappings); each has a README.md.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <optional>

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
const std::filesystem::path kMapScenes =
    std::filesystem::path(MOLTEN_SOURCE_DIR) / "tests" / "render" / "data";
const std::filesystem::path kFeatureScenes =
    std::filesystem::path(MOLTEN_SOURCE_DIR) / "tests" / "render" / "data" / "pbrt-v4";

std::array<double, 3> channelMeans(const Image& image, const std::array<int, 4>& crop) {
  std::array<double, 3> sum{};
  for (int y = crop[2]; y < crop[3]; ++y)
    for (int x = crop[0]; x < crop[1]; ++x)
      for (int c = 0; c < 3; ++c) sum[c] += image.at(x, y, c);
  const double n = double(crop[1] - crop[0]) * (crop[3] - crop[2]);
  return {sum[0] / n, sum[1] / n, sum[2] / n};
}

// Renders `scenePath` unmodified at 64 spp, seed 2 (as pbrt-v4's own 64-spp image) and checks
// the bounds against pbrt-v4's 1024-spp `referencePath`: no NaN or Inf, channel means
// within 2%, relMSE at most 1.5 times `pbrtRelMse64`, pbrt-v4's own at 64 spp (README).
// Returns the render and the reference, or nothing when the data is absent.
std::optional<std::pair<Image, Image>> renderAndCheck(const std::filesystem::path& scenePath,
                                                      const std::filesystem::path& referencePath,
                                                      double pbrtRelMse64) {
  if (!std::filesystem::exists(scenePath) || !std::filesystem::exists(referencePath))
    return std::nullopt;
  RenderOptions options;
  options.samplesPerPixel = 64;
  options.seed = 2;
  options.quiet = true;
  Scene s = Scene::load(scenePath);
  Image image = render(s, options);
  Image ref = readExr(referencePath);
  EXPECT_EQ(image.width, ref.width);
  EXPECT_EQ(image.height, ref.height);
  if (image.width != ref.width || image.height != ref.height) return std::nullopt;
  for (const ChannelStats& c : imageStats(image)) {
    EXPECT_EQ(c.nanCount, 0u) << c.name;
    EXPECT_EQ(c.infCount, 0u) << c.name;
  }
  const std::array<int, 4> whole{0, image.width, 0, image.height};
  const auto mean = channelMeans(image, whole), refMean = channelMeans(ref, whole);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(mean[c] / refMean[c], 1, 0.02) << c;
  EXPECT_LT(diffImages(image, ref).relMse, 1.5 * pbrtRelMse64);
  return std::make_pair(std::move(image), std::move(ref));
}

}  // namespace

TEST(PbrtV4Scenes, KillerooSimpleMatchesPbrtV4) {
  const auto images = renderAndCheck(kScenes / "killeroos" / "killeroo-simple-small.pbrt",
                                     kScenes / "refs" / "killeroo-simple-1024.exr", 0.00122);
  if (!images) GTEST_SKIP() << "no shared pbrt-v4 scenes at " << kScenes;
  const auto& [image, ref] = *images;
  // The light sphere dominates those means; the two coateddiffuse killeroos (roughness 0.15,
  // left, and 0.025, right) get 1%: pbrt-v4's own 64-spp image is within 0.05% of its 1024-spp
  // one on both, and a rough coat whose MIS weight differs from pbrt-v4's is 3% off on the left.
  for (const std::array<int, 4>& crop :
       {std::array<int, 4>{50, 210, 135, 255}, std::array<int, 4>{200, 320, 150, 300}}) {
    const auto m = channelMeans(image, crop), r = channelMeans(ref, crop);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(m[c] / r[c], 1, 0.01) << crop[0] << " " << c;
  }
}

TEST(PbrtV4Scenes, KillerooGoldMatchesPbrtV4) {
  const auto images = renderAndCheck(kScenes / "killeroos" / "killeroo-gold-small.pbrt",
                                     kScenes / "refs" / "killeroo-gold-1024.exr", 0.0404);
  if (!images) GTEST_SKIP() << "no shared pbrt-v4 scenes at " << kScenes;
  const auto& [image, ref] = *images;
  // The gold (its spectral eta and k reduced to RGB, spectrum.h) on the killeroo's back and
  // flank, where only the conductor is seen, without the floor's lines behind it.
  const std::array<int, 4> gold{215, 300, 75, 150};
  const auto m = channelMeans(image, gold), r = channelMeans(ref, gold);
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(m[c] / r[c], 1, 0.02) << c;
  }
}

// pbrt-v4's own relMSE at 64 spp against its 1024-spp image: README.md beside the scenes.
TEST(PbrtV4Scenes, AlphaCutOutsMatchPbrtV4) {
  const auto images = renderAndCheck(kMapScenes / "maps-alpha.pbrt",
                                     kMapScenes / "maps-alpha-1024.exr", 0.00171);
  ASSERT_TRUE(images);
  // The square of constant alpha 0.5 (with alpha 0.4 the means there are 7% higher, which the
  // whole image's relMSE does not show).
  const std::array<int, 4> half{2, 18, 70, 110};
  const auto m = channelMeans(images->first, half), r = channelMeans(images->second, half);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(m[c] / r[c], 1, 0.02) << c;
}

TEST(PbrtV4Scenes, NormalMapsMatchPbrtV4) {
  // Without the map the relMSE is 0.14, with its green channel flipped 0.12.
  EXPECT_TRUE(renderAndCheck(kMapScenes / "maps-normal.pbrt",
                             kMapScenes / "maps-normal-1024.exr", 0.00134));
}

TEST(PbrtV4Scenes, BumpMapsMatchPbrtV4) {
  // Without the displacement the relMSE is 0.14.
  EXPECT_TRUE(renderAndCheck(kMapScenes / "maps-bump.pbrt", kMapScenes / "maps-bump-1024.exr",
                             0.00136));
}

// Means of the four quadrants of a 128x128 image within `tolerance` of the reference's.
void expectQuadrantMeansNear(const Image& image, const Image& ref, double tolerance) {
  for (const std::array<int, 4>& crop :
       {std::array<int, 4>{0, 64, 0, 64}, std::array<int, 4>{64, 128, 0, 64},
        std::array<int, 4>{0, 64, 64, 128}, std::array<int, 4>{64, 128, 64, 128}}) {
    const auto m = channelMeans(image, crop), r = channelMeans(ref, crop);
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(m[c] / r[c], 1, tolerance) << crop[0] << " " << crop[2] << " " << c;
  }
}

TEST(PbrtV4Scenes, CoatedConductorMatchesPbrtV4) {
  // Two coatedconductor spheres (a smooth coat over a rough spectral conductor; a rough coat
  // over a smooth one with a scattering slab) on a planar-mapped checkerboard floor.
  const auto images = renderAndCheck(kFeatureScenes / "coatedconductor.pbrt",
                                     kFeatureScenes / "coatedconductor-1024.exr", 0.00628);
  ASSERT_TRUE(images) << "missing " << kFeatureScenes;
  expectQuadrantMeansNear(images->first, images->second, 0.03);
}

TEST(PbrtV4Scenes, TextureMappingsAndDirectionMixMatchPbrtV4) {
  // Spherical and cylindrical mappings of an image (back), a 3D checkerboard and a directionmix
  // (front), one per quadrant.
  const auto images = renderAndCheck(kFeatureScenes / "textures.pbrt",
                                     kFeatureScenes / "textures-1024.exr", 0.00242);
  ASSERT_TRUE(images) << "missing " << kFeatureScenes;
  expectQuadrantMeansNear(images->first, images->second, 0.02);
}

TEST(PbrtV4Scenes, LayeredWhiteFurnaceMatchesPbrtV4) {
  // The energy that rough layers lose, one material per quadrant (furnace.pbrt).
  const auto images = renderAndCheck(kFeatureScenes / "furnace.pbrt",
                                     kFeatureScenes / "furnace-1024.exr", 0.00631);
  ASSERT_TRUE(images) << "missing " << kFeatureScenes;
  expectQuadrantMeansNear(images->first, images->second, 0.02);
}
