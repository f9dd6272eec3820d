// The VolumeLight (DESIGN §3, §8) against the analytic glass sphere and against the reference
// mode (emissive medium behind glass, no light sampling of the glass).

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <map>
#include <numeric>
#include <random>

#include "bxdf.h"
#include "molten/core/error.h"
#include "molten/render/renderer.h"
#include "path_integrator.h"
#include "scene_data.h"
#include "scene_from_text.h"
#include "test_fields.h"
#include "test_scenes.h"

using namespace molten;
using namespace molten::render;
using test::fieldFile;
using test::sceneFrom;

namespace {

constexpr float kEmission = 2;  // e, per unit length
constexpr float kEta = 1.5f;

// A uniform emission field of value kEmission.
std::filesystem::path uniformFieldFile() {
  return fieldFile("uniform", [](double, double, double) { return kEmission; });
}

// `exact` unless `extra` names the integration: the analytic checks compare with closed forms
// (the default, stratified, is unbiased but noisy).
std::string withExact(const std::string& extra) {
  if (extra.find("integration") != std::string::npos) return extra;
  return "\"string integration\" \"exact\" " + extra;
}

std::string volumeLightLine(const std::string& extra = "") {
  return "AreaLightSource \"volume\" \"string filename\" \"" + uniformFieldFile().string() +
         "\" " + withExact(extra) + "\n";
}

std::string sphereScene(const std::string& integrator, const std::string& lightParams) {
  return "Integrator \"path\" " + integrator +
         "\nCamera \"perspective\"\nWorldBegin\n"
         "Material \"dielectric\" \"float eta\" 1.5\n" +
         volumeLightLine(lightParams) + "Shape \"sphere\" \"float radius\" 1\n";
}

struct Estimate {
  double mean = 0, standardError = 0;
};

// The radiance reaching `origin` along direction `dir`, averaged over n paths.
Estimate radianceAlong(const SceneData& scene, const Vec3f& origin, const Vec3f& dir, int n,
                       std::uint64_t seed, int maxDepth = 1000) {
  const PathIntegrator integrator(scene, maxDepth, LightStrategy::Mis);
  const SamplerSetup setup({.kind = SamplerKind::Independent}, std::uint32_t(n), seed, 1, 1);
  PixelSampler sampler(setup);
  RayCounters rays;
  double sum = 0, sum2 = 0;
  for (int i = 0; i < n; ++i) {
    sampler.startPixelSample(0, 0, std::uint32_t(i));
    const double L = integrator.Li(origin, dir, sampler, rays, nullptr).g;
    sum += L;
    sum2 += L * L;
  }
  const double mean = sum / n;
  return {mean, std::sqrt(std::max(0.0, sum2 / n - mean * mean) / (n - 1))};
}

// The radiance reaching z = −5 along +z at impact parameter b, averaged over n paths.
Estimate radianceAtImpact(const SceneData& scene, float b, int n, std::uint64_t seed = 7) {
  return radianceAlong(scene, {b, 0, -5}, {0, 0, 1}, n, seed);
}

// DESIGN §8: chord c = 2R·cosθt with sinθt = b/(R·η), R = 1.
double chord(float b) { return 2 * std::sqrt(1 - double(b) * b / (kEta * kEta)); }

const char* const kSphere = "Translate 0 1 0\nShape \"sphere\" \"float radius\" 1\n";
// A closed cube (outward faces) of half size 0.8 just above the floor (not touching it: a face
// coplanar with the floor would make interior rays hit either): internal reflection
// and total internal reflection on flat faces, twelve face lights.
const std::string kUnitCube =
    "Shape \"trianglemesh\" \"point3 P\" [-1 -1 -1  1 -1 -1  1 1 -1  -1 1 -1  -1 -1 1  1 -1 1  1 1 1  "
    "-1 1 1] \"integer indices\" [0 2 1 0 3 2 4 5 6 4 6 7 0 1 5 0 5 4 3 6 2 3 7 6 0 7 3 0 4 7 1 2 6 1 "
    "6 5]\n";
const std::string kCube = "Translate 0 0.85 0\nScale 0.8 0.8 0.8\n" + kUnitCube;

const float kImpacts[] = {0.f, 0.3f, 0.6f, 0.8f, 0.95f};

TEST(VolumeLight, SingleSegmentSphereIsFresnelTransmittedChord) {
  const auto scene = sceneFrom(sphereScene("", "\"bool internalemission\" false"));
  for (const float b : kImpacts) {
    const double F = frDielectric(std::sqrt(1 - b * b), kEta);
    const double expected = (1 - F) * kEmission * chord(b) / (kEta * kEta);
    const Estimate L = radianceAtImpact(*scene, b, 64);
    EXPECT_NEAR(L.mean, expected, 1e-4 * expected) << "b = " << b;  // exact: only round-off
    EXPECT_LT(L.standardError, 1e-6 * expected) << "deterministic without internal emission";
  }
}

TEST(VolumeLight, AttenuationFollowsBeerLambert) {
  // E = e·(1 − exp(−σa·c))/σa along the chord; the sphere is scaled by 2 (world units double,
  // σa stays per world unit), so R = 2 and b is scaled too.
  const float sigma = 0.7f;
  const auto scene = sceneFrom(
      "Camera \"perspective\"\nWorldBegin\nScale 2 2 2\nMaterial \"dielectric\" \"float eta\" 1.5\n" +
      volumeLightLine("\"bool internalemission\" false \"float sigma_a\" 0.7") +
      "Shape \"sphere\" \"float radius\" 1\n");
  const float b = 0.5f;  // of R
  const double c = 2 * chord(b), F = frDielectric(std::sqrt(1 - b * b), kEta);
  const double expected = (1 - F) / (kEta * kEta) * kEmission * (1 - std::exp(-sigma * c)) / sigma;
  EXPECT_NEAR(radianceAtImpact(*scene, 2 * b, 4).mean, expected, 1e-4 * expected);
}

TEST(VolumeLight, FullModelSphereSumsTheFresnelSeries) {
  const auto scene = sceneFrom(sphereScene("", ""));
  std::uint64_t seed = 7;  // independent paths for each impact parameter
  for (const float b : kImpacts) {
    const double expected = kEmission * chord(b) / (kEta * kEta);
    const Estimate L = radianceAtImpact(*scene, b, 150000, seed++);
    ASSERT_LT(3 * L.standardError, 0.005 * expected) << "too few paths for the tolerance";
    EXPECT_NEAR(L.mean, expected, 0.005 * expected) << "b = " << b;
  }
}

TEST(VolumeLight, ReferenceModeSphereMatchesTheAnalyticValue) {
  const auto scene = sceneFrom(sphereScene("\"string volumemode\" \"reference\"", ""));
  EXPECT_TRUE(scene->lights.empty());
  const float b = 0.6f;
  const double expected = kEmission * chord(b) / (kEta * kEta);
  const Estimate L = radianceAtImpact(*scene, b, 40000);
  EXPECT_NEAR(L.mean, expected, std::max(0.005 * expected, 4 * L.standardError));
}

TEST(VolumeLight, IsOneSidedAndFollowsTheShapeTransform) {
  // A sphere moved by the transform carries its grid: the same radiance at the same impact.
  const auto moved = sceneFrom(
      "Camera \"perspective\"\nWorldBegin\nTranslate 0 0 1\nMaterial \"dielectric\" \"float eta\" "
      "1.5\n" +
      volumeLightLine("\"bool internalemission\" false") + "Shape \"sphere\" \"float radius\" 1\n");
  const double F = frDielectric(std::sqrt(1 - 0.3 * 0.3), kEta);
  EXPECT_NEAR(radianceAtImpact(*moved, 0.3f, 4).mean,
              (1 - F) * kEmission * chord(0.3f) / (kEta * kEta), 1e-3);
  ASSERT_EQ(moved->lights.size(), 1u);
  const Shape& shape = moved->shapes[0];
  const SurfaceInteraction si = shape.interaction(0, 0, 0, {0, 0, 2}, {}, 0, false);
  EXPECT_GT(moved->lights[0]->L(si, {0, 0, 1}, 0.5f).g, 0);
  EXPECT_EQ(moved->lights[0]->L(si, {0, 0, -1}, 0.5f).g, 0);  // toward the inside: nothing
}

TEST(VolumeLight, OpenTriangleMeshHasOneLightPerFaceAndCountsEscapes) {
  // An open square at z = 0 (normal −z toward the camera): the interior rays escape and end at
  // the field's bounds; with η = 1 (interface) the radiance is e · (distance to z = 1.55). The
  // file name is relative to the scene's directory.
  const std::string text =
      "Camera \"perspective\"\nFilm \"rgb\" \"integer xresolution\" 8 \"integer yresolution\" 8\n"
      "WorldBegin\nTranslate 0 0 3\nMaterial \"interface\"\n"
      "AreaLightSource \"volume\" \"string filename\" \"" +
      uniformFieldFile().filename().string() +
      "\" \"string integration\" \"exact\" \"bool internalemission\" false\n"
      "Shape \"trianglemesh\" \"point3 P\" [-1 -1 0  1 -1 0  1 1 0  -1 1 0] "
      "\"integer indices\" [0 2 1  0 3 2]\n";
  const auto scene = loadScene(text, "open.pbrt", uniformFieldFile().parent_path());
  ASSERT_EQ(scene->lights.size(), 2u);
  EXPECT_NEAR(radianceAtImpact(*scene, 0.2f, 4).mean, kEmission * 1.55, 1e-3);
  EXPECT_GT(scene->volumes[0]->escapes(), 0u);

  RenderOptions options;
  options.quiet = true;
  RenderStats stats;
  molten::render::render(Scene::fromString(text, "open.pbrt", uniformFieldFile().parent_path()),
                         options, &stats);
  EXPECT_GT(stats.interiorEscapes, 0u);
  EXPECT_EQ(stats.nonFiniteSamples, 0u);
}

TEST(VolumeLight, FacePowersSumToTheEmittedPowerWithoutRefraction) {
  // η = 1, no attenuation: everything emitted inside escapes, Σ Φ_f = 4π·∫e dV (luminance).
  const double cubeVolume = std::pow(1.6, 3), ballVolume = 4.0 / 3 * M_PI;
  for (const auto& [glass, volume] :
       {std::pair{std::string(kCube), cubeVolume},
        std::pair{std::string("Shape \"sphere\" \"float radius\" 1\n"), ballVolume}}) {
    const auto scene = sceneFrom("Camera \"perspective\"\nWorldBegin\nMaterial \"interface\"\n" +
                                 volumeLightLine("\"integer powersamples\" 1024") + glass);
    double total = 0;
    for (std::uint32_t f = 0; f < scene->shapes[0].primitiveCount(); ++f)
      total += scene->volumes[0]->powerEstimate(f);
    const double expected = 4 * M_PI * kEmission * volume;
    EXPECT_NEAR(total, expected, 0.02 * expected) << glass;
  }
}

TEST(VolumeLight, DegenerateFacesEmitNothingAndStayFinite) {
  // A zero-area triangle has no normal (NaN): it must give zero, not an invalid interior ray.
  const std::string text =
      "Camera \"perspective\"\nFilm \"rgb\" \"integer xresolution\" 8 \"integer yresolution\" 8\n"
      "WorldBegin\nTranslate 0 0 3\nMaterial \"dielectric\" \"float eta\" 1.5\n" +
      volumeLightLine() +
      "Shape \"trianglemesh\" \"point3 P\" [-1 -1 0  1 -1 0  1 1 0  -1 1 0] "
      "\"integer indices\" [0 2 1  0 3 2  1 1 2]\n";
  const auto scene = sceneFrom(text);
  EXPECT_EQ(scene->volumes[0]->powerEstimate(2), 0);
  RenderOptions options;
  options.quiet = true;
  RenderStats stats;
  molten::render::render(Scene::fromString(text, "degenerate.pbrt"), options, &stats);
  EXPECT_EQ(stats.nonFiniteSamples, 0u);
}

TEST(VolumeLight, NeedsADielectricOrInterfaceMaterial) {
  try {
    sceneFrom("Camera \"perspective\"\nWorldBegin\nMaterial \"diffuse\"\n" + volumeLightLine() +
              "Shape \"sphere\"\n");
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("test.pbrt:5"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("dielectric"), std::string::npos) << e.what();
  }
  EXPECT_THROW(sceneFrom(sphereScene("", "\"string integration\" \"simpson\"")), InputError);
}

// A glowing glass sphere on a diffuse floor, seen from above, lit also by a point light at the
// right that casts the sphere's shadow to the left; in VolumeLight and reference mode.
struct FloorScene {
  std::string mode = "light";
  std::string glass = kSphere;
  std::string lightSampler = "bvh";
  std::string volumeLight = volumeLightLine();
  LightStrategy strategy = LightStrategy::Mis;
};

Image renderFloorScene(const FloorScene& f, std::uint64_t seed, std::uint64_t* escapes = nullptr) {
  const std::string text =
      "LookAt 0 4 -6  0 0.5 0  0 1 0\nCamera \"perspective\" \"float fov\" 40\n"
      "Film \"rgb\" \"integer xresolution\" 24 \"integer yresolution\" 24\n"
      "Sampler \"independent\" \"integer pixelsamples\" 32\n"
      "Integrator \"path\" \"integer maxdepth\" 64 \"string volumemode\" \"" + f.mode +
      "\" \"string lightsampler\" \"" + f.lightSampler + "\"\n"
      "WorldBegin\n"
      "LightSource \"point\" \"point3 from\" [4 5 0] \"rgb I\" [20 20 20]\n"
      "Material \"diffuse\" \"rgb reflectance\" [0.5 0.5 0.5]\n"
      "Shape \"trianglemesh\" \"point3 P\" [-4 0 -4  4 0 -4  4 0 4  -4 0 4] "
      "\"integer indices\" [0 2 1  0 3 2]\n"
      "AttributeBegin\nMaterial \"dielectric\" \"float eta\" 1.5\n" + f.volumeLight + f.glass +
      "AttributeEnd\n";
  RenderOptions options;
  options.quiet = true;
  options.seed = seed;
  options.strategy = f.strategy;
  RenderStats stats;
  Image image = molten::render::render(Scene::fromString(text, "floor.pbrt"), options, &stats);
  if (escapes) *escapes += stats.interiorEscapes;
  EXPECT_EQ(stats.nonFiniteSamples, 0u) << "silhouettes and grazing angles stay finite";
  return image;
}

// Mean luminance of a pixel rectangle [x0, x1) × [y0, y1).
double regionMean(const Image& image, int x0, int x1, int y0, int y1) {
  double sum = 0;
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x)
      sum += 0.2126 * image.at(x, y, 0) + 0.7152 * image.at(x, y, 1) + 0.0722 * image.at(x, y, 2);
  return sum / ((x1 - x0) * (y1 - y0));
}

struct Region {
  std::string name;
  int x0, x1, y0, y1;
};

// Region means of `renders` independent renders; returns {mean, variance of the mean} each.
std::vector<std::pair<double, double>> regionEstimates(
    const std::function<Image(std::uint64_t)>& renderSeed, const std::vector<Region>& regions,
    int renders) {
  std::vector<std::vector<double>> means(regions.size());
  for (int i = 0; i < renders; ++i) {
    const Image image = renderSeed(11 + std::uint64_t(i));
    for (std::size_t r = 0; r < regions.size(); ++r)
      means[r].push_back(
          regionMean(image, regions[r].x0, regions[r].x1, regions[r].y0, regions[r].y1));
  }
  std::vector<std::pair<double, double>> out;
  for (const auto& v : means) {
    const double m = std::accumulate(v.begin(), v.end(), 0.0) / double(v.size());
    double ss = 0;
    for (double x : v) ss += (x - m) * (x - m);
    out.push_back({m, ss / double(v.size() - 1) / double(v.size())});
  }
  return out;
}

// Each estimate agrees with the reference within `sigmas` standard errors of the difference.
void expectAgreement(const std::vector<std::pair<double, double>>& a,
                     const std::vector<std::pair<double, double>>& reference,
                     const std::vector<Region>& regions, const std::string& what,
                     double sigmas = 3) {
  for (std::size_t r = 0; r < regions.size(); ++r) {
    EXPECT_GT(a[r].first, 0) << what << ", " << regions[r].name;
    EXPECT_NEAR(a[r].first, reference[r].first,
                sigmas * std::sqrt(a[r].second + reference[r].second))
        << what << ", " << regions[r].name << ": standard errors " << std::sqrt(a[r].second)
        << ", " << std::sqrt(reference[r].second);
  }
}

TEST(VolumeLight, VolumeLightModeAndReferenceModeAgree) {
  const std::vector<Region> regions = {
      {"glass", 9, 15, 7, 13}, {"lit floor", 17, 23, 15, 21}, {"shadow", 1, 5, 13, 18}};
  const auto light = regionEstimates(
      [](std::uint64_t seed) { return renderFloorScene({}, seed); }, regions, 12);
  const auto reference = regionEstimates(
      [](std::uint64_t seed) { return renderFloorScene({.mode = "reference"}, seed); }, regions,
      12);
  expectAgreement(light, reference, regions, "sphere");
}

// The default integration (stratified, its jitter a hash of the surface point so that NEE and
// BSDF hits see the same Le_s) against reference mode with exact integrals, on a field that no
// step rule integrates exactly: bright under the surface, dark at the centre, so that one
// midpoint step per chord (which this test must and does catch) would be far too dark.
TEST(VolumeLight, DefaultStratifiedIntegrationAgreesWithReferenceMode) {
  const auto shell = fieldFile("shell", [](double x, double y, double z) {
    const double r2 = x * x + y * y + z * z;
    return float(4 * r2 * r2);
  });
  const std::string line =
      "AreaLightSource \"volume\" \"string filename\" \"" + shell.string() + "\" ";
  const std::vector<Region> regions = {
      {"glass", 9, 15, 7, 13}, {"lit floor", 17, 23, 15, 21}, {"shadow", 1, 5, 13, 18}};
  const auto light = regionEstimates(
      [&](std::uint64_t seed) { return renderFloorScene({.volumeLight = line + "\n"}, seed); },
      regions, 12);
  const auto reference = regionEstimates(
      [&](std::uint64_t seed) {
        return renderFloorScene(
            {.mode = "reference", .volumeLight = line + "\"string integration\" \"exact\"\n"},
            seed);
      },
      regions, 12);
  expectAgreement(light, reference, regions, "stratified (default) vs reference");
}

TEST(VolumeLight, ClosedMeshAgreesWithReferenceForEveryLightSampler) {
  const std::vector<Region> regions = {
      {"glass", 9, 15, 8, 14}, {"lit floor", 17, 23, 15, 21}, {"floor left", 1, 6, 14, 19}};
  std::uint64_t escapes = 0;
  const auto reference = regionEstimates(
      [&](std::uint64_t seed) {
        return renderFloorScene({.mode = "reference", .glass = kCube}, seed, &escapes);
      },
      regions, 12);
  for (const char* sampler : {"bvh", "power", "uniform"}) {
    const auto light = regionEstimates(
        [&](std::uint64_t seed) {
          return renderFloorScene({.glass = kCube, .lightSampler = sampler}, seed, &escapes);
        },
        regions, 12);
    expectAgreement(light, reference, regions, std::string("cube, ") + sampler);
  }
  EXPECT_EQ(escapes, 0u) << "a closed mesh: every interior ray finds the far side";
}

// Smooth-shaded glass, as molten-snail writes it: refraction, reflection and Le_s all take the
// interpolated vertex normal (the geometric one only where glassShadingNormal falls back), so
// both modes must still see the same glass. A coarse UV sphere with radial normals, whose
// shading normals lean far from its facets, and the bundled 10K snail with its level-set normals.
TEST(VolumeLight, SmoothShadedMeshesAgreeWithReferenceMode) {
  const std::string snail = std::string(MOLTEN_SOURCE_DIR) + "/data/meshes/snail_10k.ply";
  ASSERT_FALSE(readPly(snail, {}).n.empty()) << snail << " carries vertex normals";
  struct Glass {
    std::string name, shape, light;
  };
  // One power sample per face of the snail keeps the test short: the estimate steers the light
  // sampler only, so the two modes must agree whatever it is.
  const Glass meshes[] = {
      {"smooth sphere", "Translate 0 1 0\n" + test::sphereMesh(0, 0, 0, 1, 8, 12, 1),
       volumeLightLine()},
      {"snail",
       "Translate 0 0.05 0\nScale 2.5 2.5 2.5\nShape \"plymesh\" \"string filename\" \"" + snail +
           "\"\n",
       volumeLightLine("\"integer powersamples\" 1")}};
  const std::vector<Region> regions = {
      {"glass", 9, 15, 7, 13}, {"lit floor", 17, 23, 15, 21}, {"floor left", 1, 6, 14, 19}};
  for (const Glass& g : meshes) {
    std::uint64_t escapes = 0;
    const auto light = regionEstimates(
        [&](std::uint64_t seed) {
          return renderFloorScene({.glass = g.shape, .volumeLight = g.light}, seed, &escapes);
        },
        regions, 12);
    const auto reference = regionEstimates(
        [&](std::uint64_t seed) {
          return renderFloorScene({.mode = "reference", .glass = g.shape, .volumeLight = g.light},
                                  seed, &escapes);
        },
        regions, 12);
    expectAgreement(light, reference, regions, g.name);
    EXPECT_EQ(escapes, 0u) << g.name << ": closed, so every interior ray finds the far side";
  }
}

// The image in 4 × 4 blocks of 6 × 6 pixels, those the reference lights (mean > `floor`).
std::vector<Region> litBlocks(const Image& reference, double floor) {
  std::vector<Region> blocks;
  for (int by = 0; by < 4; ++by)
    for (int bx = 0; bx < 4; ++bx) {
      const Region r{"block " + std::to_string(bx) + "," + std::to_string(by), 6 * bx,
                     6 * bx + 6, 6 * by, 6 * by + 6};
      if (regionMean(reference, r.x0, r.x1, r.y0, r.y1) > floor) blocks.push_back(r);
    }
  return blocks;
}

// Two glass spheres (meshes) and a glass cube with different emission, a one-sided diffuse
// area light above and a point light, over a diffuse floor.
Image renderSeveralLights(const std::string& lightSampler, std::uint64_t seed,
                          LightStrategy strategy = LightStrategy::Mis) {
  const std::string text =
      "LookAt 0 5 -7  0 0.5 0.5  0 1 0\nCamera \"perspective\" \"float fov\" 45\n"
      "Film \"rgb\" \"integer xresolution\" 24 \"integer yresolution\" 24\n"
      "Sampler \"independent\" \"integer pixelsamples\" 16\n"
      "Integrator \"path\" \"integer maxdepth\" 6 \"string lightsampler\" \"" + lightSampler +
      "\"\nWorldBegin\n"
      "Material \"diffuse\" \"rgb reflectance\" [0.5 0.5 0.5]\n"
      "Shape \"trianglemesh\" \"point3 P\" [-5 0 -5  5 0 -5  5 0 5  -5 0 5] "
      "\"integer indices\" [0 2 1  0 3 2]\n"
      "AttributeBegin\nAreaLightSource \"diffuse\" \"rgb L\" [3 3 3]\n"
      "Shape \"trianglemesh\" \"point3 P\" [-1 4 -1  1 4 -1  1 4 1  -1 4 1] "
      "\"integer indices\" [0 1 2  0 2 3]\nAttributeEnd\n"
      "Material \"dielectric\" \"float eta\" 1.5\n"
      "AttributeBegin\nTranslate -1.6 0.65 0\n" +
      volumeLightLine("\"rgb L\" [1 0.5 0.2]") + test::sphereMesh(0, 0, 0, 0.6, 8, 12) +
      "AttributeEnd\nAttributeBegin\nTranslate 1.5 0.55 0.5\n" +
      volumeLightLine("\"rgb L\" [0.3 0.6 1] \"float scale\" 3") +
      test::sphereMesh(0, 0, 0, 0.5, 8, 12) +
      "AttributeEnd\nAttributeBegin\nTranslate 0 0.45 2\nScale 0.4 0.4 0.4\n" +
      volumeLightLine("\"float scale\" 0.5") + kUnitCube + "AttributeEnd\n";
  RenderOptions options;
  options.quiet = true;
  options.seed = seed;
  options.strategy = strategy;
  RenderStats stats;
  Image image = molten::render::render(Scene::fromString(text, "several.pbrt"), options, &stats);
  EXPECT_EQ(stats.nonFiniteSamples, 0u);
  return image;
}

TEST(VolumeLight, LightSamplersAgreeOnSeveralVolumeLightsAndAnAreaLight) {
  // MIS stays unbiased for any light-selection pmf that sample() and pmf() share: uniform,
  // power and bvh converge to the same image. 8 independent renders each; every lit 6×6 block.
  const auto regions = litBlocks(renderSeveralLights("uniform", 99), 1e-3);
  ASSERT_GE(regions.size(), 8u);
  const int renders = 8;
  const auto uniform = regionEstimates(
      [](std::uint64_t seed) { return renderSeveralLights("uniform", seed); }, regions, renders);
  for (const char* sampler : {"power", "bvh"}) {
    const auto estimate = regionEstimates(
        [&](std::uint64_t seed) { return renderSeveralLights(sampler, 100 + seed); }, regions,
        renders);
    expectAgreement(estimate, uniform, regions, sampler, 4);
  }
}

// Mean of |a − b| over mean |b| (luminance) of two renders of the same pixels.
double relativeDifference(const Image& a, const Image& b) {
  double diff = 0, sum = 0;
  for (int y = 0; y < b.height; ++y)
    for (int x = 0; x < b.width; ++x) {
      const double la = regionMean(a, x, x + 1, y, y + 1), lb = regionMean(b, x, x + 1, y, y + 1);
      diff += std::fabs(la - lb);
      sum += std::fabs(lb);
    }
  return diff / sum;
}

TEST(VolumeLight, MidpointConvergesToExactWithMoreSteps) {
  // A field that is not linear (where midpoint is exact): its error shrinks with the steps.
  // The uniform light sampler does not depend on the face powers, so every render traces the
  // same paths and the differences are the integration error alone, without noise.
  const auto wavy = fieldFile("wavy", [](double x, double y, double) {
    return float(2 + 1.5 * std::sin(4 * x) * std::cos(3 * y));
  });
  auto line = [&](const std::string& integration) {
    return "AreaLightSource \"volume\" \"string filename\" \"" + wavy.string() + "\" " +
           withExact(integration) + "\n";
  };
  const Image exact =
      renderFloorScene({.lightSampler = "uniform", .volumeLight = line("")}, 5);
  std::vector<double> errors;
  for (int steps : {1, 4, 16, 64}) {
    const Image midpoint = renderFloorScene(
        {.lightSampler = "uniform",
         .volumeLight = line("\"string integration\" \"midpoint\" \"integer steps\" " +
                             std::to_string(steps))},
        5);
    errors.push_back(relativeDifference(midpoint, exact));
  }
  for (std::size_t i = 1; i < errors.size(); ++i)
    EXPECT_LT(errors[i], 0.7 * errors[i - 1]) << "steps " << (1 << (2 * i));
  EXPECT_GT(errors[0], 0.01) << "one step is visibly wrong on this field";
  EXPECT_LT(errors.back(), 0.002) << "64 steps agree with exact";
}

TEST(VolumeLight, AFaceEstimatedAtZeroPowerStillContributes) {
  // Emission only in a thin slab near the cube's top; with one power sample per face some
  // faces' single interior ray misses the slab (estimate 0) although other rays from the same
  // face cross it. The defensive share keeps those faces selectable by power and bvh (pmf > 0,
  // checked below; with the sampler tests' pmf consistency that is what unbiasedness needs), so
  // light sampling alone (no BSDF-sampled hits to make up for a missing light) with bvh still
  // agrees with uniform selection, which ignores the powers. `power` is left out of the render
  // comparison: its selection ignores distance and orientation, so a zero-estimate face (1/11 of
  // the mean face's share) that lights a floor block is picked and hits the slab a few times per
  // render, and the block means are heavy-tailed (mostly low, now and then far high: over 128
  // renders the block z-scores still ranged from -3.4 to +1.9), which a variance estimated from
  // a few renders cannot bound.
  const auto slab = fieldFile("slab", [](double, double y, double) {
    return y >= 0.5 && y <= 0.7 ? 3.f : 0.f;
  });
  auto line = [&](int powerSamples) {
    return "AreaLightSource \"volume\" \"string filename\" \"" + slab.string() +
           "\" \"string integration\" \"exact\" \"integer powersamples\" " +
           std::to_string(powerSamples) + "\n";
  };
  auto cubeScene = [&](const std::string& sampler, int powerSamples) {
    return sceneFrom("Integrator \"path\" \"string lightsampler\" \"" + sampler +
                     "\"\nCamera \"perspective\"\nWorldBegin\nMaterial \"dielectric\" "
                     "\"float eta\" 1.5\n" +
                     line(powerSamples) + kCube);
  };
  const auto many = cubeScene("power", 1024);
  std::vector<std::uint32_t> missed;  // faces estimated 0 with one sample, > 0 with 1024
  const auto one = cubeScene("power", 1);
  for (std::uint32_t f = 0; f < 12; ++f)
    if (one->volumes[0]->powerEstimate(f) == 0 && many->volumes[0]->powerEstimate(f) > 0)
      missed.push_back(f);
  ASSERT_FALSE(missed.empty()) << "the slab must be missed by some face's single sample";

  const auto bvh = cubeScene("bvh", 1);
  const auto& mesh = std::get<TriangleMesh>(bvh->shapes[0].geometry);
  for (std::uint32_t f : missed) {
    const std::uint32_t* idx = &mesh.indices[3 * f];
    const Vec3f centroid = (mesh.p[idx[0]] + mesh.p[idx[1]] + mesh.p[idx[2]]) / 3.f;
    const LightSampleContext ctx{centroid + mesh.normal(f) * 2.f, {0, 0, 0}};
    EXPECT_GT(one->lightSampler->pmf(ctx, *one->areaLight(0, f)), 0) << "power, face " << f;
    EXPECT_GT(bvh->lightSampler->pmf(ctx, *bvh->areaLight(0, f)), 0) << "bvh, face " << f;
  }

  auto render = [&](const std::string& sampler, std::uint64_t seed) {
    return renderFloorScene({.glass = kCube,
                             .lightSampler = sampler,
                             .volumeLight = line(1),
                             .strategy = LightStrategy::LightSamplingOnly},
                            seed);
  };
  const auto regions = litBlocks(render("uniform", 99), 1e-3);
  ASSERT_GE(regions.size(), 6u);
  const auto uniform = regionEstimates([&](std::uint64_t seed) { return render("uniform", seed); },
                                       regions, 8);
  const auto bvhEstimate =
      regionEstimates([&](std::uint64_t seed) { return render("bvh", 100 + seed); }, regions, 8);
  expectAgreement(bvhEstimate, uniform, regions, "bvh", 4);
}

TEST(VolumeLight, BvhGivesPositivePmfWhereverAFaceEmitsTowardThePoint) {
  // Unbiasedness of the bvh sampler for VolumeLight faces: if Le_s at some point of a face
  // toward p is > 0, the face's pmf at p is > 0 (one-sided bounds on the side Le_s emits to).
  const auto scene = sceneFrom("Camera \"perspective\"\nWorldBegin\nMaterial \"dielectric\" "
                               "\"float eta\" 1.5\n" +
                               volumeLightLine() + test::sphereMesh(0, 0, 0, 1, 6, 8));
  const Shape& shape = scene->shapes[0];
  std::mt19937 rng(9);
  std::uniform_real_distribution<float> coordinate(-3, 3), unit(0, 1);
  int emitting = 0;
  for (int i = 0; i < 200; ++i) {
    const LightSampleContext ctx{{coordinate(rng), coordinate(rng), coordinate(rng)}, {0, 0, 0}};
    for (std::uint32_t f = 0; f < shape.primitiveCount(); ++f) {
      const Light& light = *scene->areaLight(0, f);
      const auto b = sampleUniformTriangle({unit(rng), unit(rng)});
      const SurfaceInteraction si = shape.interaction(f, b[1], b[2], {}, {}, 0, false);
      if (light.L(si, normalize(ctx.p - si.p), 0.5f).isBlack()) continue;
      ++emitting;
      EXPECT_GT(scene->lightSampler->pmf(ctx, light), 0) << "face " << f;
    }
  }
  EXPECT_GT(emitting, 1000);
}


// --- The whole interior chain by next-event estimation (issue 13 A) -------------------------

// Irradiance at the foot of the axis of a sphere (R = 1, centre at height D) from its exiting
// radiance L(b) at impact parameter b, by Simpson's rule over the cone: E = 2π ∫ L cos α sin α dα.
double sphereIrradiance(double D, const std::function<double(double)>& radianceAtImpact) {
  const double alphaMax = std::asin(1 / D);
  const int n = 20000;  // even
  double sum = 0;
  for (int i = 0; i <= n; ++i) {
    const double a = alphaMax * i / n;
    const double w = i == 0 || i == n ? 1 : (i % 2 ? 4 : 2);
    sum += w * radianceAtImpact(D * std::sin(a)) * std::cos(a) * std::sin(a);
  }
  return 2 * M_PI * sum * alphaMax / (3 * n);
}

// The radiance a white diffuse floor point at the origin reflects toward (2, 0.5, 0) under the
// glowing sphere at height D, estimated with `strategy` over n paths (direct light only).
Estimate floorRadianceUnderSphere(LightStrategy strategy, double D, const std::string& light,
                                  int n, std::uint64_t seed) {
  const auto scene = sceneFrom(
      "Integrator \"path\" \"integer maxdepth\" 1\nCamera \"perspective\"\nWorldBegin\n"
      "Material \"diffuse\" \"rgb reflectance\" [1 1 1]\n"
      "Shape \"trianglemesh\" \"point3 P\" [-1 0 -1  1 0 -1  1 0 1  -1 0 1] "
      "\"integer indices\" [0 2 1  0 3 2]\n"
      "Material \"dielectric\" \"float eta\" 1.5\n" +
      volumeLightLine(light) + "Translate 0 " + std::to_string(D) +
      " 0\nShape \"sphere\" \"float radius\" 1\n");
  const PathIntegrator integrator(*scene, 1, strategy);
  const SamplerSetup setup({.kind = SamplerKind::Independent}, std::uint32_t(n), seed, 1, 1);
  PixelSampler sampler(setup);
  RayCounters rays;
  const Vec3f eye{2, 0.5f, 0};
  double sum = 0, sum2 = 0;
  for (int i = 0; i < n; ++i) {
    sampler.startPixelSample(0, 0, std::uint32_t(i));
    const double L = integrator.Li(eye, normalize(-eye), sampler, rays, nullptr).g;
    sum += L;
    sum2 += L * L;
  }
  const double mean = sum / n;
  return {mean, std::sqrt(std::max(0.0, sum2 / n - mean * mean) / (n - 1))};
}

TEST(VolumeLight, NextEventEstimationCarriesTheWholeInteriorChain) {
  // The full model's exiting radiance is e·c/η² (the Fresnel series cancels), the single
  // segment's (1 − F)·e·c/η²: the floor's radiance E/π from either, by light sampling alone, by
  // BSDF sampling alone and by MIS. Light sampling alone can only find the internal
  // reflections' share if Le_s holds it.
  const double D = 2.5;
  auto fullModel = [](double b) { return kEmission * chord(float(b)) / (kEta * kEta); };
  auto singleSegment = [&](double b) {
    return (1 - frDielectric(float(std::sqrt(1 - b * b)), kEta)) * fullModel(b);
  };
  const double full = sphereIrradiance(D, fullModel) / M_PI;
  const double single = sphereIrradiance(D, singleSegment) / M_PI;
  ASSERT_GT(full - single, 0.03 * full) << "the internal reflections' share must be resolvable";
  std::uint64_t seed = 21;
  for (const auto strategy :
       {LightStrategy::LightSamplingOnly, LightStrategy::BsdfSamplingOnly, LightStrategy::Mis}) {
    // BSDF sampling alone finds the ball on ~15 % of its paths: it needs many more of them.
    const int n = strategy == LightStrategy::BsdfSamplingOnly ? 1000000 : 40000;
    for (const auto& [light, expected] : {std::pair{std::string(""), full},
                                          std::pair{std::string("\"bool internalemission\" false"),
                                                    single}}) {
      const Estimate L = floorRadianceUnderSphere(strategy, D, light, n, seed++);
      ASSERT_LT(4 * L.standardError, 0.015 * expected) << "too few paths for the tolerance";
      EXPECT_NEAR(L.mean, expected, std::max(4 * L.standardError, 2e-4 * expected))
          << "strategy " << int(strategy) << ", " << (light.empty() ? "full" : "single");
    }
  }
}

// Per-sample relative variance (variance over squared mean) of the floor's radiance under a
// small glowing ball, a 19,800-face UV sphere of radius 0.2, summed over a few floor points.
double floorRelativeVariance(const std::string& lightParams) {
  const auto scene = sceneFrom(
      "Integrator \"path\" \"integer maxdepth\" 5\nCamera \"perspective\"\nWorldBegin\n"
      "Material \"diffuse\" \"rgb reflectance\" [0.5 0.5 0.5]\n"
      "Shape \"trianglemesh\" \"point3 P\" [-4 0 -4  4 0 -4  4 0 4  -4 0 4] "
      "\"integer indices\" [0 2 1  0 3 2]\n"
      "Material \"dielectric\" \"float eta\" 1.5\n" +
      volumeLightLine(lightParams) + test::sphereMesh(0, 1.2, 0, 0.2, 100, 100));
  const PathIntegrator integrator(*scene, 5, LightStrategy::Mis);
  const int n = 20000;
  const SamplerSetup setup({.kind = SamplerKind::Independent}, std::uint32_t(n), 5, 16, 1);
  PixelSampler sampler(setup);
  RayCounters rays;
  double relativeVariance = 0;
  for (const float x : {0.f, 0.3f, 0.8f}) {
    const Vec3f target{x, 0, 0.1f}, eye{x + 1, 1, -1};
    double sum = 0, sum2 = 0;
    for (int i = 0; i < n; ++i) {
      sampler.startPixelSample(int(10 * x), 0, std::uint32_t(i));
      const double L = integrator.Li(eye, normalize(target - eye), sampler, rays, nullptr).g;
      sum += L;
      sum2 += L * L;
    }
    const double mean = sum / n;
    relativeVariance += (sum2 / n - mean * mean) / (mean * mean);
  }
  return relativeVariance;
}

TEST(VolumeLight, FullChainCostsTheFloorLittleVariance) {
  // Before the chain was in Le_s, the light of the internal reflections reached the floor only
  // by BSDF-sampled paths that hit the small ball: 95 % of the floor's variance. With the chain
  // in Le_s, light sampling finds it. The faceted ball lets light that total internal
  // reflection would trap in a true sphere leak out (a third more light on the floor, with
  // more directional structure), so the variances are compared relative to the means.
  const double chain = floorRelativeVariance("\"string integration\" \"stratified\"");
  const double single =
      floorRelativeVariance("\"string integration\" \"stratified\" \"bool internalemission\" false");
  EXPECT_GT(chain, 0);
  EXPECT_LT(chain, 2 * single) << "chain " << chain << ", single segment " << single;
}

// --- Correctness (issue 13 B) ------------------------------------------------------------------

// A small diffuse area light above a floor, with an "interface" sphere between them (or not).
Image renderInterfaceScene(bool withInterface, const std::string& interfaceLight,
                           LightStrategy strategy, std::uint64_t seed,
                           const std::string& shape = "Shape \"sphere\" \"float radius\" 0.5\n") {
  std::string text =
      "LookAt 0 3 -3  0 0 0  0 1 0\nCamera \"perspective\" \"float fov\" 40\n"
      "Film \"rgb\" \"integer xresolution\" 16 \"integer yresolution\" 16\n"
      "Sampler \"independent\" \"integer pixelsamples\" 64\n"
      "Integrator \"path\" \"integer maxdepth\" 3\nWorldBegin\n"
      "Material \"diffuse\" \"rgb reflectance\" [0.5 0.5 0.5]\n"
      "Shape \"trianglemesh\" \"point3 P\" [-3 0 -3  3 0 -3  3 0 3  -3 0 3] "
      "\"integer indices\" [0 2 1  0 3 2]\n"
      "AttributeBegin\nTranslate 0 2 0\nAreaLightSource \"diffuse\" \"rgb L\" [40 40 40]\n"
      "Shape \"sphere\" \"float radius\" 0.1\nAttributeEnd\n";
  if (withInterface)
    text += "AttributeBegin\nTranslate 0 1 0\nMaterial \"interface\"\n" + interfaceLight +
            shape + "AttributeEnd\n";
  RenderOptions options;
  options.quiet = true;
  options.seed = seed;
  options.strategy = strategy;
  return molten::render::render(Scene::fromString(text, "interface.pbrt"), options);
}

TEST(VolumeLight, InterfacesAreInvisible) {
  // An "interface" has no surface: with and without it the image is the same for every
  // strategy. Before, a path crossing it was treated as after a specular bounce, so the light
  // it then hit was counted at full weight on top of NEE: the floor under it twice as bright.
  const std::vector<Region> regions = {{"under", 6, 10, 8, 13}, {"aside", 0, 4, 8, 13}};
  for (const auto strategy :
       {LightStrategy::LightSamplingOnly, LightStrategy::BsdfSamplingOnly, LightStrategy::Mis}) {
    const auto without = regionEstimates(
        [&](std::uint64_t seed) { return renderInterfaceScene(false, "", strategy, seed); },
        regions, 6);
    const auto with = regionEstimates(
        [&](std::uint64_t seed) { return renderInterfaceScene(true, "", strategy, 50 + seed); },
        regions, 6);
    expectAgreement(with, without, regions, "strategy " + std::to_string(int(strategy)), 4);
  }
}

TEST(VolumeLight, ShadowRaysThroughAnAbsorbingInterfaceAreAttenuated) {
  // σa > 0 and no emission: light sampling must attenuate its shadow rays as the paths are
  // attenuated inside, so NEE alone and BSDF sampling alone agree; and the sphere's shadow is
  // really darker than the open floor.
  const std::string absorbing =
      volumeLightLine("\"float scale\" 0 \"float sigma_a\" 1.5 \"bool internalemission\" false");
  const std::vector<Region> regions = {{"under", 6, 10, 8, 13}, {"aside", 0, 4, 8, 13}};
  const auto nee = regionEstimates(
      [&](std::uint64_t seed) {
        return renderInterfaceScene(true, absorbing, LightStrategy::LightSamplingOnly, seed);
      },
      regions, 6);
  const auto bsdf = regionEstimates(
      [&](std::uint64_t seed) {
        return renderInterfaceScene(true, absorbing, LightStrategy::BsdfSamplingOnly, 50 + seed);
      },
      regions, 6);
  expectAgreement(nee, bsdf, regions, "NEE vs BSDF sampling", 4);
  const auto open = regionEstimates(
      [&](std::uint64_t seed) {
        return renderInterfaceScene(false, "", LightStrategy::LightSamplingOnly, seed);
      },
      regions, 3);
  EXPECT_LT(nee[0].first, 0.6 * open[0].first) << "the absorbing sphere shades the floor";

  // The same ball glowing as a VolumeLight (a mesh): its faces' shadow rays end on its surface,
  // outside it, and must not be attenuated as if they ran inside.
  const std::string glowing = volumeLightLine("\"float sigma_a\" 1.5");
  const std::string ball = test::sphereMesh(0, 0, 0, 0.5, 8, 12);
  const auto glowNee = regionEstimates(
      [&](std::uint64_t seed) {
        return renderInterfaceScene(true, glowing, LightStrategy::LightSamplingOnly, seed, ball);
      },
      regions, 6);
  const auto glowBsdf = regionEstimates(
      [&](std::uint64_t seed) {
        return renderInterfaceScene(true, glowing, LightStrategy::BsdfSamplingOnly, 50 + seed,
                                    ball);
      },
      regions, 6);
  expectAgreement(glowNee, glowBsdf, regions, "glowing absorbing interface, NEE vs BSDF", 4);
}

TEST(VolumeLight, RoughGlassIsRefused) {
  try {
    sceneFrom("Camera \"perspective\"\nWorldBegin\n"
              "Material \"dielectric\" \"float eta\" 1.5 \"float roughness\" 0.4\n" +
              volumeLightLine() + "Shape \"sphere\"\n");
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("test.pbrt:4"), std::string::npos) << what;  // the light's line
    EXPECT_NE(what.find("test.pbrt:3"), std::string::npos) << what;  // the material's line
    EXPECT_NE(what.find("roughness"), std::string::npos) << what;
  }
}

TEST(VolumeLight, SmoothShadedSilhouettesAgreeWithReferenceMode) {
  // A coarse mesh sphere with radial vertex normals, seen where the shading normal turns away
  // from the viewer while the geometric normal does not (as at silhouettes). Le_s and the
  // path's glass bounces must use the same normal there: before, Le_s was 0 while the path
  // still counted its entry as already in Le_s, so that light was lost.
  const std::string smooth = test::sphereMesh(0, 0, 0, 1, 6, 8, 1);
  const std::string glass = "Material \"dielectric\" \"float eta\" 1.5\n";
  const auto light = sceneFrom("Camera \"perspective\"\nWorldBegin\n" + glass + volumeLightLine() +
                               smooth);
  const auto reference = sceneFrom("Integrator \"path\" \"string volumemode\" \"reference\"\n"
                                   "Camera \"perspective\"\nWorldBegin\n" + glass +
                                   volumeLightLine() + smooth);
  // Le_s's chain ends after 64 segments (total internal reflection traps chains that shading
  // normals let in): so do the reference paths here.
  const int maxDepth = 64;
  const Shape& shape = light->shapes[0];
  std::uint64_t seed = 31;
  int tested = 0;
  for (std::uint32_t f = 0; f < shape.primitiveCount(); f += 9) {
    const SurfaceInteraction si = shape.interaction(f, 0.15f, 0.15f, {}, {}, 0, false);
    const Vec3f tilt = si.ns - si.n * dot(si.ns, si.n);  // where the shading normal leans
    if (length(tilt) < 0.1f) continue;
    const Vec3f t = normalize(tilt);
    // Half way between grazing and where ns·ωo changes sign: n·ωo > 0 > ns·ωo.
    const Vec3f wo = normalize(si.n * (0.5f * length(tilt) / dot(si.ns, si.n)) - t);
    ASSERT_GT(dot(si.n, wo), 0);
    ASSERT_LT(dot(si.ns, wo), 0);
    const Estimate l = radianceAlong(*light, si.p + wo * 5.f, -wo, 4000, seed++, maxDepth);
    const Estimate r = radianceAlong(*reference, si.p + wo * 5.f, -wo, 4000, seed++, maxDepth);
    tested += l.mean > 0;
    EXPECT_NEAR(l.mean, r.mean, std::max(4 * std::hypot(l.standardError, r.standardError),
                                         1e-3 * r.mean))
        << "face " << f;
  }
  EXPECT_GE(tested, 6);
}

}  // namespace
