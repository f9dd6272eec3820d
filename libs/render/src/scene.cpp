#include "molten/render/scene.h"

#include <cstdio>
#include <fstream>
#include <sstream>

#include "molten/core/error.h"
#include "scene_data.h"

namespace molten::render {
namespace {
// Without a sink of their own, warnings go to stderr.
SceneLoadOptions withWarningSink(SceneLoadOptions options) {
  if (!options.warn)
    options.warn = [](const std::string& message) {
      std::fprintf(stderr, "%s\n", message.c_str());
    };
  return options;
}
}  // namespace

Scene::Scene(std::unique_ptr<SceneData> data) : data_(std::move(data)) {}
Scene::Scene(Scene&&) noexcept = default;
Scene& Scene::operator=(Scene&&) noexcept = default;
Scene::~Scene() = default;

Scene Scene::load(const std::filesystem::path& file, const SceneLoadOptions& options) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(FileLocation{file.string()}, "cannot open the scene file");
  std::stringstream text;
  text << in.rdbuf();
  return Scene(loadScene(text.str(), file.string(),
                         file.parent_path().empty() ? "." : file.parent_path(),
                         withWarningSink(options)));
}

Scene Scene::fromString(const std::string& text, const std::string& name,
                        const std::filesystem::path& dir, const SceneLoadOptions& options) {
  return Scene(loadScene(text, name, dir, withWarningSink(options)));
}

SceneSummary Scene::summary() const {
  SceneSummary s;
  s.xResolution = data_->film.xResolution;
  s.yResolution = data_->film.yResolution;
  s.filmFilename = data_->film.filename;
  s.samplesPerPixel = data_->sampler.samplesPerPixel;
  const auto triangles = [](const std::deque<Shape>& shapes) {
    std::size_t n = 0;
    for (const Shape& shape : shapes)
      if (std::holds_alternative<TriangleMesh>(shape.geometry)) n += shape.primitiveCount();
    return n;
  };
  s.shapes = data_->shapes.size();
  s.triangles = triangles(data_->shapes);
  for (const ObjectDefinition& object : data_->objects) {
    s.shapes += object.shapes.size();
    s.triangles += triangles(object.shapes);
  }
  s.instances = data_->instances.size();
  for (const ObjectInstance& instance : data_->instances)
    s.instancedTriangles += triangles(data_->objects[instance.object].shapes);
  s.lights = data_->lights.size();
  s.parseSeconds = data_->parseSeconds;
  s.hashSeconds = data_->hashSeconds;
  s.buildSeconds = data_->buildSeconds;
  s.powerSeconds = data_->powerSeconds;
  s.lightSamplerSeconds = data_->lightSamplerSeconds;
  s.volumeLights = data_->volumes.size();
  s.volumePower = data_->volumePower;
  s.volumePowerRelativeStandardError = data_->volumePowerRelativeStandardError;
  s.gridLoadSeconds = data_->gridLoadSeconds;
  s.lightCache = data_->lightCacheUse;
  s.gridBytes = data_->memory.gridBytes();
  s.geometryBytes = data_->memory.geometryBytes();
  return s;
}

const std::string& Scene::sourceName() const { return data_->sourceName; }

}  // namespace molten::render
