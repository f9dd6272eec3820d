#include "light_sampler.h"

#include <numeric>

#include "light_bvh.h"

namespace molten::render {
namespace {

class UniformLightSampler final : public LightSampler {
 public:
  explicit UniformLightSampler(std::vector<const Light*> lights) : lights_(std::move(lights)) {}
  std::optional<SampledLight> sample(const LightSampleContext&, float u) const override {
    if (lights_.empty()) return std::nullopt;
    const std::size_t i = std::min(std::size_t(u * float(lights_.size())), lights_.size() - 1);
    return SampledLight{lights_[i], 1.f / float(lights_.size())};
  }
  float pmf(const LightSampleContext&, const Light&) const override {
    return lights_.empty() ? 0 : 1.f / float(lights_.size());
  }

 private:
  std::vector<const Light*> lights_;
};

// Walker's alias method over the lights' power (Vose's construction).
class PowerLightSampler final : public LightSampler {
 public:
  explicit PowerLightSampler(std::vector<const Light*> lights) : lights_(std::move(lights)) {
    const std::size_t n = lights_.size();
    std::vector<double> w(n);
    for (std::size_t i = 0; i < n; ++i) w[i] = std::max(0.f, lights_[i]->phi());
    double total = std::accumulate(w.begin(), w.end(), 0.0);
    if (!(total > 0)) {  // no power information: all equally likely
      std::fill(w.begin(), w.end(), 1.0);
      total = double(n);
    }
    pmf_.resize(n);
    bins_.resize(n);
    std::vector<std::size_t> small, large;
    std::vector<double> scaled(n);
    for (std::size_t i = 0; i < n; ++i) {
      pmf_[i] = float(w[i] / total);
      scaled[i] = w[i] / total * double(n);
      (scaled[i] < 1 ? small : large).push_back(i);
    }
    while (!small.empty() && !large.empty()) {
      const std::size_t s = small.back(), l = large.back();
      small.pop_back();
      bins_[s] = {float(scaled[s]), std::uint32_t(l)};
      scaled[l] -= 1 - scaled[s];
      if (scaled[l] < 1) {
        large.pop_back();
        small.push_back(l);
      }
    }
    for (std::size_t i : small) bins_[i] = {1, std::uint32_t(i)};
    for (std::size_t i : large) bins_[i] = {1, std::uint32_t(i)};
  }
  std::optional<SampledLight> sample(const LightSampleContext&, float u) const override {
    if (lights_.empty()) return std::nullopt;
    const float scaled = u * float(lights_.size());
    const std::size_t i = std::min(std::size_t(scaled), lights_.size() - 1);
    const float up = scaled - float(i);
    const std::size_t chosen = up < bins_[i].q ? i : bins_[i].alias;
    return SampledLight{lights_[chosen], pmf_[chosen]};
  }
  float pmf(const LightSampleContext&, const Light& light) const override {
    return light.index < pmf_.size() ? pmf_[light.index] : 0;
  }

 private:
  struct Bin {
    float q;
    std::uint32_t alias;
  };
  std::vector<const Light*> lights_;
  std::vector<float> pmf_;
  std::vector<Bin> bins_;
};

}  // namespace

std::unique_ptr<LightSampler> createLightSampler(const std::string& name,
                                                 const std::vector<const Light*>& lights,
                                                 const FileLocation& where) {
  if (name == "uniform") return std::make_unique<UniformLightSampler>(lights);
  if (name == "power") return std::make_unique<PowerLightSampler>(lights);
  if (name == "bvh") return std::make_unique<BvhLightSampler>(lights);
  throw InputError(where, "unsupported light sampler; supported: bvh, uniform, power", name);
}

}  // namespace molten::render
