#include "molten/render/renderer.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <ctime>
#include <sstream>

#include "camera.h"
#include "molten/core/error.h"
#include "molten/core/progress.h"
#include "path_integrator.h"

#ifndef MOLTEN_VERSION
#define MOLTEN_VERSION "unknown"
#endif

namespace molten::render {
namespace {

constexpr int kTileSize = 16;

struct PixelAccumulator {
  double rgb[3] = {0, 0, 0};
  double albedo[3] = {0, 0, 0}, normal[3] = {0, 0, 0}, depth = 0;
};

std::string describe(const std::array<float, 4>& a) {
  std::ostringstream s;
  s << a[0] << " " << a[1] << " " << a[2] << " " << a[3];
  return s.str();
}

const char* strategyName(LightStrategy s) {
  switch (s) {
    case LightStrategy::Mis:
      return "mis";
    case LightStrategy::LightSamplingOnly:
      return "lights";
    case LightStrategy::BsdfSamplingOnly:
      return "bsdf";
  }
  return "?";
}

}  // namespace

Image render(const Scene& scene, const RenderOptions& options, RenderStats* statsOut) {
  const SceneData& data = scene.data();
  const int xRes = options.resolution ? (*options.resolution)[0] : data.film.xResolution;
  const int yRes = options.resolution ? (*options.resolution)[1] : data.film.yResolution;
  const std::array<float, 4> crop = options.cropWindow.value_or(data.film.cropWindow);
  const int px0 = int(std::ceil(xRes * crop[0])), px1 = int(std::ceil(xRes * crop[1]));
  const int py0 = int(std::ceil(yRes * crop[2])), py1 = int(std::ceil(yRes * crop[3]));
  if (px1 <= px0 || py1 <= py0) throw UsageError("the crop window contains no pixels");
  const int width = px1 - px0, height = py1 - py0;

  const int spp = options.samplesPerPixel.value_or(data.sampler.samplesPerPixel);
  if (spp <= 0) throw UsageError("samples per pixel must be positive");
  std::array<int, 2> range = options.sampleRange.value_or(std::array<int, 2>{0, spp});
  if (range[0] < 0 || range[1] > spp || range[0] >= range[1])
    throw UsageError("the sample range " + std::to_string(range[0]) + ":" +
                     std::to_string(range[1]) + " must satisfy 0 <= A < B <= spp (" +
                     std::to_string(spp) + ")");
  const std::uint64_t seed = options.seed.value_or(data.sampler.seed);
  const int maxDepth = options.maxDepth.value_or(data.integrator.maxDepth);

  const PerspectiveCamera camera(data.camera, xRes, yRes);
  const FilterSampler filter(data.filter);
  const PathIntegrator integrator(data, maxDepth, options.strategy);
  std::vector<PixelAccumulator> accum(std::size_t(width) * height);

  const int tilesX = (width + kTileSize - 1) / kTileSize,
            tilesY = (height + kTileSize - 1) / kTileSize;
  std::atomic<std::uint64_t> cameraRays{0}, bounceRays{0}, shadowRays{0}, nonFinite{0};
  auto interiorEscapes = [&] {
    std::uint64_t n = 0;
    for (const auto& volume : data.volumes) n += volume->escapes();
    return n;
  };
  const std::uint64_t escapesBefore = interiorEscapes();
  Progress progress("render", std::uint64_t(width) * height * std::uint64_t(range[1] - range[0]),
                    "Msamples", 1e6, options.quiet);
  tbb::task_arena arena(options.threads > 0 ? options.threads : tbb::task_arena::automatic);

  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  const std::clock_t cpuStart = std::clock();  // process CPU time, all threads
  int done = range[0];
  bool stoppedByTimeLimit = false;
  while (done < range[1]) {
    // Passes grow so that the time limit and the progress bar stay responsive on small scenes.
    const int pass =
        std::min(range[1] - done, std::max(1, std::min(16, (done - range[0]) / 2 + 1)));
    const int sampleBegin = done, sampleEnd = done + pass;
    arena.execute([&] {
      tbb::parallel_for(
          tbb::blocked_range<int>(0, tilesX * tilesY, 1), [&](const tbb::blocked_range<int>& r) {
            PixelSampler sampler(data.sampler.kind, std::uint32_t(spp), seed);
            RayCounters rays;
            std::uint64_t bad = 0;
            for (int tile = r.begin(); tile != r.end(); ++tile) {
              const int tx = tile % tilesX, ty = tile / tilesX;
              for (int y = ty * kTileSize; y < std::min(height, (ty + 1) * kTileSize); ++y)
                for (int x = tx * kTileSize; x < std::min(width, (tx + 1) * kTileSize); ++x) {
                  PixelAccumulator& a = accum[std::size_t(y) * width + x];
                  const int pxX = px0 + x, pxY = py0 + y;
                  for (int s = sampleBegin; s < sampleEnd; ++s) {
                    sampler.startPixelSample(pxX, pxY, std::uint32_t(s));
                    const Vec2f offset = filter.sample(sampler.get2D());
                    const Vec2f pFilm{float(pxX) + 0.5f + offset.x, float(pxY) + 0.5f + offset.y};
                    Vec2f uLens{};
                    if (camera.hasLens())
                      uLens = sampler.get2D();
                    else
                      sampler.skip2D();
                    Vec3f o, d;
                    camera.generateRay(pFilm, uLens, &o, &d);
                    ++rays.camera;
                    FirstHit first;
                    Rgb L = integrator.Li(o, d, sampler, rays, options.aovs ? &first : nullptr);
                    if (!std::isfinite(L.r) || !std::isfinite(L.g) || !std::isfinite(L.b)) {
                      ++bad;
                      L = Rgb();
                    }
                    a.rgb[0] += L.r;
                    a.rgb[1] += L.g;
                    a.rgb[2] += L.b;
                    if (first.valid) {
                      a.albedo[0] += first.albedo.r, a.albedo[1] += first.albedo.g,
                          a.albedo[2] += first.albedo.b;
                      a.normal[0] += first.normal.x, a.normal[1] += first.normal.y,
                          a.normal[2] += first.normal.z;
                      a.depth += first.depth;
                    }
                  }
                }
              const int tileWidth = std::min(width, (tx + 1) * kTileSize) - tx * kTileSize;
              const int tileHeight = std::min(height, (ty + 1) * kTileSize) - ty * kTileSize;
              progress.add(std::uint64_t(sampleEnd - sampleBegin) *
                           std::uint64_t(tileWidth * tileHeight));
            }
            cameraRays += rays.camera;
            bounceRays += rays.bounce;
            shadowRays += rays.shadow;
            nonFinite += bad;
          });
    });
    done = sampleEnd;
    const double elapsed = std::chrono::duration<double>(Clock::now() - start).count();
    if (options.timeLimitSeconds > 0 && elapsed > options.timeLimitSeconds && done < range[1]) {
      stoppedByTimeLimit = true;
      break;
    }
  }
  progress.finish();
  const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
  const double cpuSeconds = double(std::clock() - cpuStart) / CLOCKS_PER_SEC;
  const int samples = done - range[0];

  std::vector<std::string> channels{"R", "G", "B", "A"};
  if (options.aovs)
    channels.insert(channels.end(),
                    {"albedo.R", "albedo.G", "albedo.B", "normal.X", "normal.Y", "normal.Z", "Z"});
  Image image(width, height, channels);
  image.fullWidth = xRes;
  image.fullHeight = yRes;
  image.x0 = px0;
  image.y0 = py0;
  const double inv = 1.0 / samples;
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) {
      const PixelAccumulator& a = accum[std::size_t(y) * width + x];
      for (int c = 0; c < 3; ++c) image.at(x, y, c) = float(a.rgb[c] * inv);
      image.at(x, y, 3) = 1;
      if (options.aovs) {
        for (int c = 0; c < 3; ++c) {
          image.at(x, y, 4 + c) = float(a.albedo[c] * inv);
          image.at(x, y, 7 + c) = float(a.normal[c] * inv);
        }
        image.at(x, y, 10) = float(a.depth * inv);
      }
    }

  auto& m = image.metadata;
  m["molten:scene"] = data.sourceName;
  m[kSamplesKey] = std::to_string(samples);
  m["molten:sampleRange"] = std::to_string(range[0]) + ":" + std::to_string(done);
  m["molten:samplesPerPixel"] = std::to_string(spp);
  m["molten:seed"] = std::to_string(seed);
  m["molten:sampler"] = data.sampler.name;
  m["molten:integrator"] = "path maxdepth=" + std::to_string(maxDepth) +
                           " lightsampler=" + data.integrator.lightSampler +
                           " strategy=" + strategyName(options.strategy);
  m["molten:filter"] = data.filter.kind == FilterKind::Box ? "box" : "gaussian";
  m["molten:cropWindow"] = describe(crop);
  m["molten:renderSeconds"] = std::to_string(seconds);
  m["molten:version"] = MOLTEN_VERSION;

  if (statsOut) {
    statsOut->renderSeconds = seconds;
    statsOut->renderCpuSeconds = cpuSeconds;
    statsOut->samplesPerPixel = samples;
    statsOut->sampleRange = {range[0], done};
    statsOut->cameraRays = cameraRays;
    statsOut->bounceRays = bounceRays;
    statsOut->shadowRays = shadowRays;
    statsOut->paths = std::uint64_t(width) * height * std::uint64_t(samples);
    statsOut->nonFiniteSamples = nonFinite;
    statsOut->interiorEscapes = interiorEscapes() - escapesBefore;
    statsOut->stoppedByTimeLimit = stoppedByTimeLimit;
  }
  return image;
}

}  // namespace molten::render
