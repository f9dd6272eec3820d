// pbrt-v4's bump maps ("float displacement"), normal maps ("string normalmap") and alpha
// ("float alpha", on camera and shadow rays): closed forms, and renders with and without them.

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "camera.h"
#include "materials.h"
#include "molten/image/image.h"
#include "molten/render/renderer.h"
#include "molten/render/scene.h"
#include "scene_data.h"
#include "scene_from_text.h"
#include "surface_maps.h"

using namespace molten::render;
using molten::Image;
using molten::Vec3f;
using molten::Rgb;

namespace {

constexpr float kTwoPi = 2 * kPi;

// h(u, v) = amplitude · sin(2π u / wavelength): its slope is known in closed form.
class SineDisplacement final : public FloatTexture {
 public:
  SineDisplacement(float amplitude, float wavelength)
      : amplitude_(amplitude), wavelength_(wavelength) {}
  float evaluate(const MaterialContext& ctx) const override {
    return amplitude_ * std::sin(kTwoPi * ctx.uv.x / wavelength_);
  }
  float slope(float u) const {
    return amplitude_ * kTwoPi / wavelength_ * std::cos(kTwoPi * u / wavelength_);
  }
  float maxSecondDerivative() const { return amplitude_ * sqr(kTwoPi / wavelength_); }

 private:
  float amplitude_, wavelength_;
};

// A square of side `size` in z = 0 with uv = (x, y) / size, seen from +z, with `material` and
// the shape parameters `extra`.
std::string planeText(float size, const std::string& material, const std::string& extra = "") {
  const std::string s = std::to_string(size);
  return material + "\nShape \"trianglemesh\" " + extra + " \"point3 P\" [0 0 0 " + s + " 0 0 " +
         s + " " + s + " 0 0 " + s +
         " 0] \"integer indices\" [0 1 2 0 2 3] \"point2 uv\" [0 0 1 "
         "0 1 1 0 1]\n";
}

std::unique_ptr<SceneData> worldScene(const std::string& world,
                                      const std::filesystem::path& dir = ".") {
  return loadScene("Camera \"perspective\"\nWorldBegin\n" + world, "t.pbrt", dir);
}

// The hit of a ray down the -z axis at (x, y) on the scene's first shape.
SurfaceInteraction hitFromAbove(const SceneData& scene, float x, float y, RayHit* hit) {
  const Vec3f o(x, y, 5), d(0, 0, -1);
  EXPECT_TRUE(scene.accel->intersect(o, d, 100, hit));
  return scene.shapes[hit->shape].interaction(hit->prim, hit->u, hit->v, o, d, hit->t);
}

void expectVecNear(const Vec3f& a, const Vec3f& b, float tolerance) {
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(a[i], b[i], tolerance) << "component " << i;
}

std::filesystem::path tempDir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / name;
  std::filesystem::create_directories(dir);
  return dir;
}

// A 2x2 linear EXR of one colour.
void writeFlatImage(const std::filesystem::path& file, Rgb c) {
  Image image(2, 2, {"R", "G", "B"});
  for (int y = 0; y < 2; ++y)
    for (int x = 0; x < 2; ++x) {
      image.at(x, y, 0) = c.r;
      image.at(x, y, 1) = c.g;
      image.at(x, y, 2) = c.b;
    }
  molten::writeExr(image, file);
}

// Reading the world text `world` is an error that names `where` and says `what`.
void expectError(const std::string& world, const std::string& where, const std::string& what) {
  const std::string error = test::loadError("Camera \"perspective\"\nWorldBegin\n" + world);
  EXPECT_NE(error.find(where), std::string::npos) << error;
  EXPECT_NE(error.find(what), std::string::npos) << error;
}

}  // namespace

TEST(BumpMap, PlanarSineGivesTheClosedFormNormalWithinTheForwardDifferenceError) {
  // A plane of side 2 with uv = (x, y) / 2: dp/du = (2, 0, 0). The displaced surface
  // z = h(x / 2) has the normal (−h'(u) / 2, 0, 1) normalized.
  const auto scene = worldScene(planeText(2, "Material \"diffuse\""));
  const SineDisplacement h(0.01f, 0.25f);
  // A footprint of 1e-3 along x (a 1000-pixel image of the plane at 1/8 scale would give about
  // this): du = 1e-3 / 2 / 2.
  const std::array<Vec3f, 2> footprint{Vec3f(1e-3f, 0, 0), Vec3f(0, 1e-3f, 0)};
  for (float x : {0.25f, 0.5f, 1.2f, 1.75f}) {  // where |h'| is largest
    RayHit hit;
    const SurfaceInteraction si = hitFromAbove(*scene, x, 0.5f, &hit);
    const SurfacePartials d = scene->shapes[0].partials(hit.prim, si);
    const Vec2f steps = bumpSteps(d, footprint);
    EXPECT_NEAR(steps.x, 2.5e-4f, 1e-9f);
    const Vec3f ns = bumpedNormal(h, si, d, steps);
    const Vec3f exact = normalize(Vec3f(-h.slope(si.uv.x) / 2, 0, 1));
    // The forward difference errs in the slope by at most max|h''| du / 2 (Taylor), which
    // turns the normal by at most that / 2 (the slope over |dp/du|).
    const float slopeError = h.maxSecondDerivative() * steps.x / 2 / 2;
    expectVecNear(ns, exact, slopeError + 1e-4f);  // and float round-off
    EXPECT_GT(std::fabs(ns.x), 0.05f) << "the bump tilts the normal";
  }
  // The step's effect, measured at a crest (u = 1/16, x = 1/8), where the exact normal is flat
  // and the forward difference's slope is h'' du / 2: the normal leans by that over |dp/du|.
  RayHit hit;
  const SurfaceInteraction crest = hitFromAbove(*scene, 0.125f, 0.5f, &hit);
  const SurfacePartials d = scene->shapes[0].partials(hit.prim, crest);
  const Vec2f steps = bumpSteps(d, footprint);
  const float lean = bumpedNormal(h, crest, d, steps).x;
  EXPECT_NEAR(lean, h.maxSecondDerivative() * steps.x / 2 / 2, 0.1f * std::fabs(lean));
}

TEST(BumpMap, ALinearDisplacementTextureTiltsTheNormalExactly) {
  // A float bilerp with v10 = v11 = 0.1: h = 0.1 u on a plane of side 4, so the slope along x
  // is 0.1 / 4 and the forward difference is exact. On the reversed plane (normal −z) the
  // displacement goes along −z: the normal is (+slope, 0, −1).
  for (bool reversed : {false, true}) {
    const auto scene = worldScene(
        "Texture \"h\" \"float\" \"bilerp\" \"float v00\" 0 \"float v01\" 0 \"float v10\" 0.1 "
        "\"float v11\" 0.1\n" +
        std::string(reversed ? "ReverseOrientation\n" : "") +
        planeText(4, "Material \"diffuse\" \"texture displacement\" \"h\""));
    RayHit hit;
    SurfaceInteraction si = hitFromAbove(*scene, 1.3f, 2.1f, &hit);
    const Material& m = *scene->shapes[0].material;
    ASSERT_TRUE(m.mapsNormals());
    EXPECT_TRUE(m.usesUv());
    const Vec3f ns = mappedShadingNormal(m, si, scene->shapes[0].partials(hit.prim, si), {});
    const float sign = reversed ? -1.f : 1.f;
    expectVecNear(ns, normalize(Vec3f(-0.1f / 4 * sign, 0, 1)) * sign, 1e-5f);
  }
}

TEST(BumpMap, AConstantDisplacementKeepsASpheresNormal) {
  // p' = p + c n on a sphere is a larger sphere: dp'/du = dp/du (1 + c / r), same normal.
  const auto scene = worldScene(
      "Material \"diffuse\" \"float displacement\" 0.3\n"
      "Shape \"sphere\" \"float radius\" 2\n");
  RayHit hit;
  const Vec3f o(0.4f, 0.7f, 5), d(0, 0, -1);
  ASSERT_TRUE(scene->accel->intersect(o, d, 100, &hit));
  const SurfaceInteraction si = scene->shapes[0].interaction(0, hit.u, hit.v, o, d, hit.t);
  const SurfacePartials partials = scene->shapes[0].partials(0, si);
  // The partial derivatives span the tangent plane, and dn/du = dp/du / r.
  EXPECT_NEAR(dot(partials.dpdu, si.n), 0, 1e-5f);
  EXPECT_NEAR(dot(partials.dpdv, si.n), 0, 1e-5f);
  EXPECT_GT(dot(cross(partials.dpdu, partials.dpdv), si.n), 0);
  const Vec3f ns =
      mappedShadingNormal(*scene->shapes[0].material, si, partials, {Vec3f(1e-3f, 0, 0), {}});
  expectVecNear(ns, si.ns, 1e-5f);
}

TEST(BumpMap, StepsFollowTheFootprintOrFallBackToPbrtV4sFixedStep) {
  const auto scene = worldScene(planeText(2, "Material \"diffuse\""));
  RayHit hit;
  const SurfaceInteraction si = hitFromAbove(*scene, 0.5f, 0.5f, &hit);
  const SurfacePartials d = scene->shapes[0].partials(hit.prim, si);
  // dp/dx = (0.01, 0.01, 0): du/dx = dv/dx = 0.005; dp/dy = (0, 0.03, 0): dv/dy = 0.015.
  const Vec2f steps = bumpSteps(d, {Vec3f(0.01f, 0.01f, 0), Vec3f(0, 0.03f, 0)});
  EXPECT_NEAR(steps.x, 0.0025f, 1e-8f);
  EXPECT_NEAR(steps.y, 0.01f, 1e-8f);
  const Vec2f fixed = bumpSteps(d, {});
  EXPECT_EQ(fixed.x, 0.0005f);
  EXPECT_EQ(fixed.y, 0.0005f);
}

TEST(PixelFootprint, MatchesTheSmallestPixelAngleOfThePinholeCamera) {
  // fov 90 on a square film of N pixels: the screen spans [−1, 1] over N pixels. The smallest
  // change of direction between neighbours is at the film's corners, where the ray (1, 1, 1)
  // turns by |d normalize(v) / dx| = sqrt(1 − 1/3) / sqrt(3) · 2 / N. A plane facing the camera
  // at distance D along its axis then sees that times D, times 1/8 at 64 spp.
  const int n = 1001;
  CameraSettings settings;  // at the origin looking along +z, fov 90
  const PerspectiveCamera camera(settings, n, n);
  const PixelFootprint footprint(camera, 64);
  const float D = 10;
  const auto dp = footprint.dpdxy({0, 0, D}, {0, 0, -1});
  const float expected = D * std::sqrt(2.f / 3) / std::sqrt(3.f) * 2 / float(n) / 8;
  EXPECT_NEAR(length(dp[0]), expected, 0.01f * expected);
  EXPECT_NEAR(length(dp[1]), expected, 0.01f * expected);
  EXPECT_NEAR(dp[0].z, 0, 1e-5f);  // in the tangent plane
  EXPECT_NEAR(dp[1].z, 0, 1e-5f);
}

TEST(NormalMap, TheFlatColourChangesNothing) {
  // (0.5, 0.5, 1) is the unmapped normal 2c − 1 = (0, 0, 1) of tangent space, on a plane and on
  // a sphere.
  const auto dir = tempDir("molten_normal_map_flat");
  writeFlatImage(dir / "flat.exr", Rgb(0.5f, 0.5f, 1));
  const auto scene =
      worldScene(planeText(2, "Material \"diffuse\" \"string normalmap\" \"flat.exr\"") +
                     "Shape \"sphere\" \"float radius\" 0.5\n",
                 dir);
  RayHit hit;
  SurfaceInteraction si = hitFromAbove(*scene, 1.2f, 0.3f, &hit);
  const Shape& plane = scene->shapes[0];
  ASSERT_TRUE(plane.material->normalMap);
  expectVecNear(mappedShadingNormal(*plane.material, si, plane.partials(hit.prim, si), {}), si.ns,
                1e-6f);
  const Shape& sphere = scene->shapes[1];
  const Vec3f o(0.1f, -0.2f, 5), d(0, 0, -1);
  RayHit sphereHit;
  ASSERT_TRUE(scene->accel->intersect(o, d, 100, &sphereHit));
  ASSERT_EQ(sphereHit.shape, 1u);
  si = sphere.interaction(0, 0, 0, o, d, sphereHit.t);
  expectVecNear(mappedShadingNormal(*sphere.material, si, sphere.partials(0, si), {}), si.ns,
                1e-6f);
}

TEST(NormalMap, ATiltedColourTurnsTheNormalTowardDpDu) {
  // 2c − 1 = (sin a, 0, cos a) in the frame (dp/du, n × dp/du, n): on the plane, dp/du = +x.
  const float a = 0.4f;
  const auto dir = tempDir("molten_normal_map_tilted");
  writeFlatImage(dir / "tilted.exr",
                 Rgb(0.5f + 0.5f * std::sin(a), 0.5f, 0.5f + 0.5f * std::cos(a)));
  const auto scene =
      worldScene(planeText(2, "Material \"diffuse\" \"string normalmap\" \"tilted.exr\""), dir);
  RayHit hit;
  const SurfaceInteraction si = hitFromAbove(*scene, 0.7f, 1.1f, &hit);
  const Shape& plane = scene->shapes[0];
  expectVecNear(mappedShadingNormal(*plane.material, si, plane.partials(hit.prim, si), {}),
                Vec3f(std::sin(a), 0, std::cos(a)), 1e-6f);
  // Mix takes neither map (pbrt-v4 neither: the material it chooses brings its own).
  expectError("MakeNamedMaterial \"a\" \"string type\" \"diffuse\"\nMaterial \"mix\" "
              "\"string materials\" [\"a\" \"a\"] \"float displacement\" 0.1\n",
              "t.pbrt:4:45:", "unsupported parameter \"float displacement\" for Material \"mix\"");
}

TEST(NormalMap, AMissingFileIsAnErrorAtTheParameter) {
  expectError("Material \"diffuse\" \"string normalmap\" \"no-such-map.png\"\n", "t.pbrt:3:20:",
              "no-such-map.png");
}

TEST(Alpha, TexturedAlphaCutsOutCameraAndShadowRays) {
  // A float checkerboard (1 where floor(2u) + floor(2v) is even, else 0) on the plane of side 2:
  // the squares [0, 1)² and [1, 2)² are there, the other two are holes.
  const auto scene = worldScene(
      "Texture \"cut\" \"float\" \"checkerboard\" \"float uscale\" 2 \"float vscale\" 2 "
      "\"float tex1\" 1 \"float tex2\" 0\n" +
      planeText(2, "Material \"diffuse\"", "\"texture alpha\" \"cut\""));
  ASSERT_TRUE(scene->shapes[0].alpha);
  RayHit hit;
  const Vec3f down(0, 0, -1);
  EXPECT_TRUE(scene->accel->intersect({0.5f, 0.5f, 5}, down, 100, &hit));
  EXPECT_TRUE(scene->accel->intersect({1.5f, 1.5f, 5}, down, 100, &hit));
  EXPECT_FALSE(scene->accel->intersect({1.5f, 0.5f, 5}, down, 100, &hit));
  EXPECT_FALSE(scene->accel->intersect({0.5f, 1.5f, 5}, down, 100, &hit));
  EXPECT_TRUE(scene->accel->occluded({0.5f, 0.5f, 5}, down, 10));
  EXPECT_FALSE(scene->accel->occluded({1.5f, 0.5f, 5}, down, 10));
}

TEST(Alpha, AConstantHalfKeepsEachSurfaceWithProbabilityOneHalf) {
  // Every surface a ray meets keeps it with probability 1/2, by a hash of the ray: a square
  // stops half the rays, a sphere 3/4 (its near or its far side). Over N rays the fraction is
  // right within 4 standard deviations, sqrt(p (1 - p) / N).
  const auto scene = worldScene(
      "Shape \"sphere\" \"float radius\" 0.5 \"float alpha\" 0.5\n"
      "Translate 3 0 0\nShape \"trianglemesh\" \"float alpha\" 0.5 \"point3 P\" [-1 -1 0 1 -1 0 "
      "1 1 0 -1 1 0] \"integer indices\" [0 1 2 0 2 3]\n");
  const int n = 4000;
  for (const auto& [x, p] : {std::pair{0.f, 0.75}, std::pair{3.f, 0.5}}) {
    int hits = 0, occluded = 0;
    for (int i = 0; i < n; ++i) {
      const Vec3f o(x + 0.2f * std::sin(float(i)), 0.2f * std::cos(float(i) * 1.3f), 5);
      RayHit hit;
      hits += scene->accel->intersect(o, {0, 0, -1}, 100, &hit);
      occluded += scene->accel->occluded(o, {0, 0, -1}, 10);
    }
    const double tolerance = 4 * std::sqrt(p * (1 - p) / n);
    EXPECT_NEAR(double(hits) / n, p, tolerance) << "x = " << x;
    EXPECT_NEAR(double(occluded) / n, p, tolerance) << "x = " << x;
  }
}

namespace {

// A floor lit by a point light from above with a square blocker (its shape line given) between
// them, seen from the side so that the blocker itself is out of view; direct light only.
std::string shadowScene(const std::string& blocker) {
  return "LookAt 0 4 -6  0 0 1  0 1 0\nCamera \"perspective\" \"float fov\" 30\n"
         "Film \"rgb\" \"integer xresolution\" 24 \"integer yresolution\" 24\n"
         "Sampler \"independent\" \"integer pixelsamples\" 16\n"
         "Integrator \"path\" \"integer maxdepth\" 1\nWorldBegin\n"
         "LightSource \"point\" \"point3 from\" [0 6 1] \"rgb I\" [20 20 20]\n"
         "Material \"diffuse\"\nShape \"trianglemesh\" \"point3 P\" [-20 0 -20 20 0 -20 20 0 20 "
         "-20 0 20] \"integer indices\" [0 2 1 0 3 2]\n" +
         blocker;
}

// A 2x2 square at height 3 above the floor's centre (x, z in [-1, 1], z + 1).
const std::string kBlocker =
    "Shape \"trianglemesh\" ALPHA \"point3 P\" [-1 3 0 1 3 0 1 3 2 -1 3 2] \"integer indices\" "
    "[0 2 1 0 3 2]\n";

std::string blockerWith(const std::string& alpha) {
  std::string b = kBlocker;
  return b.replace(b.find("ALPHA"), 5, alpha);
}

Image renderText(const std::string& text) {
  RenderOptions options;
  options.quiet = true;
  options.seed = 7;
  Scene scene = Scene::fromString(text, "t.pbrt", ".");
  return render(scene, options);
}

}  // namespace

TEST(Alpha, AZeroAlphaShapeIsInvisibleToCameraAndShadowRays) {
  const Image without = renderText(shadowScene(""));
  const Image invisible = renderText(shadowScene(blockerWith("\"float alpha\" 0")));
  const Image opaque = renderText(shadowScene(blockerWith("")));
  ASSERT_EQ(without.pixels.size(), invisible.pixels.size());
  EXPECT_EQ(without.pixels, invisible.pixels);
  EXPECT_NE(without.pixels, opaque.pixels) << "the blocker's shadow is in view";
}

TEST(Alpha, AConstantHalfHalvesTheShadow) {
  // The point light's single shadow ray per sample passes the blocker with probability 1/2, so
  // in the opaque blocker's umbra the image is half the unblocked one. Per pixel the fraction
  // passed over 16 samples has a standard deviation of 1/8; over the umbra's n pixels, 1/(8√n).
  const Image without = renderText(shadowScene(""));
  const Image half = renderText(shadowScene(blockerWith("\"float alpha\" 0.5")));
  const Image opaque = renderText(shadowScene(blockerWith("")));
  // The umbra: where the opaque blocker leaves nothing.
  int umbra = 0;
  double sum = 0;
  for (int y = 0; y < opaque.height; ++y)
    for (int x = 0; x < opaque.width; ++x)
      if (opaque.at(x, y, 0) == 0 && without.at(x, y, 0) > 0) {
        sum += half.at(x, y, 0) / without.at(x, y, 0);
        ++umbra;
      }
  ASSERT_GT(umbra, 20);
  EXPECT_NEAR(sum / umbra, 0.5, 4 / (8 * std::sqrt(double(umbra))));
}

TEST(Alpha, AZeroAlphaAreaLightIsUnseenButLightsTheScene) {
  // pbrt-v4's invisible area light: rays pass through it, so it is sampled as a delta light
  // (without MIS); the floor it lights is as bright as with the visible light. Both images are
  // unbiased: per pixel their difference has mean 0, which their mean difference over the
  // pixels must show within 4 standard errors.
  auto scene = [](const std::string& alpha) {
    return shadowScene("").replace(shadowScene("").find("LightSource"), 0, "#") +
           "AttributeBegin\nAreaLightSource \"diffuse\" \"rgb L\" [4 4 4] \"bool twosided\" "
           "true\n" +
           blockerWith(alpha) + "AttributeEnd\n";
  };
  const auto data = loadScene(scene("\"float alpha\" 0"), "t.pbrt", ".");
  ASSERT_EQ(data->lights.size(), 2u);
  EXPECT_TRUE(data->lights[0]->isDelta());
  RayHit hit;
  EXPECT_FALSE(data->accel->intersect({0, 5, 1}, {0, -1, 0}, 2.5f, &hit)) << "unseen";
  const Image visible = renderText(scene(""));
  const Image invisible = renderText(scene("\"float alpha\" 0"));
  double sum = 0, sum2 = 0, mean = 0;
  const int n = visible.width * visible.height;
  for (int y = 0; y < visible.height; ++y)
    for (int x = 0; x < visible.width; ++x) {
      const double d = invisible.at(x, y, 0) - visible.at(x, y, 0);
      sum += d;
      sum2 += d * d;
      mean += visible.at(x, y, 0) / n;
    }
  const double meanDiff = sum / n, standardError = std::sqrt((sum2 / n - sqr(meanDiff)) / n);
  EXPECT_GT(mean, 0.05) << "the light reaches the floor";
  EXPECT_LT(std::fabs(meanDiff), 4 * standardError + 1e-6);
}

TEST(Alpha, IsRefusedOnAVolumeLightsShapeAndNamesAnUndefinedTexture) {
  expectError("Material \"dielectric\"\nAreaLightSource \"volume\" \"string filename\" \"g.vdb\"\n"
              "Shape \"sphere\" \"float alpha\" 0.5\n",
              "t.pbrt:5:16:", "does not support \"alpha\"");
  expectError("Shape \"sphere\" \"texture alpha\" \"nothing\"\n", "t.pbrt:3:16:",
              "undefined float texture (got 'nothing')");
}

TEST(BumpMap, IsRefusedOnAVolumeLightsGlass) {
  // Before the grid is read: the VolumeLight's Le_s refracts with the unmapped normals.
  expectError("Material \"dielectric\" \"float displacement\" 0.1\n"
              "AreaLightSource \"volume\" \"string filename\" \"g.vdb\"\nShape \"sphere\"\n",
              "t.pbrt:4:1: AreaLightSource \"volume\" does not support a bump or normal map on "
              "its glass",
              "of the Material at t.pbrt:3:1");
}
