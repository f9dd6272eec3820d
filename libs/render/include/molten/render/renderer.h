#pragma once
// Renders a Scene with the path integrator: tiles in parallel (TBB), deterministic for any
// thread count, optionally only a range of the pixel samples (for splitting across processes).

#include <array>
#include <cstdint>
#include <optional>

#include "molten/render/image.h"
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
};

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
  std::uint64_t rays() const { return cameraRays + bounceRays + shadowRays; }
};

// Returns RGBA (+ AOVs); A is 1. Metadata records scene, spp, range, seed, settings and time.
Image render(const Scene& scene, const RenderOptions& options, RenderStats* stats = nullptr);

}  // namespace molten::render
