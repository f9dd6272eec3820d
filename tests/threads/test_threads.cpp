// The renderer's multithreaded work (per-face power estimation, the light BVH build, tiles
// rendered in parallel, the emission field read from many threads) gives the same result on one
// thread and on several. In the `tsan` preset these tests run under ThreadSanitizer against a
// oneTBB built with it (scripts/build-tsan-tbb.sh), so a data race fails them too.

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <filesystem>
#include <numeric>
#include <string>

#include "molten/render/renderer.h"
#include "test_fields.h"
#include "test_scenes.h"

using namespace molten;
using namespace molten::render;

namespace {

// An emission field that varies in every direction, so that each face of the glass sphere gets
// a different power and a wrong hand-over between threads shows in the image.
std::filesystem::path fieldPath() {
  return test::fieldFile("ramp", [](double x, double y, double z) {
    return float(2 + 0.2 * (x + 2 * y + 3 * z));  // 0.2 .. 3.8 over the grid
  });
}

// A VolumeLight glass sphere (a triangle mesh, so one light per face) over a diffuse floor with
// a small area light, sampled by the light BVH.
std::string sceneText() {
  return "LookAt 0 1 -4  0 0 0  0 1 0\nCamera \"perspective\" \"float fov\" 40\n"
         "Film \"rgb\" \"integer xresolution\" 24 \"integer yresolution\" 16\n"
         "Sampler \"paddedsobol\" \"integer pixelsamples\" 4\n"
         "Integrator \"path\" \"integer maxdepth\" 5 \"string lightsampler\" \"bvh\"\n"
         "WorldBegin\n"
         "AttributeBegin\n  Material \"diffuse\"\n"
         "  Shape \"bilinearmesh\" \"point3 P\" [-4 -1 -4  4 -1 -4  -4 -1 4  4 -1 4]\n"
         "AttributeEnd\n"
         "AttributeBegin\n  Translate 1.5 1.5 0\n  AreaLightSource \"diffuse\" \"rgb L\" [2 2 2]\n"
         "  Shape \"sphere\" \"float radius\" 0.2\nAttributeEnd\n"
         "AttributeBegin\n  Material \"dielectric\" \"float eta\" 1.5\n"
         "  AreaLightSource \"volume\" \"string filename\" \"" +
         fieldPath().string() +
         "\" \"integer powersamples\" 16\n  " +
         test::sphereMesh(0, 0, 0, 1, 8, 12) + "AttributeEnd\n";
}

// The scene set up (face powers, light BVH) and rendered with at most `threads` TBB threads.
Image renderWith(int threads) {
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
  const Scene scene = Scene::fromString(sceneText(), "threads.pbrt");
  RenderOptions options;
  options.threads = threads;
  options.quiet = true;
  return molten::render::render(scene, options);
}

TEST(Threads, VolumeLightSceneIsTheSameOnOneAndFourThreads) {
  const Image one = renderWith(1), four = renderWith(4);
  ASSERT_EQ(one.pixels.size(), four.pixels.size());
  EXPECT_EQ(one.pixels, four.pixels);
  EXPECT_GT(std::accumulate(one.pixels.begin(), one.pixels.end(), 0.0), 0.0);
}

}  // namespace
