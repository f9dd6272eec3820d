// Renderer tests against closed forms and against each other (no stored images).

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numeric>

#include "molten/core/vec.h"
#include "molten/render/renderer.h"

using namespace molten::render;
using molten::Image;
using molten::kSamplesKey;
using molten::mergeImages;
using molten::writeExr;

namespace {

struct Moments {
  double mean = 0, stddev = 0;  // over pixels (or over renders)
  std::size_t n = 0;
  double standardError() const { return stddev / std::sqrt(double(n)); }
};

Moments moments(const std::vector<double>& v) {
  Moments m;
  m.n = v.size();
  m.mean = std::accumulate(v.begin(), v.end(), 0.0) / double(v.size());
  double ss = 0;
  for (double x : v) ss += (x - m.mean) * (x - m.mean);
  m.stddev = std::sqrt(ss / double(v.size() - 1));
  return m;
}

std::vector<double> luminances(const Image& image) {
  std::vector<double> v;
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x)
      v.push_back(0.2126 * image.at(x, y, 0) + 0.7152 * image.at(x, y, 1) +
                  0.0722 * image.at(x, y, 2));
  return v;
}

Image renderString(const std::string& text, RenderOptions options = {}) {
  options.quiet = true;
  Scene scene = Scene::fromString(text, "test.pbrt");
  return render(scene, options);
}

std::string furnaceScene(const std::string& material, int maxDepth, const std::string& filter) {
  return "LookAt 0 0 -5  0 0 0  0 1 0\n"
         "Camera \"perspective\" \"float fov\" 30\n"
         "Film \"rgb\" \"integer xresolution\" 16 \"integer yresolution\" 16\n"
         "Sampler \"independent\" \"integer pixelsamples\" 16\n"
         "PixelFilter \"" +
         filter +
         "\"\n"
         "Integrator \"path\" \"integer maxdepth\" " +
         std::to_string(maxDepth) +
         "\n"
         "WorldBegin\n"
         "LightSource \"infinite\" \"rgb L\" [1 1 1]\n" +
         material +
         "\n"
         "Shape \"sphere\" \"float radius\" 1\n";
}

// A square light (side 1, L = 3, facing down) at height 1 over a large diffuse plane.
std::string squareLightScene(const std::string& camera, int maxDepth, int resolution, int spp) {
  return camera + "Film \"rgb\" \"integer xresolution\" " + std::to_string(resolution) +
         " \"integer yresolution\" " + std::to_string(resolution) +
         "\n"
         "Sampler \"independent\" \"integer pixelsamples\" " +
         std::to_string(spp) +
         "\n"
         "PixelFilter \"box\"\n"
         "Integrator \"path\" \"integer maxdepth\" " +
         std::to_string(maxDepth) +
         "\n"
         "WorldBegin\n"
         "AttributeBegin\n"
         "  AreaLightSource \"diffuse\" \"rgb L\" [1 1 1] \"float scale\" 3\n"
         "  Shape \"trianglemesh\" \"integer indices\" [0 1 2 0 2 3]\n"
         "    \"point3 P\" [-0.5 1 -0.5  0.5 1 -0.5  0.5 1 0.5  -0.5 1 0.5]\n"
         "AttributeEnd\n"
         "Material \"diffuse\" \"rgb reflectance\" [0.5 0.5 0.5]\n"
         "Shape \"trianglemesh\" \"integer indices\" [0 1 2 0 2 3]\n"
         "  \"point3 P\" [-10 0 -10  10 0 -10  10 0 10  -10 0 10]\n";
}

// Irradiance at point x (normal n) from a uniformly emitting polygon of radiance L: Lambert's
// formula E = L/2 * sum_i angle(v_i, v_i+1) * (n . normalize(v_i x v_i+1)).
double polygonIrradiance(const std::vector<molten::Vec3d>& polygon, molten::Vec3d x,
                         molten::Vec3d n, double L) {
  double sum = 0;
  for (std::size_t i = 0; i < polygon.size(); ++i) {
    const molten::Vec3d a = molten::normalize(polygon[i] - x);
    const molten::Vec3d b = molten::normalize(polygon[(i + 1) % polygon.size()] - x);
    const molten::Vec3d c = molten::cross(a, b);
    sum +=
        std::acos(std::clamp(molten::dot(a, b), -1.0, 1.0)) * molten::dot(n, molten::normalize(c));
  }
  return std::fabs(L / 2 * sum);
}

}  // namespace

TEST(Render, WhiteFurnaceDiffuseRendersItsAlbedo) {
  for (double albedo : {1.0, 0.5}) {
    const std::string a = std::to_string(albedo);
    const Image image = renderString(furnaceScene(
        "Material \"diffuse\" \"rgb reflectance\" [" + a + " " + a + " " + a + "]", 5, "gaussian"));
    // Background pixels see L = 1, sphere pixels albedo * 1; all have the same expectation only
    // when albedo = 1, so for 0.5 test the centre pixels, which all lie on the sphere.
    std::vector<double> values;
    const int lo = albedo == 1.0 ? 0 : 6, hi = albedo == 1.0 ? 16 : 10;
    for (int y = lo; y < hi; ++y)
      for (int x = lo; x < hi; ++x) values.push_back(image.at(x, y, 1));
    const Moments m = moments(values);
    EXPECT_NEAR(m.mean, albedo, 4 * m.standardError() + 1e-4) << "albedo " << albedo;
  }
}

TEST(Render, GlassSphereInWhiteFurnaceRendersOne) {
  // Without absorption a dielectric conserves energy: with the radiance-mode 1/eta^2 on entry
  // and eta^2 on exit, every path carries exactly 1 back to the camera.
  const Image image =
      renderString(furnaceScene("Material \"dielectric\" \"float eta\" 1.5", 100, "box"));
  int off = 0;
  double sum = 0;
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) {
      const double v = image.at(x, y, 1);
      sum += v;
      if (std::fabs(v - 1) > 1e-4) ++off;
    }
  EXPECT_NEAR(sum / (image.width * image.height), 1.0, 1e-3);
  EXPECT_LE(off, image.width * image.height / 50) << "pixels away from 1";
}

TEST(Render, IrradianceUnderSquareLightMatchesClosedForm) {
  // A narrow camera looks at the plane's point (0,0,0); direct lighting only (maxdepth 1).
  const std::string camera =
      "LookAt 3 2 0  0 0 0  0 1 0\nCamera \"perspective\" \"float fov\" 0.5\n";
  const Image image = renderString(squareLightScene(camera, 1, 8, 64));
  const Moments m = moments(luminances(image));
  const double E = polygonIrradiance(
      {{-0.5, 1, -0.5}, {0.5, 1, -0.5}, {0.5, 1, 0.5}, {-0.5, 1, 0.5}}, {0, 0, 0}, {0, 1, 0}, 3.0);
  const double expected = 0.5 / M_PI * E;
  // Tolerance: 4 standard errors, plus 0.2% for the pixels' footprint around the point.
  EXPECT_NEAR(m.mean, expected, 4 * m.standardError() + 2e-3 * expected);
}

TEST(Render, LightSamplingBsdfSamplingAndMisAgree) {
  const std::string camera =
      "LookAt 0 3 -3  0 0 0  0 1 0\nCamera \"perspective\" \"float fov\" 60\n";
  const std::string scene = squareLightScene(camera, 3, 8, 64);
  std::vector<Moments> results;
  for (LightStrategy strategy :
       {LightStrategy::Mis, LightStrategy::LightSamplingOnly, LightStrategy::BsdfSamplingOnly}) {
    std::vector<double> means;
    for (std::uint64_t seed = 1; seed <= 6; ++seed) {
      RenderOptions options;
      options.strategy = strategy;
      options.seed = seed;
      means.push_back(moments(luminances(renderString(scene, options))).mean);
    }
    results.push_back(moments(means));
  }
  for (std::size_t i = 0; i < results.size(); ++i)
    for (std::size_t j = i + 1; j < results.size(); ++j) {
      const double se = std::hypot(results[i].standardError(), results[j].standardError());
      EXPECT_NEAR(results[i].mean, results[j].mean, 5 * se) << "strategies " << i << " and " << j;
    }
  // MIS should not be noisier than the worse of the two.
  EXPECT_LE(results[0].stddev, std::max(results[1].stddev, results[2].stddev));
}

namespace {
const char* kMixedScene = R"(
LookAt 0 1 -4  0 0.5 0  0 1 0
Camera "perspective" "float fov" 50
Film "rgb" "integer xresolution" 24 "integer yresolution" 16
Sampler "paddedsobol" "integer pixelsamples" 8
Integrator "path" "integer maxdepth" 6
WorldBegin
LightSource "infinite" "rgb L" [0.2 0.3 0.4]
AttributeBegin
  AreaLightSource "diffuse" "rgb L" [4 4 4]
  Translate 0 3 0
  Shape "sphere" "float radius" 0.5
AttributeEnd
Material "diffuse" "rgb reflectance" [0.6 0.5 0.4]
Shape "bilinearmesh" "point3 P" [-5 0 -5  5 0 -5  -5 0 5  5 0 5] "integer indices" [0 1 2 3]
AttributeBegin
  Material "dielectric" "float eta" 1.5
  Translate -0.6 0.5 0
  Shape "sphere" "float radius" 0.5
AttributeEnd
AttributeBegin
  Material "conductor" "spectrum eta" "metal-Au-eta" "spectrum k" "metal-Au-k" "float roughness" 0.05
  Translate 0.6 0.5 0
  Shape "sphere" "float radius" 0.5
AttributeEnd
)";
}  // namespace

// kMixedScene with each sampler, 8 samples per pixel.
std::vector<std::string> mixedSceneWithEachSampler() {
  const std::string scene = kMixedScene;
  const std::string line = "Sampler \"paddedsobol\" \"integer pixelsamples\" 8";
  std::vector<std::string> scenes;
  for (const char* sampler :
       {"\"independent\" \"integer pixelsamples\" 8", "\"paddedsobol\" \"integer pixelsamples\" 8",
        "\"zsobol\" \"integer pixelsamples\" 8", "\"sobol\" \"integer pixelsamples\" 8",
        "\"halton\" \"integer pixelsamples\" 8", "\"pmj02bn\" \"integer pixelsamples\" 8",
        "\"stratified\" \"integer xsamples\" 4 \"integer ysamples\" 2"}) {
    std::string s = scene;
    s.replace(s.find(line), line.size(), std::string("Sampler ") + sampler);
    scenes.push_back(s);
  }
  return scenes;
}

TEST(Render, SameImageForOneAndTwoThreads) {
  RenderOptions one, two;
  one.threads = 1;
  two.threads = 2;
  for (const std::string& scene : mixedSceneWithEachSampler()) {
    const Image a = renderString(scene, one), b = renderString(scene, two);
    ASSERT_EQ(a.pixels.size(), b.pixels.size());
    EXPECT_EQ(a.pixels, b.pixels) << a.metadata.at("molten:sampler");
    EXPECT_GT(std::accumulate(a.pixels.begin(), a.pixels.end(), 0.0), 0.0);
  }
}

TEST(Render, SampleRangesMergeToTheWholeRender) {
  RenderOptions whole, first, second;
  first.sampleRange = std::array<int, 2>{0, 3};
  second.sampleRange = std::array<int, 2>{3, 8};
  for (const std::string& scene : mixedSceneWithEachSampler()) {
    const Image all = renderString(scene, whole);
    const std::string sampler = all.metadata.at("molten:sampler");
    const Image merged = mergeImages({renderString(scene, first), renderString(scene, second)});
    ASSERT_EQ(all.pixels.size(), merged.pixels.size());
    for (std::size_t i = 0; i < all.pixels.size(); ++i)
      ASSERT_NEAR(all.pixels[i], merged.pixels[i],
                  1e-5f * std::max(1.f, std::fabs(all.pixels[i])))
          << sampler << " " << i;
    EXPECT_EQ(merged.metadata.at(kSamplesKey), "8");
  }
}

TEST(Render, CropWindowRendersTheSamePixels) {
  RenderOptions crop;
  crop.cropWindow = std::array<float, 4>{0.25f, 0.75f, 0.5f, 1.f};
  const Image all = renderString(kMixedScene), part = renderString(kMixedScene, crop);
  ASSERT_EQ(part.width, 12);
  ASSERT_EQ(part.height, 8);
  for (int y = 0; y < part.height; ++y)
    for (int x = 0; x < part.width; ++x)
      for (int c = 0; c < 3; ++c) ASSERT_EQ(part.at(x, y, c), all.at(x + part.x0, y + part.y0, c));
}

TEST(Render, SharedCornellBoxesRender) {
  const std::filesystem::path dir =
      std::filesystem::path(MOLTEN_SHARED_DATA_DIR) / "pbrt" / "cornell-box";
  if (!std::filesystem::exists(dir / "cornell-box.pbrt"))
    GTEST_SKIP() << "no shared data in " << dir;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() != ".pbrt") continue;
    Scene scene = Scene::load(entry.path());
    RenderOptions options;
    options.resolution = std::array<int, 2>{24, 24};
    options.samplesPerPixel = 16;
    options.quiet = true;
    RenderStats stats;
    render(scene, options, &stats);
    EXPECT_EQ(stats.nonFiniteSamples, 0u) << entry.path();
  }
  // Plausibility of cornell-box.pbrt's mean luminance: more bounces add light, and since every
  // reflectance is <= 0.73, bounces 2.. add at most 0.73 / (1 - 0.73) times the first bounce's
  // reflected light (a geometric series).
  Scene scene = Scene::load(dir / "cornell-box.pbrt");
  auto meanAt = [&](int maxDepth) {
    RenderOptions options;
    options.resolution = std::array<int, 2>{24, 24};
    options.samplesPerPixel = 64;
    options.maxDepth = maxDepth;
    options.quiet = true;
    return moments(luminances(render(scene, options))).mean;
  };
  const double emitted = meanAt(0), direct = meanAt(1), full = meanAt(5);
  EXPECT_GT(direct, emitted);
  EXPECT_GT(full, direct);
  EXPECT_LT(full, direct + (direct - emitted) * 0.73 / (1 - 0.73));
  RecordProperty("cornell_mean_luminance", std::to_string(full));
}

TEST(Render, AovsRecordTheFirstHit) {
  RenderOptions options;
  options.aovs = true;
  const Image image = renderString(
      furnaceScene("Material \"diffuse\" \"rgb reflectance\" [0.5 0.5 0.5]", 5, "box"), options);
  const int albedo = image.channelIndex("albedo.G"), nz = image.channelIndex("normal.Z"),
            z = image.channelIndex("Z");
  ASSERT_GE(albedo, 0);
  ASSERT_GE(z, 0);
  EXPECT_FLOAT_EQ(image.at(8, 8, albedo), 0.5f);
  EXPECT_NEAR(image.at(8, 8, z), 4, 0.02);  // camera 5 from the centre of a unit sphere
  EXPECT_NEAR(image.at(8, 8, nz), -1, 0.01);
  EXPECT_EQ(image.at(0, 0, z), 0);  // background
}

TEST(Render, TimeLimitStopsAfterAPass) {
  RenderOptions options;
  options.samplesPerPixel = 4096;
  options.timeLimitSeconds = 1e-9;
  RenderStats stats;
  Scene scene = Scene::fromString(kMixedScene, "t.pbrt");
  options.quiet = true;
  const Image image = render(scene, options, &stats);
  EXPECT_TRUE(stats.stoppedByTimeLimit);
  EXPECT_LT(stats.samplesPerPixel, 4096);
  EXPECT_EQ(image.metadata.at(kSamplesKey), std::to_string(stats.samplesPerPixel));
}

TEST(Render, EnvironmentMapLightSamplingAndBsdfSamplingAgree) {
  const auto dir = std::filesystem::temp_directory_path() / "molten_env_render";
  std::filesystem::create_directories(dir);
  Image env(16, 16, {"R", "G", "B"});
  for (int y = 0; y < 16; ++y)
    for (int x = 0; x < 16; ++x)
      for (int c = 0; c < 3; ++c) env.at(x, y, c) = (x / 4 + y / 4) % 2 ? 2.f : 0.1f * float(c + 1);
  writeExr(env, dir / "env.exr");
  const std::string scene =
      std::string("LookAt 0 0 -5  0 0 0  0 1 0\nCamera \"perspective\" \"float fov\" 25\n") +
      "Film \"rgb\" \"integer xresolution\" 8 \"integer yresolution\" 8\n"
      "Sampler \"independent\" \"integer pixelsamples\" 32\nPixelFilter \"box\"\n"
      "WorldBegin\nRotate 40 0 1 1\nLightSource \"infinite\" \"string filename\" "
      "\"env.exr\"\nIdentity\n"
      "Material \"diffuse\" \"rgb reflectance\" [0.8 0.8 0.8]\nShape \"sphere\"\n";
  std::vector<Moments> results;
  for (LightStrategy strategy :
       {LightStrategy::LightSamplingOnly, LightStrategy::BsdfSamplingOnly, LightStrategy::Mis}) {
    std::vector<double> means;
    for (std::uint64_t seed = 1; seed <= 6; ++seed) {
      RenderOptions options;
      options.strategy = strategy;
      options.seed = seed;
      options.quiet = true;
      means.push_back(
          moments(luminances(render(Scene::fromString(scene, "t.pbrt", dir), options))).mean);
    }
    results.push_back(moments(means));
  }
  std::filesystem::remove_all(dir);
  for (std::size_t i = 0; i < results.size(); ++i)
    for (std::size_t j = i + 1; j < results.size(); ++j)
      EXPECT_NEAR(results[i].mean, results[j].mean,
                  5 * std::hypot(results[i].standardError(), results[j].standardError()))
          << i << " vs " << j;
}
