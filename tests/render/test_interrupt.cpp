// Interrupted, checkpointed and resumed renders against the uninterrupted one (determinism per
// pixel and sample index makes them equal to float round-off), resume refusals, and the up-front
// memory checks.

#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>

#include "molten/core/error.h"
#include "molten/core/interrupt.h"
#include "molten/render/renderer.h"
#include "test_fields.h"

using namespace molten::render;
using molten::Image;
using molten::kSampleCountChannel;
using molten::kSamplesKey;
using molten::mergeImages;
using molten::readExr;
using molten::writeExr;

namespace {

// 40x24 pixels = 3x2 tiles of 16; glass, a diffuse floor and an environment light.
std::string sceneText(int width = 40, int height = 24) {
  return "LookAt 0 1 -4  0 0.5 0  0 1 0\n"
         "Camera \"perspective\" \"float fov\" 50\n"
         "Film \"rgb\" \"integer xresolution\" " +
         std::to_string(width) + " \"integer yresolution\" " + std::to_string(height) +
         "\n"
         "Sampler \"paddedsobol\" \"integer pixelsamples\" 12\n"
         "WorldBegin\n"
         "LightSource \"infinite\" \"rgb L\" [0.5 0.6 0.7]\n"
         "AttributeBegin\n"
         "  Material \"dielectric\"\n"
         "  Translate 0 0.5 0\n"
         "  Shape \"sphere\" \"float radius\" 0.5\n"
         "AttributeEnd\n"
         "Shape \"trianglemesh\" \"point3 P\" [-5 0 -5  5 0 -5  5 0 5  -5 0 5]\n"
         "  \"integer indices\" [0 1 2 0 2 3]\n";
}

RenderOptions quietOptions(bool aovs = false) {
  RenderOptions o;
  o.quiet = true;
  o.aovs = aovs;
  return o;
}

// Stops after `tiles` tiles have started.
std::function<bool()> stopAfter(int tiles) {
  auto started = std::make_shared<std::atomic<int>>(0);
  return [started, tiles] { return started->fetch_add(1) >= tiles; };
}

// Largest |a - b| over the channels of `reference`, in units of the float spacing at the larger.
double maxUlps(const Image& a, const Image& reference) {
  double worst = 0;
  for (std::size_t c = 0; c < reference.channels.size(); ++c) {
    const int ca = a.channelIndex(reference.channels[c]);
    EXPECT_GE(ca, 0) << reference.channels[c];
    for (int y = 0; y < reference.height; ++y)
      for (int x = 0; x < reference.width; ++x) {
        const float va = a.at(x, y, ca), vb = reference.at(x, y, int(c));
        const float m = std::max({std::fabs(va), std::fabs(vb), 1e-6f});
        worst =
            std::max(worst, double(std::fabs(va - vb)) / double(std::nextafter(m, INFINITY) - m));
      }
  }
  return worst;
}

std::filesystem::path tempExr(const std::string& name) {
  return std::filesystem::temp_directory_path() /
         ("molten_interrupt_" + std::to_string(::getpid()) + "_" + name + ".exr");
}

TEST(Interrupt, ResumedRenderEqualsUninterrupted) {
  for (bool aovs : {false, true}) {
    const Scene scene = Scene::fromString(sceneText(), "interrupt.pbrt");
    const Image reference = render(scene, quietOptions(aovs));

    RenderOptions first = quietOptions(aovs);
    first.stopRequested = stopAfter(16);  // mid-way through the third pass (6 tiles a pass)
    RenderStats stats;
    const Image partial = render(scene, first, &stats);
    EXPECT_TRUE(stats.interrupted);
    ASSERT_GE(partial.channelIndex(kSampleCountChannel), 0);
    EXPECT_EQ(partial.metadata.at(kStatusKey), "partial");
    int fewest = 1 << 30, most = 0;
    const int n = partial.channelIndex(kSampleCountChannel);
    for (int y = 0; y < partial.height; ++y)
      for (int x = 0; x < partial.width; ++x) {
        fewest = std::min(fewest, int(partial.at(x, y, n)));
        most = std::max(most, int(partial.at(x, y, n)));
      }
    EXPECT_LT(fewest, most) << "the stop should fall inside a pass";
    EXPECT_LT(most, 12);
    EXPECT_EQ(partial.metadata.at(kSamplesKey), std::to_string(fewest));

    // Through the file, with another thread count.
    const auto file = tempExr(aovs ? "aovs" : "rgb");
    writeExr(partial, file);
    const Image read = readExr(file);
    std::filesystem::remove(file);
    RenderOptions second = quietOptions(aovs);
    second.threads = 1;
    checkResumable(read, file.string(), scene, second);
    second.resumeFrom = &read;
    RenderStats resumedStats;
    const Image resumed = render(scene, second, &resumedStats);
    EXPECT_FALSE(resumedStats.interrupted);
    EXPECT_EQ(resumed.channelIndex(kSampleCountChannel), -1);
    EXPECT_EQ(resumed.metadata.at(kStatusKey), "complete");
    EXPECT_EQ(resumed.metadata.at(kSamplesKey), "12");
    EXPECT_EQ(resumedStats.resumedSamples + resumedStats.paths, 40u * 24u * 12u);
    // The taken-over means were rounded to float once: a few ulps at most.
    EXPECT_LE(maxUlps(resumed, reference), 4.0);
  }
}

TEST(Interrupt, CheckpointsDoNotChangeTheImage) {
  const Scene scene = Scene::fromString(sceneText(), "interrupt.pbrt");
  const Image reference = render(scene, quietOptions());
  RenderOptions options = quietOptions();
  options.checkpointSeconds = 1e-9;  // a pause before every tile
  std::vector<Image> checkpoints;
  options.onCheckpoint = [&](const Image& image) { checkpoints.push_back(image); };
  RenderStats stats;
  const Image image = render(scene, options, &stats);
  EXPECT_GT(stats.checkpoints, 10);
  EXPECT_EQ(int(checkpoints.size()), stats.checkpoints);
  // The sums never pass through a float: bit for bit the same.
  EXPECT_EQ(image.pixels, reference.pixels);
  // Every checkpoint is a resumable partial image whose counts only grow.
  std::vector<float> last(std::size_t(image.width) * image.height, 0.f);
  for (const Image& c : checkpoints) {
    const int n = c.channelIndex(kSampleCountChannel);
    ASSERT_GE(n, 0);
    checkResumable(c, "checkpoint.exr", scene, quietOptions());
    for (int i = 0; i < c.width * c.height; ++i) {
      const float count = c.pixels[std::size_t(i) * c.channels.size() + n];
      EXPECT_GE(count, last[i]);
      last[i] = count;
    }
  }
  // Resuming the middle checkpoint also gives the reference.
  RenderOptions resume = quietOptions();
  resume.resumeFrom = &checkpoints[checkpoints.size() / 2];
  EXPECT_LE(maxUlps(render(scene, resume), reference), 4.0);
}

TEST(Interrupt, StopBeforeAnyTileGivesAnEmptyPartialImage) {
  const Scene scene = Scene::fromString(sceneText(), "interrupt.pbrt");
  RenderOptions options = quietOptions();
  options.stopRequested = [] { return true; };
  RenderStats stats;
  const Image partial = render(scene, options, &stats);
  EXPECT_TRUE(stats.interrupted);
  EXPECT_EQ(stats.paths, 0u);
  EXPECT_EQ(partial.metadata.at(kSamplesKey), "0");
  RenderOptions resume = quietOptions();
  resume.resumeFrom = &partial;
  EXPECT_LE(maxUlps(render(scene, resume), render(scene, quietOptions())), 0.0);
}

TEST(Interrupt, ResumeRefusesAnotherRender) {
  const Scene scene = Scene::fromString(sceneText(), "interrupt.pbrt");
  RenderOptions options = quietOptions();
  options.stopRequested = stopAfter(8);
  const Image partial = render(scene, options);
  auto refusal = [&](const Scene& s, const RenderOptions& o) -> std::string {
    try {
      checkResumable(partial, "part.exr", s, o);
    } catch (const molten::InputError& e) {
      return e.what();
    }
    return "accepted";
  };
  EXPECT_EQ(refusal(scene, quietOptions()), "accepted");
  Image foreign = partial;
  foreign.metadata.clear();
  try {
    checkResumable(foreign, "foreign.exr", scene, quietOptions());
    ADD_FAILURE() << "accepted an image without metadata";
  } catch (const molten::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("foreign.exr: cannot resume from it: it has no "
                                         "'molten:sceneHash' metadata"),
              std::string::npos)
        << e.what();
  }
  RenderOptions seed = quietOptions();
  seed.seed = 7;
  EXPECT_NE(refusal(scene, seed).find("part.exr: cannot resume"), std::string::npos);
  EXPECT_NE(refusal(scene, seed).find("molten:seed is '0' but this render's is '7'"),
            std::string::npos);
  RenderOptions spp = quietOptions();
  spp.samplesPerPixel = 16;
  EXPECT_NE(refusal(scene, spp).find("molten:samplesPerPixel"), std::string::npos);
  RenderOptions range = quietOptions();
  range.sampleRange = std::array<int, 2>{4, 12};
  EXPECT_NE(refusal(scene, range).find("sample range start"), std::string::npos);
  RenderOptions depth = quietOptions();
  depth.maxDepth = 2;
  EXPECT_NE(refusal(scene, depth).find("molten:integrator"), std::string::npos);
  RenderOptions crop = quietOptions();
  crop.cropWindow = std::array<float, 4>{0, 0.5f, 0, 1};
  EXPECT_NE(refusal(scene, crop).find("molten:cropWindow"), std::string::npos);
  RenderOptions aovs = quietOptions(true);
  EXPECT_NE(refusal(scene, aovs).find("channel list (no albedo.R)"), std::string::npos);
  const Scene wider = Scene::fromString(sceneText(48, 24), "interrupt.pbrt");
  EXPECT_NE(refusal(wider, quietOptions()).find("molten:sceneHash"), std::string::npos);
  RenderOptions resolution = quietOptions();
  resolution.resolution = std::array<int, 2>{48, 24};
  EXPECT_NE(refusal(scene, resolution)
                .find("molten:resolution is '40x24' but this render's is "
                      "'48x24'"),
            std::string::npos);
}

// The scene hash covers the files the scene reads, not only its own text: a partial render is
// refused once an included file or a mesh it names has changed.
TEST(Interrupt, ResumeRefusesChangedInputFiles) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("molten_interrupt_inputs_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  auto write = [&](const std::string& name, const std::string& text) {
    std::ofstream(dir / name) << text;
  };
  const std::string world = sceneText().substr(sceneText().find("LightSource"));
  const std::string floor = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                            "property float y\nproperty float z\nelement face 1\n"
                            "property list uchar int vertex_indices\nend_header\n";
  write("main.pbrt", sceneText().substr(0, sceneText().find("LightSource")) +
                         "Include \"world.pbrt\"\nShape \"plymesh\" \"string filename\" "
                         "\"floor.ply\"\n");
  write("world.pbrt", world);
  write("floor.ply", floor + "-5 0 -5\n5 0 -5\n5 0 5\n3 0 1 2\n");
  RenderOptions options = quietOptions();
  options.stopRequested = stopAfter(2);
  const Image partial = render(Scene::load(dir / "main.pbrt"), options);
  auto refusal = [&] {
    try {
      checkResumable(partial, "part.exr", Scene::load(dir / "main.pbrt"), quietOptions());
    } catch (const molten::InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_EQ(refusal(), "accepted");
  write("world.pbrt", world + "Shape \"sphere\" \"float radius\" 0.1\n");
  EXPECT_NE(refusal().find("molten:sceneHash"), std::string::npos);
  write("world.pbrt", world);
  EXPECT_EQ(refusal(), "accepted");
  write("floor.ply", floor + "-5 0 -5\n5 0 -5\n5 0 6\n3 0 1 2\n");
  EXPECT_NE(refusal().find("molten:sceneHash"), std::string::npos);
  std::filesystem::remove_all(dir);
}

TEST(Interrupt, MergeWeighsPartialImagesPerPixel) {
  Image a(2, 1, {"R", "G", "B", "A", kSampleCountChannel}), b(2, 1, {"R", "G", "B", "A"});
  a.metadata[kSamplesKey] = "0";
  b.metadata[kSamplesKey] = "3";
  for (int c = 0; c < 4; ++c) {
    a.at(0, 0, c) = 1, a.at(1, 0, c) = 5;
    b.at(0, 0, c) = 3, b.at(1, 0, c) = 3;
  }
  a.at(0, 0, 4) = 1, a.at(1, 0, 4) = 0;  // pixel 1 has no samples in a
  const Image m = mergeImages({a, b});
  EXPECT_FLOAT_EQ(m.at(0, 0, 0), (1 * 1 + 3 * 3) / 4.f);
  EXPECT_FLOAT_EQ(m.at(1, 0, 0), 3.f);
  EXPECT_FLOAT_EQ(m.at(0, 0, m.channelIndex(kSampleCountChannel)), 4.f);
  EXPECT_EQ(m.metadata.at(kSamplesKey), "3");
}

TEST(MemoryLimit, HugeFilmIsRefusedBeforeAllocating) {
  const Scene scene = Scene::fromString(sceneText(), "interrupt.pbrt");
  RenderOptions options = quietOptions();
  options.resolution = std::array<int, 2>{100000, 100000};
  options.maxMemoryBytes = std::uint64_t(64) << 30;
  try {
    render(scene, options);
    FAIL() << "not refused";
  } catch (const molten::InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("the film of 100000x100000 pixels"), std::string::npos) << m;
    EXPECT_NE(m.find("about 969 GiB"), std::string::npos) << m;
    EXPECT_NE(m.find("more than the memory limit of 64 GiB"), std::string::npos) << m;
  }
}

TEST(MemoryLimit, GeometryIsRefusedWhileLoading) {
  SceneLoadOptions load;
  load.maxMemoryBytes = 400;  // the floor's 4 vertices and 2 triangles need about 500 bytes
  try {
    Scene::fromString(sceneText(), "interrupt.pbrt", ".", load);
    FAIL() << "not refused";
  } catch (const molten::InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("interrupt.pbrt:12:1"), std::string::npos) << m;
    EXPECT_NE(m.find("geometry 512 B"), std::string::npos) << m;
  }
  load.maxMemoryBytes = 1 << 20;
  const Scene scene = Scene::fromString(sceneText(), "interrupt.pbrt", ".", load);
  EXPECT_DOUBLE_EQ(scene.summary().geometryBytes, 4 * 48 + 2 * 160);
}

// Set-up (parsing with its mesh and grid, hashing, BVH, the per-face power estimate, the light
// sampler) stops at whichever poll sees the request, and never leaves the light cache behind.
TEST(Interrupt, SetUpStopsAtEveryPollWithoutWritingTheLightCache) {
  const std::filesystem::path field =
      test::fieldFile("interrupt_uniform", [](double, double, double) { return 1.f; });
  const std::string text =
      sceneText().substr(0, sceneText().find("WorldBegin")) +
      "WorldBegin\nAttributeBegin\n  Material \"dielectric\"\n"
      "  AreaLightSource \"volume\" \"string filename\" \"" + field.string() +
      "\" \"integer powersamples\" 16\n"
      "  Shape \"plymesh\" \"string filename\" \"" MOLTEN_SOURCE_DIR "/data/meshes/snail_10k.ply\"\n"
      "AttributeEnd\n";
  const std::filesystem::path cache = tempExr("setup_cache");
  std::filesystem::remove(cache);
  std::set<std::string> stages;
  int polls = 0;
  for (;; ++polls) {
    ASSERT_LT(polls, 1000) << "set-up never finished";
    SceneLoadOptions load;
    load.quiet = true;
    load.warn = [](const std::string&) {};
    load.lightCache = cache;
    auto calls = std::make_shared<std::atomic<int>>(0);
    load.stopRequested = [calls, polls] { return calls->fetch_add(1) >= polls; };
    try {
      Scene::fromString(text, "setup.pbrt", ".", load);
      break;
    } catch (const molten::Interrupted& e) {
      stages.insert(e.what());
      // Only a finished estimate is kept (the light sampler is built after it).
      if (std::string(e.what()) != "while building the light sampler") {
        ASSERT_FALSE(std::filesystem::exists(cache)) << "written although stopped " << e.what();
      }
      std::filesystem::remove(cache);
    }
  }
  EXPECT_TRUE(std::filesystem::exists(cache)) << "not written by the uninterrupted set-up";
  for (const char* stage :
       {"while loading the scene", "while hashing the scene's input files",
        "while building the BVH", "while estimating the per-face light power",
        "while building the light sampler"})
    EXPECT_EQ(stages.count(stage), 1u) << stage << " was never seen in " << polls << " polls";
  // 9772 faces at 16 samples: 1024 faces a chunk, so the estimate was polled 10 times.
  EXPECT_GT(polls, 10);
  std::filesystem::remove(cache);
}

}  // namespace
