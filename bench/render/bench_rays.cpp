// Bare Embree throughput on a scene's own BVH: incoherent rays (origins uniform in the scene's
// bounds, directions uniform on the sphere) traced with rtcIntersect1, in parallel, then the
// renderer on the same scene in the same process, and the ratio of the two ray rates.
//   molten-bench-render scene.pbrt [--spp N] [--resolution W H] [--nthreads T]

#include <embree3/rtcore.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <atomic>
#include <chrono>
#include <cstdio>

#include "molten/core/cli.h"
#include "molten/render/renderer.h"
#include "sampler.h"
#include "scene_data.h"

using namespace molten::render;

int main(int argc, char** argv) {
  CLI::App app{"Bare rtcIntersect1 throughput vs. molten-render's rays/s on the same scene",
               "molten-bench-render"};
  std::string sceneFile;
  int spp = 16, threads = 0;
  std::vector<int> resolution;
  long long bareRays = 4'000'000;
  app.add_option("scene", sceneFile, "pbrt-v4 scene")->required()->check(CLI::ExistingFile);
  app.add_option("--spp", spp, "samples per pixel for the render");
  app.add_option("--resolution", resolution, "override the film resolution W H")->expected(2);
  app.add_option("--nthreads", threads, "threads (default: all)");
  app.add_option("--bare-rays", bareRays, "number of bare rays to trace");
  return molten::runTool(app, argc, argv, [&] {
    Scene scene = Scene::load(sceneFile);
    const SceneData& data = scene.data();
    const auto rtcScene = static_cast<RTCScene>(data.accel->embreeScene());
    const Bounds3f b = data.accel->bounds();
    tbb::task_arena arena(threads > 0 ? threads : tbb::task_arena::automatic);
    const int usedThreads = arena.max_concurrency();

    std::atomic<long long> hits{0};
    const auto start = std::chrono::steady_clock::now();
    arena.execute([&] {
      tbb::parallel_for(tbb::blocked_range<long long>(0, bareRays, 4096), [&](const auto& r) {
        long long localHits = 0;
        for (long long i = r.begin(); i != r.end(); ++i) {
          const std::uint64_t h = mixBits(std::uint64_t(i) * 0x9e3779b97f4a7c15ull + 1);
          const std::uint64_t h2 = mixBits(h);
          const float u[5] = {bitsToFloat(std::uint32_t(h)), bitsToFloat(std::uint32_t(h >> 32)),
                              bitsToFloat(std::uint32_t(h2)), bitsToFloat(std::uint32_t(h2 >> 32)),
                              bitsToFloat(std::uint32_t(mixBits(h2)))};
          const molten::Vec3f d = sampleUniformSphere({u[3], u[4]});
          RTCIntersectContext context;
          rtcInitIntersectContext(&context);
          RTCRayHit rh{};
          rh.ray.org_x = b.lo.x + u[0] * (b.hi.x - b.lo.x);
          rh.ray.org_y = b.lo.y + u[1] * (b.hi.y - b.lo.y);
          rh.ray.org_z = b.lo.z + u[2] * (b.hi.z - b.lo.z);
          rh.ray.dir_x = d.x;
          rh.ray.dir_y = d.y;
          rh.ray.dir_z = d.z;
          rh.ray.tfar = std::numeric_limits<float>::infinity();
          rh.ray.mask = 0xffffffff;
          rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
          rtcIntersect1(rtcScene, &context, &rh);
          localHits += rh.hit.geomID != RTC_INVALID_GEOMETRY_ID;
        }
        hits += localHits;
      });
    });
    const double bareSeconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const double bareRate = double(bareRays) / bareSeconds;

    RenderOptions options;
    options.samplesPerPixel = spp;
    options.threads = usedThreads;
    options.quiet = true;
    if (!resolution.empty()) options.resolution = std::array<int, 2>{resolution[0], resolution[1]};
    RenderStats stats;
    render(scene, options, &stats);
    const double renderRate = double(stats.rays()) / stats.renderSeconds;
    std::printf(
        "{\"scene\": \"%s\", \"threads\": %d, \"triangles\": %zu,\n"
        " \"bare_rays\": %lld, \"bare_hit_fraction\": %.3f, \"bare_mrays_per_s\": %.3f,\n"
        " \"render_paths\": %llu, \"render_rays\": %llu, \"render_seconds\": %.3f,\n"
        " \"render_mpaths_per_s\": %.3f, \"render_mrays_per_s\": %.3f, \"ratio\": %.3f}\n",
        sceneFile.c_str(), usedThreads, scene.summary().triangles, bareRays,
        double(hits) / double(bareRays), bareRate / 1e6, (unsigned long long)stats.paths,
        (unsigned long long)stats.rays(), stats.renderSeconds,
        double(stats.paths) / stats.renderSeconds / 1e6, renderRate / 1e6, renderRate / bareRate);
  });
}
