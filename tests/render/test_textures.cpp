// pbrt-v4's scale, mix, directionmix, bilerp, checkerboard (2D and 3D) and constant textures,
// float and spectrum, as values or textures of textures, their uv, spherical, cylindrical and
// planar mappings, and a mix material whose amount is a texture: closed forms at chosen points.

#include <gtest/gtest.h>

#include <filesystem>

#include "materials.h"
#include "molten/core/error.h"
#include "molten/image/image.h"
#include "molten/render/scene.h"
#include "scene_data.h"
#include "scene_from_text.h"

using namespace molten::render;
using molten::Rgb;
using molten::Vec3f;

namespace {

Scene sceneOf(const std::string& worldText, const std::filesystem::path& dir = ".") {
  return Scene::fromString("Camera \"perspective\"\nWorldBegin\n" + worldText, "t.pbrt", dir);
}

std::string errorOf(const std::string& worldText) {
  return test::loadError("Camera \"perspective\"\nWorldBegin\n" + worldText);
}

// The reflectance of the diffuse material of the scene's first shape at `uv`.
Rgb reflectanceAt(const Scene& scene, Vec2f uv) {
  return std::get<DiffuseBxdf>(scene.data().shapes[0].material->bxdf({uv, {}, {}})).R;
}

// The reflectance of the diffuse material of shape `shape` at world point `p` with geometric
// normal `n`.
Rgb reflectanceAt(const Scene& scene, std::size_t shape, const Vec3f& p,
                  const Vec3f& n = {0, 0, 1}) {
  return std::get<DiffuseBxdf>(scene.data().shapes[shape].material->bxdf({{}, p, {}, n})).R;
}

void expectRgbNear(const Rgb& a, const Rgb& b) { test::expectRgbNear(a, b, 1e-6f); }

}  // namespace

TEST(Textures, ScaleMultipliesASpectrumTextureByAFloatTexture) {
  // killeroo-gold's form ("float scale", "texture tex"), then both as textures: a float bilerp
  // that is t = v (v01 = v11 = 1) scaling a checkerboard.
  const Scene scene = sceneOf(
      "Texture \"grid\" \"spectrum\" \"checkerboard\" \"rgb tex1\" [1 0.5 0.25] \"rgb tex2\" [0 0 0]\n"
      "Texture \"half\" \"spectrum\" \"scale\" \"float scale\" 0.5 \"texture tex\" \"grid\"\n"
      "Texture \"ramp\" \"float\" \"bilerp\"\n"
      "Texture \"shaded\" \"spectrum\" \"scale\" \"texture tex\" \"half\" \"texture scale\" \"ramp\"\n"
      "Material \"diffuse\" \"texture reflectance\" \"shaded\"\nShape \"sphere\"\n");
  expectRgbNear(reflectanceAt(scene, {0.25f, 0.5f}), Rgb(0.25f, 0.125f, 0.0625f));
  expectRgbNear(reflectanceAt(scene, {0.5f, 0.2f}), Rgb(0.1f, 0.05f, 0.025f));
  expectRgbNear(reflectanceAt(scene, {1.5f, 0.2f}), Rgb(0));  // tex2 of the checkerboard
  EXPECT_TRUE(scene.data().shapes[0].material->usesUv());
}

TEST(Textures, MixAndBilerpFollowPbrtV4sFormulas) {
  const Scene scene = sceneOf(
      "Texture \"amount\" \"float\" \"constant\" \"float value\" 0.25\n"
      "Texture \"m\" \"spectrum\" \"mix\" \"rgb tex1\" [1 0 0] \"rgb tex2\" [0 0 1] "
      "\"texture amount\" \"amount\"\n"
      "Material \"diffuse\" \"texture reflectance\" \"m\"\nShape \"sphere\"\n"
      "Texture \"b\" \"spectrum\" \"bilerp\" \"rgb v00\" [1 0 0] \"rgb v01\" [0 1 0] "
      "\"rgb v10\" [0 0 1] \"rgb v11\" [1 1 1] \"float uscale\" 2\n"
      "Material \"diffuse\" \"texture reflectance\" \"b\"\nShape \"sphere\"\n");
  expectRgbNear(reflectanceAt(scene, {0.7f, 0.1f}), Rgb(0.75f, 0, 0.25f));
  EXPECT_FALSE(scene.data().shapes[0].material->usesUv());  // all of it constant
  // s = 2u = 0.5, t = 0.25: (1−s)(1−t)·v00 + (1−s)t·v01 + s(1−t)·v10 + st·v11.
  const Rgb b = std::get<DiffuseBxdf>(
                    scene.data().shapes[1].material->bxdf({{0.25f, 0.25f}, {}, {}}))
                    .R;
  expectRgbNear(b, Rgb(0.375f + 0.125f, 0.125f + 0.125f, 0.375f + 0.125f));
}

TEST(Textures, AConstantScaleOverAnImageAppliesBeforeInvert) {
  // pbrt-v4 folds a constant scale into the image texture's own scale, which applies before
  // "invert": 1 − 2·0.2 = 0.6, not 2·(1 − 0.2).
  const auto dir = std::filesystem::temp_directory_path() / "molten_textures_invert";
  std::filesystem::create_directories(dir);
  molten::Image image(1, 1, {"R", "G", "B"});
  for (int c = 0; c < 3; ++c) image.at(0, 0, c) = 0.2f;
  molten::writeExr(image, dir / "grey.exr");
  const Scene scene = sceneOf(
      "Texture \"img\" \"spectrum\" \"imagemap\" \"string filename\" \"grey.exr\" \"bool invert\" "
      "true\n"
      "Texture \"twice\" \"spectrum\" \"scale\" \"texture tex\" \"img\" \"float scale\" 2\n"
      "Material \"diffuse\" \"texture reflectance\" \"twice\"\nShape \"sphere\"\n"
      "Texture \"f\" \"float\" \"imagemap\" \"string filename\" \"grey.exr\"\n"
      "Texture \"byf\" \"spectrum\" \"scale\" \"rgb tex\" [1 1 1] \"texture scale\" \"f\"\n"
      "Material \"diffuse\" \"texture reflectance\" \"byf\"\nShape \"sphere\"\n",
      dir);
  expectRgbNear(reflectanceAt(scene, {0.5f, 0.5f}), Rgb(0.6f));
  expectRgbNear(std::get<DiffuseBxdf>(scene.data().shapes[1].material->bxdf({{0.5f, 0.5f}, {}, {}})).R,
                Rgb(0.2f));
  std::filesystem::remove_all(dir);
}

TEST(Textures, MixMaterialAmountMayBeATexture) {
  const Scene scene = sceneOf(
      "MakeNamedMaterial \"red\" \"string type\" \"diffuse\" \"rgb reflectance\" [1 0 0]\n"
      "MakeNamedMaterial \"blue\" \"string type\" \"diffuse\" \"rgb reflectance\" [0 0 1]\n"
      "Texture \"halves\" \"float\" \"checkerboard\" \"float tex1\" 0 \"float tex2\" 1\n"
      "Material \"mix\" \"string materials\" [\"red\" \"blue\"] \"texture amount\" \"halves\"\n"
      "Shape \"sphere\"\n");
  EXPECT_TRUE(scene.data().shapes[0].material->usesUv());
  for (float y : {0.1f, 0.3f, 0.9f}) {
    EXPECT_EQ(reflectanceAt(scene, {0.5f, y}), Rgb(1, 0, 0));  // floor(s) + floor(t) even
    EXPECT_EQ(reflectanceAt(scene, {1.5f, y}), Rgb(0, 0, 1));
  }
}

TEST(Textures, KindsAndNamesAreChecked) {
  EXPECT_EQ(errorOf("Texture \"t\" \"color\" \"constant\"\n"),
            "t.pbrt:3:13: unsupported texture type; supported: spectrum, float (got 'color')");
  EXPECT_EQ(errorOf("Texture \"s\" \"spectrum\" \"constant\"\n"
                    "Texture \"t\" \"spectrum\" \"scale\" \"texture scale\" \"s\"\n"),
            "t.pbrt:4:32: undefined float texture (got 's')");
  EXPECT_EQ(errorOf("Texture \"t\" \"float\" \"dots\"\n"),
            "t.pbrt:3:1: unsupported texture class; supported: constant, scale, mix, "
            "directionmix, bilerp, checkerboard, imagemap (got 'dots')");
  EXPECT_EQ(errorOf("Texture \"t\" \"float\" \"bilerp\" \"string mapping\" \"polar\"\n"),
            "t.pbrt:3:30: unsupported texture mapping; supported: uv, spherical, cylindrical, "
            "planar (got 'polar')");
  EXPECT_EQ(errorOf("Texture \"t\" \"float\" \"checkerboard\" \"integer dimension\" 4\n"),
            "t.pbrt:3:36: checkerboard: dimension must be 2 or 3 (got '4')");
  EXPECT_EQ(errorOf("Texture \"t\" \"float\" \"directionmix\" \"vector3 dir\" [0 0 0]\n"),
            "t.pbrt:3:36: directionmix: dir must not be zero");
}

namespace {

// Texture space is the texture directive's: here Translate 1 2 3, then Rotate 90 about z, so the
// world point of texture point q is (1, 2, 3) + (-q.y, q.x, q.z).
Vec3f worldOf(const Vec3f& q) { return Vec3f(1, 2, 3) + Vec3f(-q.y, q.x, q.z); }

// A spectrum bilerp whose value is (s, t, 0) for s, t in [0, 1], under `mapping`.
std::string stTexture(const std::string& name, const std::string& mapping) {
  return "Texture \"" + name +
         "\" \"spectrum\" \"bilerp\" \"rgb v00\" [0 0 0] \"rgb v10\" [1 0 0] "
         "\"rgb v01\" [0 1 0] \"rgb v11\" [1 1 0] " +
         mapping + "\n";
}

}  // namespace

TEST(Textures, SphericalCylindricalAndPlanarMappingsFollowPbrtV4sClosedForms) {
  const Scene scene = sceneOf(
      "AttributeBegin\nTranslate 1 2 3\nRotate 90 0 0 1\n" +
      stTexture("sphere", "\"string mapping\" \"spherical\"") +
      stTexture("cylinder", "\"string mapping\" \"cylindrical\"") +
      stTexture("plane",
                "\"string mapping\" \"planar\" \"vector3 v1\" [0.5 0 0] \"vector3 v2\" [0 0 0.25] "
                "\"float udelta\" 0.1 \"float vdelta\" 0.2") +
      "AttributeEnd\n"
      "Material \"diffuse\" \"texture reflectance\" \"sphere\"\nShape \"sphere\"\n"
      "Material \"diffuse\" \"texture reflectance\" \"cylinder\"\nShape \"sphere\"\n"
      "Material \"diffuse\" \"texture reflectance\" \"plane\"\nShape \"sphere\"\n");
  EXPECT_TRUE(scene.data().shapes[0].material->usesUv());  // it varies over the surface
  // Spherical: (s, t) = (theta / pi, phi / 2 pi), theta from +z, phi from +x toward +y.
  expectRgbNear(reflectanceAt(scene, 0, worldOf({0, 2, 0})), Rgb(0.5f, 0.25f, 0));
  expectRgbNear(reflectanceAt(scene, 0, worldOf({-1, 0, 1})), Rgb(0.25f, 0.5f, 0));
  expectRgbNear(reflectanceAt(scene, 0, worldOf({0.5f, -0.5f, -std::sqrt(0.5f)})),
                Rgb(0.75f, 0.875f, 0));
  // Cylindrical: ((pi + atan2(y, x)) / 2 pi, z).
  expectRgbNear(reflectanceAt(scene, 1, worldOf({0, 1, 0.25f})), Rgb(0.75f, 0.25f, 0));
  expectRgbNear(reflectanceAt(scene, 1, worldOf({3, 0, 0.5f})), Rgb(0.5f, 0.5f, 0));
  expectRgbNear(reflectanceAt(scene, 1, worldOf({0, -2, 0.9f})), Rgb(0.25f, 0.9f, 0));
  // Planar: (udelta + q.v1, vdelta + q.v2).
  expectRgbNear(reflectanceAt(scene, 2, worldOf({1, 5, 2})), Rgb(0.6f, 0.7f, 0));
  expectRgbNear(reflectanceAt(scene, 2, worldOf({0.4f, 0, -0.4f})), Rgb(0.3f, 0.1f, 0));
}

TEST(Textures, ACheckerboardOfDimension3ChecksThePointInTextureSpace) {
  // Under Scale 0.5 the cells are half a unit: tex1 where floor(2x) + floor(2y) + floor(2z) is
  // even.
  const Scene scene = sceneOf(
      "AttributeBegin\nScale 0.5 0.5 0.5\n"
      "Texture \"cells\" \"spectrum\" \"checkerboard\" \"integer dimension\" 3 "
      "\"rgb tex1\" [1 0 0] \"rgb tex2\" [0 0 1]\nAttributeEnd\n"
      "Material \"diffuse\" \"texture reflectance\" \"cells\"\nShape \"sphere\"\n");
  const Rgb red(1, 0, 0), blue(0, 0, 1);
  EXPECT_EQ(reflectanceAt(scene, 0, {0.1f, 0.1f, 0.1f}), red);
  EXPECT_EQ(reflectanceAt(scene, 0, {0.6f, 0.1f, 0.1f}), blue);
  EXPECT_EQ(reflectanceAt(scene, 0, {0.6f, 0.6f, 0.1f}), red);
  EXPECT_EQ(reflectanceAt(scene, 0, {0.6f, 0.6f, 0.7f}), blue);
  EXPECT_EQ(reflectanceAt(scene, 0, {-0.1f, 0.1f, 0.1f}), blue);  // floor(-0.2) = -1
  EXPECT_EQ(reflectanceAt(scene, 0, {-0.1f, -0.1f, 1.1f}), red);
}

TEST(Textures, DirectionMixWeighsByTheNormalAgainstTheTransformedDirection) {
  // dir (2, 0, 0) under Rotate 90 about z is the world's +y: a = |n.y|, a tex1 + (1 - a) tex2.
  const Scene scene = sceneOf(
      "AttributeBegin\nRotate 90 0 0 1\n"
      "Texture \"dm\" \"spectrum\" \"directionmix\" \"rgb tex1\" [1 0 0] \"rgb tex2\" [0 0 1] "
      "\"vector3 dir\" [2 0 0]\nAttributeEnd\n"
      "Material \"diffuse\" \"texture reflectance\" \"dm\"\nShape \"sphere\"\n"
      "Texture \"up\" \"float\" \"directionmix\" \"float tex1\" 0.75 \"float tex2\" 0.25\n"
      "Texture \"grey\" \"spectrum\" \"scale\" \"texture scale\" \"up\"\n"
      "Material \"diffuse\" \"texture reflectance\" \"grey\"\nShape \"sphere\"\n");
  expectRgbNear(reflectanceAt(scene, 0, {}, {0, 1, 0}), Rgb(1, 0, 0));
  expectRgbNear(reflectanceAt(scene, 0, {}, {0, -1, 0}), Rgb(1, 0, 0));
  expectRgbNear(reflectanceAt(scene, 0, {}, {1, 0, 0}), Rgb(0, 0, 1));
  expectRgbNear(reflectanceAt(scene, 0, {}, {0.6f, 0.8f, 0}), Rgb(0.8f, 0, 0.2f));
  EXPECT_TRUE(scene.data().shapes[0].material->usesUv());
  // Float textures, and the default dir (0, 1, 0): 0.75 a + 0.25 (1 - a).
  expectRgbNear(reflectanceAt(scene, 1, {}, {0, 0.6f, 0.8f}), Rgb(0.75f * 0.6f + 0.25f * 0.4f));
}
