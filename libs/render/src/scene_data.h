#pragma once
// Everything a parsed scene holds. Shapes live in a deque so that lights can point into them.

#include <array>
#include <deque>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "accel.h"
#include "light_sampler.h"
#include "lights.h"
#include "materials.h"
#include "memory_budget.h"
#include "sampler.h"
#include "shapes.h"
#include "volume_light.h"

namespace molten::render {

struct CameraSettings {
  Transform worldFromCamera;
  float fov = 90;
  float lensRadius = 0, focalDistance = 1e6f;
  std::optional<std::array<float, 4>> screenWindow;  // x0 x1 y0 y1
  float frameAspectRatio = 0;                        // 0: from the resolution
};

struct FilmSettings {
  int xResolution = 1280, yResolution = 720;
  std::string filename = "pbrt.exr";
  std::array<float, 4> cropWindow{0, 1, 0, 1};  // x0 x1 y0 y1 in NDC
};

enum class FilterKind { Box, Gaussian };
struct FilterSettings {
  FilterKind kind = FilterKind::Gaussian;  // pbrt-v4's default
  float xRadius = 1.5f, yRadius = 1.5f, sigma = 0.5f;
};

struct IntegratorSettings {
  int maxDepth = 5;
  std::string lightSampler = "bvh";
  // "string volumemode": "light" (VolumeLights are area lights, DESIGN §8 rules 1-3) or
  // "reference" (they are not lights; every interior segment adds its emission, rule 4).
  bool volumeReference = false;
};

struct SceneData {
  std::string sourceName;
  CameraSettings camera;
  FilmSettings film;
  FilterSettings filter;
  SamplerSettings sampler;
  IntegratorSettings integrator;

  std::vector<std::unique_ptr<Material>> materials;
  std::deque<Shape> shapes;
  std::vector<std::unique_ptr<Light>> lights;
  std::vector<const Light*> infiniteLights;
  std::vector<std::unique_ptr<VolumeEmitter>> volumes;
  std::unique_ptr<LightSampler> lightSampler;
  std::unique_ptr<Accel> accel;
  double parseSeconds = 0, buildSeconds = 0, powerSeconds = 0;
  double gridLoadSeconds = 0;  // part of parseSeconds
  // Σ of the VolumeLights' face power estimates and its relative standard error (NaN when a
  // VolumeLight has 1 power sample).
  double volumePower = 0, volumePowerRelativeStandardError = 0;
  std::string lightCacheUse = "none";  // or "read", "written" (light_cache.h)
  // Files the scene read besides its own text (Include, PLY meshes, images, emission grids), the
  // content hash of each (read once, also by the light cache) and the hash of the text and all
  // of them, which --resume checks.
  std::vector<std::filesystem::path> inputFiles;
  std::map<std::filesystem::path, std::uint64_t> inputFileHashes;
  std::uint64_t sourceHash = 0;
  MemoryBudget memory;           // grids and geometry, estimated before they were read

  // Index of the light emitted by primitive `prim` of shape `shape`, or nullptr.
  const Light* areaLight(std::uint32_t shape, std::uint32_t prim) const {
    const std::int64_t first = shapes[shape].firstLight;
    return first < 0 ? nullptr : lights[std::size_t(first) + prim].get();
  }
};

// Parses a scene (Include/Import resolved), builds its acceleration structure, estimates the
// VolumeLights' face powers (progress on stderr unless quiet; through the cache file
// `lightCache` when it is not empty, light_cache.h) and builds the light sampler. Throws
// molten::Interrupted soon after `stopRequested` returns true, before the cache is written.
std::unique_ptr<SceneData> parseScene(const std::string& text, const std::string& name,
                                      const std::filesystem::path& dir, bool lenient,
                                      const WarningSink& warn, bool quiet = false,
                                      const std::filesystem::path& lightCache = {},
                                      bool rewriteLightCache = false,
                                      std::uint64_t maxMemoryBytes = 0,
                                      const std::function<bool()>& stopRequested = {});

}  // namespace molten::render
