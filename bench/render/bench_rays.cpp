// Bare Embree throughput on a scene's own BVH against the renderer's rays/s, in one process.
// Two incoherent bare ray sets, prepared before timing and traced with rtcIntersect1 in
// parallel: "uniform" (origins uniform in the scene's bounds, directions uniform on the sphere)
// and "bounce" (from the first hits of camera rays, cosine-distributed about the surface
// normal, as the renderer's diffuse bounces are). Then the scene is rendered and the renderer's
// rays/s (camera, bounce and shadow rays) is divided by each bare rate.
//   molten-bench-render scene.pbrt [--spp N] [--resolution W H] [--nthreads T]

#include <embree3/rtcore.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <atomic>
#include <chrono>
#include <cstdio>

#include "camera.h"
#include "molten/cli/run_tool.h"
#include "molten/render/renderer.h"
#include "sampler.h"
#include "scene_data.h"

using namespace molten::render;
using molten::Vec3f;

namespace {

struct BareRay {
  Vec3f o, d;
};

float uniformFloat(std::uint64_t& state) { return bitsToFloat(std::uint32_t(mixBits(++state) >> 16)); }

std::vector<BareRay> uniformRays(const Bounds3f& b, std::size_t count) {
  std::vector<BareRay> rays(count);
  std::uint64_t state = 1;
  for (BareRay& r : rays) {
    const float ux = uniformFloat(state), uy = uniformFloat(state), uz = uniformFloat(state);
    r.o = {b.lo.x + ux * (b.hi.x - b.lo.x), b.lo.y + uy * (b.hi.y - b.lo.y),
           b.lo.z + uz * (b.hi.z - b.lo.z)};
    const float u0 = uniformFloat(state), u1 = uniformFloat(state);
    r.d = sampleUniformSphere({u0, u1});
  }
  return rays;
}

std::vector<BareRay> bounceRays(const SceneData& data, int xRes, int yRes, std::size_t count) {
  const PerspectiveCamera camera(data.camera, xRes, yRes);
  std::vector<BareRay> rays;
  std::uint64_t state = 7;
  for (std::size_t attempts = 0; rays.size() < count && attempts < 20 * count; ++attempts) {
    const float px = uniformFloat(state) * float(xRes), py = uniformFloat(state) * float(yRes);
    Vec3f o, d;
    camera.generateRay({px, py}, {0.5f, 0.5f}, &o, &d);
    RayHit hit;
    if (!data.accel->intersect(o, d, std::numeric_limits<float>::infinity(), &hit)) continue;
    const SurfaceInteraction si = data.accel->interaction(hit, o, d, false);
    const Vec3f n = faceForward(si.n, -d);
    const float u0 = uniformFloat(state), u1 = uniformFloat(state);
    const Vec3f wi = Frame::fromZ(n).fromLocal(sampleCosineHemisphere({u0, u1}));
    rays.push_back({si.spawnOrigin(wi), wi});
  }
  return rays;
}

// Traces the rays with bare rtcIntersect1; returns {rays per second, fraction that hit}.
std::pair<double, double> traceBare(RTCScene scene, const std::vector<BareRay>& rays,
                                    tbb::task_arena& arena) {
  std::atomic<long long> hits{0};
  const auto start = std::chrono::steady_clock::now();
  arena.execute([&] {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, rays.size(), 4096), [&](const auto& r) {
      long long localHits = 0;
      for (std::size_t i = r.begin(); i != r.end(); ++i) {
        RTCIntersectContext context;
        rtcInitIntersectContext(&context);
        RTCRayHit rh{};
        rh.ray.org_x = rays[i].o.x;
        rh.ray.org_y = rays[i].o.y;
        rh.ray.org_z = rays[i].o.z;
        rh.ray.dir_x = rays[i].d.x;
        rh.ray.dir_y = rays[i].d.y;
        rh.ray.dir_z = rays[i].d.z;
        rh.ray.tfar = std::numeric_limits<float>::infinity();
        rh.ray.mask = 0xffffffff;
        rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
        rtcIntersect1(scene, &context, &rh);
        localHits += rh.hit.geomID != RTC_INVALID_GEOMETRY_ID;
      }
      hits += localHits;
    });
  });
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return {double(rays.size()) / seconds, double(hits) / double(rays.size())};
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Bare rtcIntersect1 throughput vs. molten-render's rays/s on the same scene",
               "molten-bench-render"};
  std::string sceneFile;
  int spp = 16, threads = 0;
  std::vector<int> resolution;
  std::size_t bareRays = 2'000'000;
  app.add_option("scene", sceneFile, "pbrt-v4 scene")->required()->check(CLI::ExistingFile);
  app.add_option("--spp", spp, "samples per pixel for the render");
  app.add_option("--resolution", resolution, "override the film resolution W H")->expected(2);
  app.add_option("--nthreads", threads, "threads (default: all)");
  app.add_option("--bare-rays", bareRays, "number of rays in each bare ray set");
  int repeat = 3;
  app.add_option("--repeat", repeat,
                 "alternate bare tracing and rendering this many times; report the best of each "
                 "(the machine may be shared)");
  return molten::runTool(app, argc, argv, [&] {
    Scene scene = Scene::load(sceneFile);
    const SceneData& data = scene.data();
    const auto rtcScene = static_cast<RTCScene>(data.accel->embreeScene());
    tbb::task_arena arena(threads > 0 ? threads : tbb::task_arena::automatic);
    const int usedThreads = arena.max_concurrency();
    const int xRes = resolution.empty() ? data.film.xResolution : resolution[0];
    const int yRes = resolution.empty() ? data.film.yResolution : resolution[1];

    const std::vector<BareRay> uniformSet = uniformRays(data.accel->bounds(), bareRays);
    const std::vector<BareRay> bounceSet = bounceRays(data, xRes, yRes, bareRays);
    RenderOptions options;
    options.samplesPerPixel = spp;
    options.threads = usedThreads;
    options.quiet = true;
    options.resolution = std::array<int, 2>{xRes, yRes};
    std::pair<double, double> uniform{0, 0}, bounce{0, 0};
    RenderStats stats;
    double renderRate = 0;
    for (int k = 0; k < repeat; ++k) {
      uniform = std::max(uniform, traceBare(rtcScene, uniformSet, arena));
      bounce = std::max(bounce, traceBare(rtcScene, bounceSet, arena));
      RenderStats s;
      render(scene, options, &s);
      const double rate = double(s.rays()) / s.renderSeconds;
      if (rate > renderRate) {
        renderRate = rate;
        stats = s;
      }
    }
    std::printf(
        "{\"scene\": \"%s\", \"threads\": %d, \"triangles\": %zu,\n"
        " \"bare_uniform_mrays_per_s\": %.3f, \"bare_uniform_hit_fraction\": %.3f,\n"
        " \"bare_bounce_mrays_per_s\": %.3f, \"bare_bounce_hit_fraction\": %.3f,\n"
        " \"render_paths\": %llu, \"render_rays\": %llu, \"render_seconds\": %.3f,\n"
        " \"render_mpaths_per_s\": %.3f, \"render_mrays_per_s\": %.3f,\n"
        " \"ratio_to_uniform\": %.3f, \"ratio_to_bounce\": %.3f}\n",
        sceneFile.c_str(), usedThreads, scene.summary().triangles, uniform.first / 1e6,
        uniform.second, bounce.first / 1e6, bounce.second, (unsigned long long)stats.paths,
        (unsigned long long)stats.rays(), stats.renderSeconds,
        double(stats.paths) / stats.renderSeconds / 1e6, renderRate / 1e6,
        renderRate / uniform.first, renderRate / bounce.first);
  });
}
