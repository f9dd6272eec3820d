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

using Clock = std::chrono::steady_clock;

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

// The film's sums, and per pixel the next sample index to render: samples [range[0], counts[i])
// are in accum[i].
struct FilmBuffers {
  explicit FilmBuffers(const FilmLayout& f)
      : accum(std::size_t(f.width) * f.height), counts(accum.size(), f.range[0]) {}
  int fewestSamples() const { return *std::min_element(counts.begin(), counts.end()); }
  std::uint64_t samplesToRender(const FilmLayout& f) const {
    std::uint64_t n = 0;
    for (int c : counts) n += std::uint64_t(f.range[1] - c);
    return n;
  }
  std::vector<PixelAccumulator> accum;
  std::vector<int> counts;
};

bool parseRange(const std::string& text, std::array<int, 2>& range) {
  char extra = 0;
  return std::sscanf(text.c_str(), "%d:%d%c", &range[0], &range[1], &extra) == 2;
}

// The image of the accumulated sums, means over each pixel's count of samples, with metadata.
Image filmImage(const FilmLayout& f, const FilmBuffers& film, bool aovs,
                const std::string& sceneName, double seconds) {
  const int minCount = film.fewestSamples();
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
      const PixelAccumulator& a = film.accum[i];
      const int n = film.counts[i] - f.range[0];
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
std::uint64_t takeOver(const Image& partial, const FilmLayout& f, FilmBuffers& film) {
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
      PixelAccumulator& a = film.accum[i];
      for (int c = 0; c < 3; ++c) a.rgb[c] = double(partial.at(x, y, index[c])) * n;
      if (f.channels.size() > 4) {
        for (int c = 0; c < 3; ++c) {
          a.albedo[c] = double(partial.at(x, y, index[4 + c])) * n;
          a.normal[c] = double(partial.at(x, y, index[7 + c])) * n;
        }
        a.depth = double(partial.at(x, y, index[10])) * n;
      }
      film.counts[i] = f.range[0] + n;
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

// What renders the pixel samples, built once per render and shared read-only by the threads.
struct SampleTools {
  SampleTools(const SceneData& data, const FilmLayout& f, const RenderOptions& options)
      : camera(data.camera, f.xRes, f.yRes),
        filter(data.filter),
        samplerSetup(data.sampler, std::uint32_t(f.spp), f.seed, f.xRes, f.yRes),
        integrator(data, f.maxDepth, options.strategy, PixelFootprint(camera, f.spp)),
        aovs(options.aovs) {}
  const PerspectiveCamera camera;
  const FilterSampler filter;
  const SamplerSetup samplerSetup;
  const PathIntegrator integrator;
  const bool aovs;
};

// What one thread counts over its tiles, added to the render's totals once at the end.
struct ThreadCounters {
  RayCounters rays;
  std::uint64_t nonFinite = 0, samples = 0;
};

struct RenderTotals {
  std::atomic<std::uint64_t> cameraRays{0}, bounceRays{0}, shadowRays{0}, nonFinite{0}, paths{0};
  void add(const ThreadCounters& c) {
    cameraRays += c.rays.camera;
    bounceRays += c.rays.bounce;
    shadowRays += c.rays.shadow;
    nonFinite += c.nonFinite;
    paths += c.samples;
  }
};

// One pixel sample's contribution to its pixel: the radiance and, with AOVs, the first hit.
struct SampleContribution {
  Rgb L;
  FirstHit first;
};

// Sample `index` of the film pixel (pxX, pxY): the camera ray through the filter-jittered film
// point and the radiance along it, zeroed (and counted) when it is not finite.
SampleContribution renderPixelSample(const SampleTools& tools, int pxX, int pxY, int index,
                                     PixelSampler& sampler, ThreadCounters& counters) {
  sampler.startPixelSample(pxX, pxY, std::uint32_t(index));
  const Vec2f offset = tools.filter.sample(sampler.getPixel2D());
  const Vec2f pFilm{float(pxX) + 0.5f + offset.x, float(pxY) + 0.5f + offset.y};
  Vec2f uLens{};
  if (tools.camera.hasLens())
    uLens = sampler.get2D();
  else
    sampler.skip2D();
  Vec3f o, d;
  tools.camera.generateRay(pFilm, uLens, &o, &d);
  ++counters.rays.camera;
  SampleContribution s;
  s.L = tools.integrator.Li(o, d, sampler, counters.rays, tools.aovs ? &s.first : nullptr);
  if (!std::isfinite(s.L.r) || !std::isfinite(s.L.g) || !std::isfinite(s.L.b)) {
    ++counters.nonFinite;
    s.L = Rgb();
  }
  return s;
}

void accumulate(PixelAccumulator& a, const SampleContribution& s) {
  a.rgb[0] += s.L.r;
  a.rgb[1] += s.L.g;
  a.rgb[2] += s.L.b;
  if (!s.first.valid) return;
  a.albedo[0] += s.first.albedo.r, a.albedo[1] += s.first.albedo.g, a.albedo[2] += s.first.albedo.b;
  a.normal[0] += s.first.normal.x, a.normal[1] += s.first.normal.y, a.normal[2] += s.first.normal.z;
  a.depth += s.first.depth;
}

// The pixels [x0, x1) x [y0, y1) of the data window that one tile covers.
struct Tile {
  int x0, y0, x1, y1;
};

Tile tileAt(int index, int tilesX, const FilmLayout& f) {
  const int tx = index % tilesX, ty = index / tilesX;
  return {tx * kTileSize, ty * kTileSize, std::min(f.width, (tx + 1) * kTileSize),
          std::min(f.height, (ty + 1) * kTileSize)};
}

// Whether every pixel of `tile` has its samples below `sampleEnd` already: rendered before a
// checkpoint pause, or taken over from the resumed image.
bool tileHasSamples(const Tile& tile, const FilmLayout& f, const FilmBuffers& film, int sampleEnd) {
  for (int y = tile.y0; y < tile.y1; ++y)
    for (int x = tile.x0; x < tile.x1; ++x)
      if (film.counts[std::size_t(y) * f.width + x] < sampleEnd) return false;
  return true;
}

// Renders into the film the samples each pixel of `tile` lacks below `sampleEnd`; returns how
// many it rendered.
std::uint64_t renderTile(const SampleTools& tools, const FilmLayout& f, const Tile& tile,
                         int sampleEnd, FilmBuffers& film, PixelSampler& sampler,
                         ThreadCounters& counters) {
  std::uint64_t rendered = 0;
  for (int y = tile.y0; y < tile.y1; ++y)
    for (int x = tile.x0; x < tile.x1; ++x) {
      const std::size_t i = std::size_t(y) * f.width + x;
      int& next = film.counts[i];
      for (int s = next; s < sampleEnd; ++s)
        accumulate(film.accum[i],
                   renderPixelSample(tools, f.px0 + x, f.py0 + y, s, sampler, counters));
      rendered += std::uint64_t(std::max(0, sampleEnd - next));
      next = std::max(next, sampleEnd);
    }
  return rendered;
}

// Asked before each tile whether it may start. The first tile that sees a stop request or a due
// checkpoint closes the gate for the rest of the pass; the tiles in flight finish.
class TileGate {
 public:
  TileGate(const RenderOptions& options, Clock::time_point start)
      : options_(options), lastCheckpoint_(start) {}

  void startPass() { tilesStarted_ = 0; }
  bool mayStart() {
    if (stopping_.load(std::memory_order_relaxed) || pausing_.load(std::memory_order_relaxed))
      return false;
    if (options_.stopRequested && options_.stopRequested()) {
      stopping_ = true;
      return false;
    }
    // A checkpoint waits for at least one tile of the pass, so that every pause makes progress.
    if (options_.checkpointSeconds > 0 && options_.onCheckpoint && tilesStarted_.load() > 0 &&
        std::chrono::duration<double>(Clock::now() - lastCheckpoint_).count() >=
            options_.checkpointSeconds) {
      pausing_ = true;
      return false;
    }
    ++tilesStarted_;
    return true;
  }
  bool stopping() const { return stopping_; }
  bool pausing() const { return pausing_; }
  void checkpointWritten() {
    lastCheckpoint_ = Clock::now();
    pausing_ = false;
  }

 private:
  const RenderOptions& options_;
  Clock::time_point lastCheckpoint_;
  std::atomic<bool> stopping_{false}, pausing_{false};
  std::atomic<int> tilesStarted_{0};
};

// One pass: the tiles in parallel, each pixel up to sample `sampleEnd`. A sample does not depend
// on the thread or the sampler that renders it.
void renderPass(const SampleTools& tools, const FilmLayout& f, int sampleEnd, FilmBuffers& film,
                TileGate& gate, Progress& progress, RenderTotals& totals) {
  const int tilesX = (f.width + kTileSize - 1) / kTileSize,
            tilesY = (f.height + kTileSize - 1) / kTileSize;
  // One TBB range of tiles, with its own sampler and counters.
  const auto renderTiles = [&](const tbb::blocked_range<int>& range) {
    PixelSampler sampler(tools.samplerSetup);
    ThreadCounters counters;
    for (int index = range.begin(); index != range.end(); ++index) {
      const Tile tile = tileAt(index, tilesX, f);
      if (tileHasSamples(tile, f, film, sampleEnd)) continue;
      if (!gate.mayStart()) break;
      const std::uint64_t rendered = renderTile(tools, f, tile, sampleEnd, film, sampler, counters);
      progress.add(rendered);
      counters.samples += rendered;
    }
    totals.add(counters);
  };
  gate.startPass();
  tbb::parallel_for(tbb::blocked_range<int>(0, tilesX * tilesY, 1), renderTiles);
}

std::uint64_t interiorEscapes(const SceneData& data) {
  std::uint64_t n = 0;
  for (const auto& volume : data.volumes) n += volume->escapes();
  return n;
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
  const double filmMemory = filmBytes(f, options.resumeFrom != nullptr);
  data.memory.requireFilm(filmMemory, options.maxMemoryBytes,
                          "the film of " + std::to_string(f.xRes) + "x" + std::to_string(f.yRes) +
                              " pixels (" + std::to_string(f.width) + "x" +
                              std::to_string(f.height) + " rendered, " +
                              std::to_string(f.channels.size()) + " channels)");

  const SampleTools tools(data, f, options);
  FilmBuffers film(f);
  const std::uint64_t resumed = options.resumeFrom ? takeOver(*options.resumeFrom, f, film) : 0;
  const std::uint64_t escapesBefore = interiorEscapes(data);
  Progress progress("render", film.samplesToRender(f), "Msamples", 1e6, options.quiet);
  tbb::task_arena arena(options.threads > 0 ? options.threads : tbb::task_arena::automatic);

  const auto start = Clock::now();
  const std::clock_t cpuStart = std::clock();  // process CPU time, all threads
  auto secondsSinceStart = [&] {
    return std::chrono::duration<double>(Clock::now() - start).count();
  };
  TileGate gate(options, start);
  RenderTotals totals;
  int done = film.fewestSamples();
  const int firstDone = done;
  bool stoppedByTimeLimit = false;
  int checkpoints = 0;
  while (done < f.range[1]) {
    // Passes grow so that the time limit and the progress bar stay responsive on small scenes.
    const int pass =
        std::min(f.range[1] - done, std::max(1, std::min(16, (done - firstDone) / 2 + 1)));
    arena.execute([&] { renderPass(tools, f, done + pass, film, gate, progress, totals); });
    done = film.fewestSamples();
    if (gate.stopping()) break;
    if (gate.pausing()) {
      options.onCheckpoint(filmImage(f, film, options.aovs, data.sourceName, secondsSinceStart()));
      ++checkpoints;
      gate.checkpointWritten();
      continue;
    }
    if (options.timeLimitSeconds > 0 && secondsSinceStart() > options.timeLimitSeconds &&
        done < f.range[1]) {
      stoppedByTimeLimit = true;
      break;
    }
  }
  progress.finish();
  const double seconds = secondsSinceStart();
  const double cpuSeconds = double(std::clock() - cpuStart) / CLOCKS_PER_SEC;

  Image image = filmImage(f, film, options.aovs, data.sourceName, seconds);

  if (statsOut) {
    statsOut->renderSeconds = seconds;
    statsOut->renderCpuSeconds = cpuSeconds;
    statsOut->samplesPerPixel = done - f.range[0];
    statsOut->sampleRange = {f.range[0], done};
    statsOut->cameraRays = totals.cameraRays;
    statsOut->bounceRays = totals.bounceRays;
    statsOut->shadowRays = totals.shadowRays;
    statsOut->paths = totals.paths;
    statsOut->nonFiniteSamples = totals.nonFinite;
    statsOut->interiorEscapes = interiorEscapes(data) - escapesBefore;
    statsOut->stoppedByTimeLimit = stoppedByTimeLimit;
    statsOut->interrupted = gate.stopping();
    statsOut->resumedSamples = resumed;
    statsOut->checkpoints = checkpoints;
    statsOut->filmMemoryBytes = filmMemory;
  }
  return image;
}

}  // namespace molten::render
