#pragma once
// pbrt-v4's PathIntegrator: unidirectional path tracing with next-event estimation, MIS with the
// power heuristic, Russian roulette and maxdepth.

#include <cstdint>

#include "camera.h"
#include "molten/render/renderer.h"
#include "sampler.h"
#include "scene_data.h"

namespace molten::render {

struct RayCounters {
  std::uint64_t camera = 0, bounce = 0, shadow = 0;
};

// First-hit quantities for the AOV channels.
struct FirstHit {
  Rgb albedo;
  Vec3f normal;
  float depth = 0;
  bool valid = false;
};

class PathIntegrator {
 public:
  // `footprint` sets the finite-difference steps of bump maps (without one, pbrt-v4's fixed
  // step).
  PathIntegrator(const SceneData& scene, int maxDepth, LightStrategy strategy,
                 const PixelFootprint& footprint = {});

  // Radiance arriving at `origin` from direction -`dir` (dir is a unit vector).
  Rgb Li(Vec3f origin, Vec3f dir, PixelSampler& sampler, RayCounters& rays, FirstHit* first) const;

 private:
  Rgb sampleLd(const SurfaceInteraction& si, const class Bsdf& bsdf, const Vec3f& wo,
               PixelSampler& sampler, RayCounters& rays) const;
  // What reaches `origin` of light leaving `target`: 0 when a surface lies between them, else the
  // σa transmittance of the "interface" volumes on the way (which shadow rays pass through).
  Rgb shadowTransmittance(const Vec3f& origin, const Vec3f& target, RayCounters& rays) const;
  const SceneData& scene_;
  int maxDepth_;
  LightStrategy strategy_;
  PixelFootprint footprint_;
  bool absorbingInterfaces_;  // whether any "interface" shape attenuates (else one occlusion ray)
};

}  // namespace molten::render
