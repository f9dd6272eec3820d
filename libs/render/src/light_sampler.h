#pragma once
// Light samplers (pbrt-v4's interface): pick one light for a reference point, and say with what
// probability a given light would have been picked, which MIS needs.

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "lights.h"

namespace molten::render {

struct SampledLight {
  const Light* light;
  float p;
};

class LightSampler {
 public:
  virtual ~LightSampler() = default;
  virtual std::optional<SampledLight> sample(const LightSampleContext& ctx, float u) const = 0;
  virtual float pmf(const LightSampleContext& ctx, const Light& light) const = 0;
};

// "bvh" (light_bvh.h), "uniform" or "power"; `lights` must outlive the sampler.
std::unique_ptr<LightSampler> createLightSampler(const std::string& name,
                                                 const std::vector<const Light*>& lights,
                                                 const FileLocation& where);

}  // namespace molten::render
