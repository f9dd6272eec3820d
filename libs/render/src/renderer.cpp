#include "molten/render/renderer.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <sstream>

#include "camera.h"
#include "molten/core/error.h"
#include "molten/core/progress.h"
#include "path_integrator.h"
#include "scene_data.h"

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

std::string describeRange(int a, int b) { return std::to_string(a) + ":" + std::to_string(b); }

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

// What render() derives from the scene and the options before it renders.
struct FilmLayout {
  int xRes = 0, yRes = 0, px0 = 0, py0 = 0, width = 0, height = 0;
  std::array<float, 4> crop{};
  int spp = 0;
  std::array<int, 2> range{};
  std::uint64_t seed = 0;
  int maxDepth = 0;
  std::vector<std::string> channels;  // without the sample count
  // Metadata that must be equal for a partial image to be resumable, in the order checked.
  std::vector<std::pair<std::string, std::string>> identity;
};

FilmLayout frameOf(const SceneData& data, const RenderOptions& options) {
  FilmLayout f;
  f.xRes = options.resolution ? (*options.resolution)[0] : data.film.xResolution;
  f.yRes = options.resolution ? (*options.resolution)[1] : data.film.yResolution;
  f.crop = options.cropWindow.value_or(data.film.cropWindow);
  f.px0 = int(std::ceil(f.xRes * f.crop[0]));
  f.py0 = int(std::ceil(f.yRes * f.crop[2]));
  const int px1 = int(std::ceil(f.xRes * f.crop[1])), py1 = int(std::ceil(f.yRes * f.crop[3]));
  if (px1 <= f.px0 || py1 <= f.py0) throw UsageError("the crop window contains no pixels");
  f.width = px1 - f.px0;
  f.height = py1 - f.py0;
  f.spp = options.samplesPerPixel.value_or(data.sampler.samplesPerPixel);
  if (f.spp <= 0) throw UsageError("samples per pixel must be positive");
  f.range = options.sampleRange.value_or(std::array<int, 2>{0, f.spp});
  if (f.range[0] < 0 || f.range[1] > f.spp || f.range[0] >= f.range[1])
    throw UsageError("the sample range " + describeRange(f.range[0], f.range[1]) +
                     " must satisfy 0 <= A < B <= spp (" + std::to_string(f.spp) + ")");
  f.seed = options.seed.value_or(data.sampler.seed);
  f.maxDepth = options.maxDepth.value_or(data.integrator.maxDepth);
  f.channels = {"R", "G", "B", "A"};
  if (options.aovs)
    f.channels.insert(f.channels.end(), {"albedo.R", "albedo.G", "albedo.B", "normal.X", "normal.Y",
                                         "normal.Z", "Z"});
  char hash[24];
  std::snprintf(hash, sizeof hash, "%016llx", (unsigned long long)data.sourceHash);
  f.identity = {
      {"molten:sceneHash", hash},
      {"molten:resolution", std::to_string(f.xRes) + "x" + std::to_string(f.yRes)},
      {"molten:cropWindow", describe(f.crop)},
      {"molten:samplesPerPixel", std::to_string(f.spp)},
      {"molten:seed", std::to_string(f.seed)},
      {"molten:sampler", data.sampler.name},
      {"molten:integrator", "path maxdepth=" + std::to_string(f.maxDepth) +
                                " lightsampler=" + data.integrator.lightSampler +
                                " strategy=" + strategyName(options.strategy)},
      {"molten:filter", data.filter.kind == FilterKind::Box ? "box" : "gaussian"},
      {"molten:version", MOLTEN_VERSION},
  };
  return f;
}

// Film buffers: the accumulators, the sample counts, the output image and an image to resume.
double filmBytes(const FilmLayout& f, bool resuming) {
  const double pixels = double(f.width) * double(f.height);
  const double imageBytes = (double(f.channels.size()) + 1) * sizeof(float);
  return pixels * (sizeof(PixelAccumulator) + sizeof(int) + imageBytes * (resuming ? 2 : 1));
}

bool parseRange(const std::string& text, std::array<int, 2>& range) {
  char extra = 0;
  return std::sscanf(text.c_str(), "%d:%d%c", &range[0], &range[1], &extra) == 2;
}

// The image of the accumulated sums, means over each pixel's count of samples, with metadata.
Image filmImage(const FilmLayout& f, const std::vector<PixelAccumulator>& accum,
                const std::vector<int>& counts, bool aovs, const std::string& sceneName,
                double seconds) {
  const int minCount = *std::min_element(counts.begin(), counts.end());
  const bool partial = minCount < f.range[1];
  std::vector<std::string> channels = f.channels;
  if (partial) channels.push_back(kSampleCountChannel);
  Image image(f.width, f.height, channels);
  image.fullWidth = f.xRes;
  image.fullHeight = f.yRes;
  image.x0 = f.px0;
  image.y0 = f.py0;
  for (int y = 0; y < f.height; ++y)
    for (int x = 0; x < f.width; ++x) {
      const std::size_t i = std::size_t(y) * f.width + x;
      const PixelAccumulator& a = accum[i];
      const int n = counts[i] - f.range[0];
      const double inv = n > 0 ? 1.0 / n : 0.0;
      for (int c = 0; c < 3; ++c) image.at(x, y, c) = float(a.rgb[c] * inv);
      image.at(x, y, 3) = 1;
      if (aovs) {
        for (int c = 0; c < 3; ++c) {
          image.at(x, y, 4 + c) = float(a.albedo[c] * inv);
          image.at(x, y, 7 + c) = float(a.normal[c] * inv);
        }
        image.at(x, y, 10) = float(a.depth * inv);
      }
      if (partial) image.at(x, y, int(channels.size()) - 1) = float(n);
    }
  auto& m = image.metadata;
  for (const auto& [key, value] : f.identity) m[key] = value;
  m["molten:scene"] = sceneName;
  m[kSamplesKey] = std::to_string(minCount - f.range[0]);
  m[kSampleRangeKey] = describeRange(f.range[0], minCount);
  m[kRequestedRangeKey] = describeRange(f.range[0], f.range[1]);
  m[kStatusKey] = partial ? "partial" : "complete";
  m["molten:renderSeconds"] = std::to_string(seconds);
  return image;
}

// Takes over the samples of a partial image (checked by checkResumable): sums = mean x count.
std::uint64_t takeOver(const Image& partial, const FilmLayout& f,
                       std::vector<PixelAccumulator>& accum, std::vector<int>& counts) {
  if (partial.width != f.width || partial.height != f.height)
    throw UsageError("the image to resume does not match the render (see checkResumable)");
  const int countChannel = partial.channelIndex(kSampleCountChannel);
  const int uniform = std::atoi(partial.metadata.at(kSamplesKey).c_str());
  std::vector<int> index;
  for (const std::string& c : f.channels) index.push_back(partial.channelIndex(c));
  std::uint64_t taken = 0;
  for (int y = 0; y < f.height; ++y)
    for (int x = 0; x < f.width; ++x) {
      const std::size_t i = std::size_t(y) * f.width + x;
      const int n = countChannel >= 0 ? int(partial.at(x, y, countChannel)) : uniform;
      PixelAccumulator& a = accum[i];
      for (int c = 0; c < 3; ++c) a.rgb[c] = double(partial.at(x, y, index[c])) * n;
      if (f.channels.size() > 4) {
        for (int c = 0; c < 3; ++c) {
          a.albedo[c] = double(partial.at(x, y, index[4 + c])) * n;
          a.normal[c] = double(partial.at(x, y, index[7 + c])) * n;
        }
        a.depth = double(partial.at(x, y, index[10])) * n;
      }
      counts[i] = f.range[0] + n;
      taken += std::uint64_t(n);
    }
  return taken;
}

// The metadata `key` of `image` read from `file`; an InputError when it has none.
std::string requiredMetadata(const Image& image, const std::string& file, const std::string& key) {
  auto it = image.metadata.find(key);
  if (it == image.metadata.end())
    throw InputError(file + ": cannot resume from it: it has no '" + key +
                     "' metadata (was it written by molten-render?)");
  return it->second;
}

// Throws InputError naming `file` and the first field in which the image `partial` (only its
// header is needed) was made by another render than `f`: scene, settings, window, channels,
// range start.
void checkSameRender(const Image& partial, const std::string& file, const FilmLayout& f) {
  auto refuse = [&](const std::string& field, const std::string& theirs, const std::string& ours) {
    throw InputError(file + ": cannot resume this render from it: its " + field + " is '" + theirs +
                     "' but this render's is '" + ours + "'");
  };
  auto meta = [&](const std::string& key) { return requiredMetadata(partial, file, key); };
  for (const auto& [key, value] : f.identity)
    if (meta(key) != value) refuse(key, meta(key), value);
  auto window = [](int x0, int y0, int w, int h) {
    return std::to_string(w) + "x" + std::to_string(h) + "+" + std::to_string(x0) + "+" +
           std::to_string(y0);
  };
  const std::string ours = window(f.px0, f.py0, f.width, f.height);
  const std::string theirs = window(partial.x0, partial.y0, partial.width, partial.height);
  if (theirs != ours || partial.fullWidth != f.xRes || partial.fullHeight != f.yRes)
    refuse("data window", theirs, ours);
  for (const std::string& c : f.channels)
    if (partial.channelIndex(c) < 0) refuse("channel list (no " + c + ")", "-", c);
  std::array<int, 2> range{};
  const std::string rangeText = meta(kRequestedRangeKey);
  if (!parseRange(rangeText, range))
    throw InputError(file + ": cannot resume from it: bad '" + std::string(kRequestedRangeKey) +
                     "' metadata '" + rangeText + "'");
  if (range[0] != f.range[0])
    refuse("sample range start (" + std::string(kRequestedRangeKey) + ")", rangeText,
           describeRange(f.range[0], f.range[1]));
}

}  // namespace

void checkResumable(const Image& partial, const std::string& file, const Scene& scene,
                    const RenderOptions& options) {
  const FilmLayout f = frameOf(scene.data(), options);
  checkSameRender(partial, file, f);
  const int countChannel = partial.channelIndex(kSampleCountChannel);
  const int uniform = std::atoi(requiredMetadata(partial, file, kSamplesKey).c_str());
  for (int y = 0; y < partial.height; ++y)
    for (int x = 0; x < partial.width; ++x) {
      const float n = countChannel >= 0 ? partial.at(x, y, countChannel) : float(uniform);
      if (!(n >= 0 && n <= float(f.range[1] - f.range[0]) && n == std::floor(n)))
        throw InputError(file + ": cannot resume from it: pixel (" + std::to_string(x) + ", " +
                         std::to_string(y) + ") has " + std::to_string(n) +
                         " samples, outside 0.." + std::to_string(f.range[1] - f.range[0]) +
                         " for the sample range " + describeRange(f.range[0], f.range[1]));
    }
}

bool partialMayReplace(const std::filesystem::path& file, const Scene& scene,
                       const RenderOptions& options, std::string* why) {
  std::error_code ec;
  if (!std::filesystem::exists(file, ec)) return true;
  try {
    const Image header = readExrHeader(file);
    const auto status = header.metadata.find(kStatusKey);
    if (status == header.metadata.end() || status->second != "partial") {
      if (why)
        *why = status == header.metadata.end() ? "it is no molten-render image"
                                                : "it holds a " + status->second + " image";
      return false;
    }
    checkSameRender(header, file.string(), frameOf(scene.data(), options));
    return true;
  } catch (const InputError& e) {
    if (why) *why = e.what();
    return false;
  }
}

Image render(const Scene& scene, const RenderOptions& options, RenderStats* statsOut) {
  const SceneData& data = scene.data();
  const FilmLayout f = frameOf(data, options);
  const int width = f.width, height = f.height, spp = f.spp;
  const std::array<int, 2> range = f.range;
  const double filmMemory = filmBytes(f, options.resumeFrom != nullptr);
  data.memory.requireFilm(filmMemory, options.maxMemoryBytes,
                          "the film of " + std::to_string(f.xRes) + "x" + std::to_string(f.yRes) +
                              " pixels (" + std::to_string(width) + "x" + std::to_string(height) +
                              " rendered, " + std::to_string(f.channels.size()) + " channels)");

  const PerspectiveCamera camera(data.camera, f.xRes, f.yRes);
  const FilterSampler filter(data.filter);
  const SamplerSetup samplerSetup(data.sampler, std::uint32_t(spp), f.seed, f.xRes, f.yRes);
  const PathIntegrator integrator(data, f.maxDepth, options.strategy);
  std::vector<PixelAccumulator> accum(std::size_t(width) * height);
  // Per pixel: the next sample index to render (samples [range[0], counts[i]) are in accum).
  std::vector<int> counts(accum.size(), range[0]);
  const std::uint64_t resumed =
      options.resumeFrom ? takeOver(*options.resumeFrom, f, accum, counts) : 0;

  const int tilesX = (width + kTileSize - 1) / kTileSize,
            tilesY = (height + kTileSize - 1) / kTileSize;
  std::atomic<std::uint64_t> cameraRays{0}, bounceRays{0}, shadowRays{0}, nonFinite{0}, paths{0};
  auto interiorEscapes = [&] {
    std::uint64_t n = 0;
    for (const auto& volume : data.volumes) n += volume->escapes();
    return n;
  };
  const std::uint64_t escapesBefore = interiorEscapes();
  std::uint64_t toRender = 0;
  for (int c : counts) toRender += std::uint64_t(range[1] - c);
  Progress progress("render", toRender, "Msamples", 1e6, options.quiet);
  tbb::task_arena arena(options.threads > 0 ? options.threads : tbb::task_arena::automatic);

  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  const std::clock_t cpuStart = std::clock();  // process CPU time, all threads
  auto lastCheckpoint = start;
  int done = *std::min_element(counts.begin(), counts.end());
  const int firstDone = done;
  bool stoppedByTimeLimit = false;
  int checkpoints = 0;
  // Set by the first tile that sees a stop request or a due checkpoint; later tiles are skipped.
  std::atomic<bool> stopping{false}, pausing{false};
  std::atomic<int> tilesStarted{0};  // in this pass: a checkpoint waits for at least one
  auto tileMayStart = [&] {
    if (stopping.load(std::memory_order_relaxed) || pausing.load(std::memory_order_relaxed))
      return false;
    if (options.stopRequested && options.stopRequested()) {
      stopping = true;
      return false;
    }
    if (options.checkpointSeconds > 0 && options.onCheckpoint && tilesStarted.load() > 0 &&
        std::chrono::duration<double>(Clock::now() - lastCheckpoint).count() >=
            options.checkpointSeconds) {
      pausing = true;
      return false;
    }
    ++tilesStarted;
    return true;
  };
  while (done < range[1]) {
    // Passes grow so that the time limit and the progress bar stay responsive on small scenes.
    const int pass =
        std::min(range[1] - done, std::max(1, std::min(16, (done - firstDone) / 2 + 1)));
    const int sampleEnd = done + pass;
    tilesStarted = 0;
    arena.execute([&] {
      tbb::parallel_for(
          tbb::blocked_range<int>(0, tilesX * tilesY, 1), [&](const tbb::blocked_range<int>& r) {
            PixelSampler sampler(samplerSetup);
            RayCounters rays;
            std::uint64_t bad = 0, samples = 0;
            for (int tile = r.begin(); tile != r.end(); ++tile) {
              const int tx = tile % tilesX, ty = tile / tilesX;
              const int xEnd = std::min(width, (tx + 1) * kTileSize);
              const int yEnd = std::min(height, (ty + 1) * kTileSize);
              bool tileDone = true;  // before a checkpoint pause, or in the resumed image
              for (int y = ty * kTileSize; y < yEnd && tileDone; ++y)
                for (int x = tx * kTileSize; x < xEnd; ++x)
                  tileDone = tileDone && counts[std::size_t(y) * width + x] >= sampleEnd;
              if (tileDone) continue;
              if (!tileMayStart()) break;
              std::uint64_t tileSamples = 0;
              for (int y = ty * kTileSize; y < yEnd; ++y)
                for (int x = tx * kTileSize; x < xEnd; ++x) {
                  const std::size_t i = std::size_t(y) * width + x;
                  PixelAccumulator& a = accum[i];
                  const int pxX = f.px0 + x, pxY = f.py0 + y;
                  for (int s = counts[i]; s < sampleEnd; ++s) {
                    sampler.startPixelSample(pxX, pxY, std::uint32_t(s));
                    const Vec2f offset = filter.sample(sampler.getPixel2D());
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
                  tileSamples += std::uint64_t(std::max(0, sampleEnd - counts[i]));
                  counts[i] = std::max(counts[i], sampleEnd);
                }
              progress.add(tileSamples);
              samples += tileSamples;
            }
            cameraRays += rays.camera;
            bounceRays += rays.bounce;
            shadowRays += rays.shadow;
            nonFinite += bad;
            paths += samples;
          });
    });
    done = *std::min_element(counts.begin(), counts.end());
    if (stopping) break;
    if (pausing) {
      options.onCheckpoint(filmImage(f, accum, counts, options.aovs, data.sourceName,
                                     std::chrono::duration<double>(Clock::now() - start).count()));
      ++checkpoints;
      lastCheckpoint = Clock::now();
      pausing = false;
      continue;
    }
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

  Image image = filmImage(f, accum, counts, options.aovs, data.sourceName, seconds);

  if (statsOut) {
    statsOut->renderSeconds = seconds;
    statsOut->renderCpuSeconds = cpuSeconds;
    statsOut->samplesPerPixel = samples;
    statsOut->sampleRange = {range[0], done};
    statsOut->cameraRays = cameraRays;
    statsOut->bounceRays = bounceRays;
    statsOut->shadowRays = shadowRays;
    statsOut->paths = paths;
    statsOut->nonFiniteSamples = nonFinite;
    statsOut->interiorEscapes = interiorEscapes() - escapesBefore;
    statsOut->stoppedByTimeLimit = stoppedByTimeLimit;
    statsOut->interrupted = stopping;
    statsOut->resumedSamples = resumed;
    statsOut->checkpoints = checkpoints;
    statsOut->filmMemoryBytes = filmMemory;
  }
  return image;
}

}  // namespace molten::render
