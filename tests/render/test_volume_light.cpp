// The VolumeLight (DESIGN §3, §8) against the analytic glass sphere and against the reference
// mode (emissive medium behind glass, no light sampling of the glass).

#include <gtest/gtest.h>
#include <openvdb/openvdb.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <numeric>

#include "bxdf.h"
#include "molten/core/error.h"
#include "molten/grid/vdb_io.h"
#include "molten/render/renderer.h"
#include "path_integrator.h"
#include "scene_data.h"

using namespace molten;
using namespace molten::render;

namespace {

constexpr float kEmission = 2;  // e, per unit length
constexpr float kEta = 1.5f;

// A uniform emission field of value kEmission over [-1.5, 1.5]³, voxel size 0.1: inside the
// unit sphere every trilinear lookup sees only active voxels of the same value.
std::filesystem::path uniformFieldFile() {
  static const std::filesystem::path file = [] {
    initializeVdb();
    auto grid = openvdb::FloatGrid::create(0.f);
    grid->setName("emission");
    grid->setTransform(openvdb::math::Transform::createLinearTransform(0.1));
    grid->tree().denseFill(openvdb::CoordBBox({-15, -15, -15}, {15, 15, 15}), kEmission, true);
    const auto path = std::filesystem::temp_directory_path() /
                      ("molten_volume_light_" + std::to_string(::getpid()) + ".vdb");
    writeGrids(path, {grid});
    return path;
  }();
  return file;
}

std::string volumeLightLine(const std::string& extra = "") {
  return "AreaLightSource \"volume\" \"string filename\" \"" + uniformFieldFile().string() +
         "\" " + extra + "\n";
}

std::unique_ptr<SceneData> sceneFrom(const std::string& text) {
  return parseScene(text, "test.pbrt", ".", false, [](const std::string&) {});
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

// The radiance reaching z = −5 along +z at impact parameter b, averaged over n paths.
Estimate radianceAtImpact(const SceneData& scene, float b, int n, std::uint64_t seed = 7) {
  const PathIntegrator integrator(scene, 1000, LightStrategy::Mis);
  PixelSampler sampler(SamplerKind::Independent, std::uint32_t(n), seed);
  RayCounters rays;
  double sum = 0, sum2 = 0;
  for (int i = 0; i < n; ++i) {
    sampler.startPixelSample(0, 0, std::uint32_t(i));
    const double L = integrator.Li({b, 0, -5}, {0, 0, 1}, sampler, rays, nullptr).g;
    sum += L;
    sum2 += L * L;
  }
  const double mean = sum / n;
  return {mean, std::sqrt(std::max(0.0, sum2 / n - mean * mean) / (n - 1))};
}

// DESIGN §8: chord c = 2R·cosθt with sinθt = b/(R·η), R = 1.
double chord(float b) { return 2 * std::sqrt(1 - double(b) * b / (kEta * kEta)); }

const char* const kSphere = "Translate 0 1 0\nShape \"sphere\" \"float radius\" 1\n";
// A closed cube (outward faces) of half size 0.8 just above the floor (not touching it: a face
// coplanar with the floor would make interior rays hit either): internal reflection
// and total internal reflection on flat faces, twelve face lights.
const char* const kCube =
    "Translate 0 0.85 0\nScale 0.8 0.8 0.8\nShape \"trianglemesh\" \"point3 P\" [-1 -1 -1  1 -1 -1  "
    "1 1 -1  -1 1 -1  -1 -1 1  1 -1 1  1 1 1  -1 1 1] \"integer indices\" [0 2 1 0 3 2 4 5 6 4 6 7 "
    "0 1 5 0 5 4 3 6 2 3 7 6 0 7 3 0 4 7 1 2 6 1 6 5]\n";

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
  EXPECT_GT(moved->lights[0]->L(si, {0, 0, 1}).g, 0);
  EXPECT_EQ(moved->lights[0]->L(si, {0, 0, -1}).g, 0);  // toward the inside: nothing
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
      "\" \"bool internalemission\" false\n"
      "Shape \"trianglemesh\" \"point3 P\" [-1 -1 0  1 -1 0  1 1 0  -1 1 0] "
      "\"integer indices\" [0 2 1  0 3 2]\n";
  const auto scene = parseScene(text, "open.pbrt", uniformFieldFile().parent_path(), false,
                                [](const std::string&) {});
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
Image renderFloorScene(const std::string& mode, std::uint64_t seed, const char* glass = kSphere,
                       const std::string& lightSampler = "power",
                       std::uint64_t* escapes = nullptr) {
  const std::string text =
      "LookAt 0 4 -6  0 0.5 0  0 1 0\nCamera \"perspective\" \"float fov\" 40\n"
      "Film \"rgb\" \"integer xresolution\" 24 \"integer yresolution\" 24\n"
      "Sampler \"independent\" \"integer pixelsamples\" 32\n"
      "Integrator \"path\" \"integer maxdepth\" 8 \"string volumemode\" \"" + mode +
      "\" \"string lightsampler\" \"" + lightSampler + "\"\n"
      "WorldBegin\n"
      "LightSource \"point\" \"point3 from\" [4 5 0] \"rgb I\" [20 20 20]\n"
      "Material \"diffuse\" \"rgb reflectance\" [0.5 0.5 0.5]\n"
      "Shape \"trianglemesh\" \"point3 P\" [-4 0 -4  4 0 -4  4 0 4  -4 0 4] "
      "\"integer indices\" [0 2 1  0 3 2]\n"
      "AttributeBegin\nMaterial \"dielectric\" \"float eta\" 1.5\n" + volumeLightLine() + glass +
      "AttributeEnd\n";
  RenderOptions options;
  options.quiet = true;
  options.seed = seed;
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
  const char* name;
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

// Each estimate agrees with the reference within 3 standard errors of the difference.
void expectAgreement(const std::vector<std::pair<double, double>>& a,
                     const std::vector<std::pair<double, double>>& reference,
                     const std::vector<Region>& regions, const std::string& what) {
  for (std::size_t r = 0; r < regions.size(); ++r) {
    EXPECT_GT(a[r].first, 0) << what << ", " << regions[r].name;
    EXPECT_NEAR(a[r].first, reference[r].first, 3 * std::sqrt(a[r].second + reference[r].second))
        << what << ", " << regions[r].name << ": standard errors " << std::sqrt(a[r].second)
        << ", " << std::sqrt(reference[r].second);
  }
}

TEST(VolumeLight, VolumeLightModeAndReferenceModeAgree) {
  const std::vector<Region> regions = {
      {"glass", 9, 15, 7, 13}, {"lit floor", 17, 23, 15, 21}, {"shadow", 1, 5, 13, 18}};
  const auto light = regionEstimates(
      [](std::uint64_t seed) { return renderFloorScene("light", seed); }, regions, 12);
  const auto reference = regionEstimates(
      [](std::uint64_t seed) { return renderFloorScene("reference", seed); }, regions, 12);
  expectAgreement(light, reference, regions, "sphere");
}

TEST(VolumeLight, ClosedMeshAgreesWithReferenceForBothLightSamplers) {
  const std::vector<Region> regions = {
      {"glass", 9, 15, 8, 14}, {"lit floor", 17, 23, 15, 21}, {"floor left", 1, 6, 14, 19}};
  std::uint64_t escapes = 0;
  const auto reference = regionEstimates(
      [&](std::uint64_t seed) { return renderFloorScene("reference", seed, kCube, "power", &escapes); },
      regions, 12);
  for (const char* sampler : {"power", "uniform"}) {
    const auto light = regionEstimates(
        [&](std::uint64_t seed) { return renderFloorScene("light", seed, kCube, sampler, &escapes); },
        regions, 12);
    expectAgreement(light, reference, regions, std::string("cube, ") + sampler);
  }
  EXPECT_EQ(escapes, 0u) << "a closed mesh: every interior ray finds the far side";
}

}  // namespace
