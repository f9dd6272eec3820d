#pragma once
// Renders a Scene with the path integrator: tiles in parallel (TBB), deterministic for any
// thread count, optionally only a range of the pixel samples (for splitting across processes).
// A render can stop early (a signal, a checkpoint) with an exact partial image that a later
// render resumes: sample s of pixel p is the same number whenever it is computed.

#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>

#include "molten/image/image.h"
#include "molten/render/scene.h"

namespace molten::render {

// Which estimators the path integrator combines: both with MIS (the default), or only one
// (for tests that compare them).
enum class LightStrategy { Mis, LightSamplingOnly, BsdfSamplingOnly };

struct RenderOptions {
  std::optional<int> samplesPerPixel;              // overrides the scene's pixelsamples
  std::optional<std::uint64_t> seed;               // overrides the scene's seed
  int threads = 0;                                 // 0: all cores
  std::optional<std::array<float, 4>> cropWindow;  // overrides the film's cropwindow
  std::optional<std::array<int, 2>> sampleRange;   // render samples [a, b) only
  double timeLimitSeconds = 0;                     // stop after the pass that exceeds it
  std::optional<std::array<int, 2>> resolution;    // overrides the film's resolution
  std::optional<int> maxDepth;                     // overrides the integrator's maxdepth
  LightStrategy strategy = LightStrategy::Mis;
  bool aovs = false;   // add albedo, normal and depth channels
  bool quiet = false;  // no progress bar

  // Polled before each tile: once true, the tiles in flight finish and render() returns the
  // partial image (RenderStats::interrupted).
  std::function<bool()> stopRequested;
  // > 0: every this many seconds the tiles in flight finish and onCheckpoint receives the
  // partial image, then rendering goes on.
  double checkpointSeconds = 0;
  std::function<void(const Image&)> onCheckpoint;
  // A partial image of this same render (same scene, settings and window; see checkResumable)
  // whose samples are kept: each pixel renders only the samples it lacks.
  const Image* resumeFrom = nullptr;
  // > 0: refuse (InputError, with the estimate) a film whose buffers together with the scene's
  // grids and geometry (SceneLoadOptions::maxMemoryBytes) would need more bytes.
  std::uint64_t maxMemoryBytes = 0;
};

// A partial image (kSampleCountChannel) holds in pixel p the samples [A, A + samples(p)) of the
// range A:B in kRequestedRangeKey. A complete one holds in every pixel the kSamplesKey samples
// of kSampleRangeKey.
inline constexpr const char* kSampleRangeKey = "molten:sampleRange";        // "A:B", in every pixel
inline constexpr const char* kRequestedRangeKey = "molten:requestedRange";  // "A:B", the goal
inline constexpr const char* kStatusKey = "molten:status";                  // complete | partial

struct RenderStats {
  double renderSeconds = 0;
  double renderCpuSeconds = 0;  // CPU time of all threads while rendering (less load-sensitive)
  int samplesPerPixel = 0;               // samples each pixel received in this run
  std::array<int, 2> sampleRange{0, 0};  // the range rendered
  std::uint64_t cameraRays = 0, bounceRays = 0, shadowRays = 0;
  std::uint64_t paths = 0;
  std::uint64_t nonFiniteSamples = 0;  // NaN or Inf radiance samples, zeroed
  std::uint64_t interiorEscapes = 0;   // VolumeLight interior rays that left an open mesh
  bool stoppedByTimeLimit = false;
  bool interrupted = false;          // by stopRequested: the image is partial
  std::uint64_t resumedSamples = 0;  // pixel samples taken over from resumeFrom
  int checkpoints = 0;               // onCheckpoint calls
  double filmMemoryBytes = 0;        // the estimate checked against maxMemoryBytes
  std::uint64_t rays() const { return cameraRays + bounceRays + shadowRays; }
};

// Returns RGBA (+ AOVs, + kSampleCountChannel when partial: interrupted or time-limited); A is 1.
// Metadata records scene, spp, range, seed, settings, status and time.
Image render(const Scene& scene, const RenderOptions& options, RenderStats* stats = nullptr);

// Throws InputError naming `file` and the first field in which `partial` (e.g. a checkpoint
// read from `file`) differs from what render(scene, options) would produce, so that resuming it
// could not give the uninterrupted image: scene, resolution, window, spp, seed, settings, range.
void checkResumable(const Image& partial, const std::string& file, const Scene& scene,
                    const RenderOptions& options);

// Whether a partial image of render(scene, options) may be written over `file`: when there is
// no such file or it holds a partial image of this same render (the fields checkResumable
// compares, read from its header). Never over a complete image, another render's or a file
// that is no molten EXR; then `why` receives the reason.
bool partialMayReplace(const std::filesystem::path& file, const Scene& scene,
                       const RenderOptions& options, std::string* why = nullptr);

}  // namespace molten::render
