#pragma once
// A scene read from a pbrt-v4 file (the subset in README's table), ready to render: shapes in an
// Embree BVH, materials, lights and a light sampler. Errors are InputErrors with file:line:column.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>

namespace molten::render {

struct SceneData;

struct SceneLoadOptions {
  bool lenient = false;  // unsupported parameters become warnings instead of errors
  std::function<void(const std::string&)> warn;  // receives warnings; default: stderr
  bool quiet = false;  // no progress bar (for the VolumeLights' power estimation)
  // The VolumeLights' per-face power: read from this file when it exists (an InputError when it
  // was made for other content), else estimated and written to it. Empty: estimated, not kept.
  std::filesystem::path lightCache;
  bool rewriteLightCache = false;  // estimate and write it even when the file exists
  // > 0: a scene whose grids and meshes, estimated from their file headers before they are
  // read, would need more bytes is refused with an InputError that shows the estimate.
  std::uint64_t maxMemoryBytes = 0;
  // Polled in every phase of loading (parsing with the meshes and grids, hashing the input
  // files, the BVH, the light power, the light sampler): once it returns true, load() throws
  // molten::Interrupted within a fraction of a second and writes nothing (no light cache).
  std::function<bool()> stopRequested;
};

struct SceneSummary {
  int xResolution = 0, yResolution = 0;
  std::string filmFilename;
  int samplesPerPixel = 0;
  // Shapes and triangles as stored: an object's once, however many instances show it.
  std::size_t shapes = 0, triangles = 0, lights = 0;
  std::size_t instances = 0;           // ObjectInstance lines
  std::size_t instancedTriangles = 0;  // the triangles they show, each instance counted
  // The wall time of each phase of loading, in order: parsing (meshes and grids read), the
  // content hash of the input files, the Embree BVH, the VolumeLights' face power estimation
  // (or the light cache read), the lights' preprocessing and the light sampler.
  double parseSeconds = 0, hashSeconds = 0, buildSeconds = 0, powerSeconds = 0;
  double lightSamplerSeconds = 0;
  std::size_t volumeLights = 0;                // AreaLightSource "volume" shapes
  // Σ of their face power estimates (luminance) and its relative standard error (NaN: unknown,
  // with "integer powersamples" 1).
  double volumePower = 0, volumePowerRelativeStandardError = 0;
  double gridLoadSeconds = 0;       // reading emission grids, part of parseSeconds
  std::string lightCache = "none";  // the power estimates: "none" (no cache), "read", "written"
  double gridBytes = 0, geometryBytes = 0;    // the memory estimates checked while loading
};

class Scene {
 public:
  static Scene load(const std::filesystem::path& file, const SceneLoadOptions& options = {});
  // Parses scene text; `name` is what error messages show, relative paths resolve against `dir`.
  static Scene fromString(const std::string& text, const std::string& name = "<string>",
                          const std::filesystem::path& dir = ".",
                          const SceneLoadOptions& options = {});
  Scene(Scene&&) noexcept;
  Scene& operator=(Scene&&) noexcept;
  ~Scene();

  SceneSummary summary() const;
  const std::string& sourceName() const;

  // The renderer's internal interface, not part of the installed API: SceneData is declared in
  // libs/render/src/scene_data.h, which is not installed; the renderer and the tests, benchmarks
  // and fuzz targets that link molten::render_internals use it.
  const SceneData& data() const { return *data_; }
  SceneData& data() { return *data_; }

 private:
  explicit Scene(std::unique_ptr<SceneData> data);
  std::unique_ptr<SceneData> data_;
};

}  // namespace molten::render
