// Scene set-up after parsing: the inputs' content hash, the Embree BVH, the VolumeLights' face
// powers (with the light cache) and the light sampler; loadScene runs and times every phase.

#include <chrono>
#include <cmath>
#include <optional>

#include "light_cache.h"
#include "molten/core/interrupt.h"
#include "scene_data.h"

namespace molten::render {
namespace {

// The wall time `phase` takes, in seconds.
template <class Phase>
double secondsOf(Phase&& phase) {
  const auto start = std::chrono::steady_clock::now();
  phase();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

void hashSceneInputs(SceneData& scene, const std::string& text,
                     const std::function<bool()>& stopRequested) {
  ContentHash source;
  source.text(text);
  for (const std::filesystem::path& file : scene.inputFiles) {
    stopIfRequested(stopRequested, "hashing the scene's input files");
    auto [it, first] = scene.inputFileHashes.try_emplace(file, 0);
    if (first) it->second = ContentHash().file(file).digest();
    source.value(it->second);
  }
  scene.sourceHash = source.digest();
}

void buildAccel(SceneData& scene, const std::function<bool()>& stopRequested) {
  scene.accel =
      std::make_unique<Accel>(scene.shapes, scene.objects, scene.instances, stopRequested);
}

// Their total and its error go into the SceneData too; the cache key of a light is the scene's
// geometry, the light's grid file and its settings.
void estimateVolumePowers(SceneData& scene, const SceneLoadOptions& options) {
  const std::filesystem::path& lightCache = options.lightCache;
  if (scene.integrator.volumeReference) {
    // Reference mode samples no VolumeLight faces, so their powers would steer nothing.
    for (const auto& volume : scene.volumes) volume->attach(*scene.accel);
    if (!lightCache.empty() && !scene.volumes.empty() && options.warn)
      options.warn("warning: --light-cache " + lightCache.string() +
                   " is not used: Integrator \"string volumemode\" \"reference\" needs no face "
                   "powers");
    return;
  }
  std::optional<LightCache> cache;
  std::uint64_t geometry = 0;
  if (!lightCache.empty()) {
    cache.emplace(lightCache, options.rewriteLightCache);
    geometry = geometryKey(scene.shapes, scene.objects, scene.instances);
  }
  double powerVariance = 0;
  for (std::size_t i = 0; i < scene.volumes.size(); ++i) {
    VolumeEmitter& volume = *scene.volumes[i];
    volume.attach(*scene.accel);
    const auto estimate = [&] {
      return volume.estimateFacePowers(options.quiet, options.stopRequested);
    };
    if (cache) {
      const std::uint64_t key = ContentHash()
                                    .value(geometry)
                                    .value(volume.settingsKey)
                                    .value(scene.inputFileHashes.at(volume.gridFile))
                                    .digest();
      volume.setFacePowers(cache->facePowers(i, key, volume.shape().primitiveCount(),
                                             volume.shape().where, estimate));
    } else {
      volume.setFacePowers(estimate());
    }
    const FacePowers& powers = volume.facePowers();
    if (powers.total == 0 && options.warn)
      options.warn(volume.where.str() +
                   ": warning: VolumeLight power is 0: no emission reaches the glass's surface "
                   "(is the grid inside the shape? it lives in the shape's object space)");
    scene.volumePower += powers.total;
    const double standardError = powers.relativeStandardError * powers.total;
    powerVariance += standardError * standardError;
  }
  scene.volumePowerRelativeStandardError =
      scene.volumePower > 0 ? std::sqrt(powerVariance) / scene.volumePower : 0.0;
  if (cache) {
    cache->finish(scene.volumes.size());
    scene.lightCacheUse = cache->wasRead() ? "read" : "written";
  }
}

void buildLightSampler(SceneData& scene, const std::function<bool()>& stopRequested) {
  for (auto& light : scene.lights) light->preprocess(scene.accel->bounds());
  std::vector<const Light*> lights;
  for (const auto& light : scene.lights) lights.push_back(light.get());
  scene.lightSampler =
      createLightSampler(scene.integrator.lightSampler, lights, {scene.sourceName});
  stopIfRequested(stopRequested, "building the light sampler");
}

std::unique_ptr<SceneData> loadScene(const std::string& text, const std::string& name,
                                     const std::filesystem::path& dir,
                                     const SceneLoadOptions& options) {
  const std::function<bool()>& stop = options.stopRequested;
  std::unique_ptr<SceneData> scene;
  const double parseSeconds = secondsOf([&] { scene = parseScene(text, name, dir, options); });
  scene->parseSeconds = parseSeconds;
  scene->hashSeconds = secondsOf([&] { hashSceneInputs(*scene, text, stop); });
  scene->buildSeconds = secondsOf([&] { buildAccel(*scene, stop); });
  scene->powerSeconds = secondsOf([&] { estimateVolumePowers(*scene, options); });
  scene->lightSamplerSeconds = secondsOf([&] { buildLightSampler(*scene, stop); });
  return scene;
}

}  // namespace molten::render
