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
#include "molten/render/scene.h"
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
  std::deque<Shape> shapes;            // in world space
  std::vector<ObjectDefinition> objects;  // ObjectBegin/ObjectEnd, each traced as one BVH
  std::vector<ObjectInstance> instances;  // ObjectInstance: placements of those BVHs
  std::vector<std::unique_ptr<Light>> lights;
  std::vector<const Light*> infiniteLights;
  std::vector<std::unique_ptr<VolumeEmitter>> volumes;
  std::unique_ptr<LightSampler> lightSampler;
  std::unique_ptr<Accel> accel;
  // The wall time of each phase of loadScene, as --stats reports them.
  double parseSeconds = 0;
  double gridLoadSeconds = 0;  // part of parseSeconds
  double hashSeconds = 0, buildSeconds = 0, powerSeconds = 0, lightSamplerSeconds = 0;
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

  // The light emitted by primitive `prim` of world shape `shape`, or nullptr.
  const Light* areaLight(std::uint32_t shape, std::uint32_t prim) const {
    const std::int64_t first = shapes[shape].firstLight;
    return first < 0 ? nullptr : lights[std::size_t(first) + prim].get();
  }
  // The light emitted where `hit` is, or nullptr: shapes inside objects emit none (pbrt-v4
  // ignores their area lights too).
  const Light* areaLight(const RayHit& hit) const {
    return hit.instance == kNoInstance ? areaLight(hit.shape, hit.prim) : nullptr;
  }
};

// A scene is loaded in phases, each one a function that polls `options.stopRequested` and
// throws molten::Interrupted soon after it returns true, before anything is written:
//
// Parsing (parser.cpp): the text, Include/Import resolved, to a SceneData with its settings,
// materials, shapes (meshes read), lights and VolumeEmitters (grids read); `name` is what
// errors show and relative file names resolve against `dir`.
std::unique_ptr<SceneData> parseScene(const std::string& text, const std::string& name,
                                      const std::filesystem::path& dir,
                                      const SceneLoadOptions& options);
// Set-up (scene_setup.cpp), in this order: the content hash of the text and of every input
// file, which --resume checks; the Embree BVH; the VolumeLights' face powers (progress on
// stderr unless options.quiet; through the cache file options.lightCache when it is not empty,
// light_cache.h, written only once all are known); the lights' preprocessing and the light
// sampler.
void hashSceneInputs(SceneData& scene, const std::string& text,
                     const std::function<bool()>& stopRequested);
void buildAccel(SceneData& scene, const std::function<bool()>& stopRequested);
void estimateVolumePowers(SceneData& scene, const SceneLoadOptions& options);
void buildLightSampler(SceneData& scene, const std::function<bool()>& stopRequested);

// All the phases, each timed into the SceneData's ...Seconds. options.warn receives the
// warnings (none are shown when it is empty).
std::unique_ptr<SceneData> loadScene(const std::string& text, const std::string& name,
                                     const std::filesystem::path& dir,
                                     const SceneLoadOptions& options = {});

}  // namespace molten::render
