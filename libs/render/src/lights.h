#pragma once
// Lights (pbrt-v4's interface): a light can be sampled from a reference point (sampleLi), says
// the solid-angle density of a direction toward it (pdfLi, for MIS), reports its power (phi,
// for the power light sampler) and its spatial and directional bounds (for the BVH sampler). Area lights are one light per primitive; the VolumeLight is one
// more area light of this kind whose L depends on the point and direction.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "params.h"
#include "shapes.h"

namespace molten::render {

enum class LightType { DeltaPosition, DeltaDirection, Area, Infinite };

struct LightSampleContext {
  Vec3f p;
  Vec3f n;  // geometric normal at p (zero when p is not on a surface)
};

struct LightLiSample {
  Rgb L;          // the radiance arriving, unless `surface` defers it (see Light::Li)
  Vec3f wi;       // unit direction from the reference point toward the light
  float pdf = 0;  // solid angle density (1 for delta lights)
  Vec3f pLight;   // point on the light (for an infinite or distant light: far along wi)
  // Area lights: the sampled surface point, whose radiance Light::Li evaluates only when asked,
  // so that a sample that the BSDF or an occluder rejects costs no VolumeLight interior ray.
  std::optional<SurfaceInteraction> surface;
};

// Where a light is and where it emits (pbrt-v4's LightBounds): every emitting point lies in
// `bounds`, every emitting surface normal within angle θo of the axis `w`, and emission leaves
// within θe beyond the normal (π/2 for a surface). Two-sided lights emit around both w and −w.
struct LightBounds {
  Bounds3f bounds;
  float phi = 0;  // power (luminance), the importance's scale
  Vec3f w{0, 0, 1};
  float cosThetaO = 1, cosThetaE = 0;
  bool twoSided = false;
};

class Light {
 public:
  explicit Light(LightType type) : type_(type) {}
  virtual ~Light() = default;
  LightType type() const { return type_; }
  bool isDelta() const {
    return type_ == LightType::DeltaPosition || type_ == LightType::DeltaDirection;
  }

  virtual std::optional<LightLiSample> sampleLi(const LightSampleContext& ctx, Vec2f u) const = 0;
  // Density of sampleLi choosing direction wi, which reaches the light at pLight (normal nLight).
  virtual float pdfLi(const LightSampleContext& ctx, const Vec3f& wi, const Vec3f& pLight,
                      const Vec3f& nLight) const = 0;
  // Radiance leaving an area light's surface point si toward w; `u` is a sample dimension for
  // lights whose radiance is itself estimated (the VolumeLight's stratified integral).
  virtual Rgb L(const SurfaceInteraction& si, const Vec3f& w, float u) const;
  // The radiance a sample of sampleLi brings (evaluating a deferred area light's L with `u`).
  Rgb Li(const LightLiSample& ls, float u) const;
  // Radiance arriving along an escaped ray with direction dir (infinite lights).
  virtual Rgb Le(const Vec3f& dir) const;
  // Emitted power (luminance), for power-proportional light selection; valid after preprocess.
  virtual float phi() const = 0;
  // Bounds for the BVH light sampler; none for lights at infinity (distant, infinite), which
  // the sampler picks separately. Valid after preprocess.
  virtual std::optional<LightBounds> bounds() const = 0;
  // Called once with the scene's bounds before rendering (distant, infinite and area lights).
  virtual void preprocess(const Bounds3f&) {}

  std::uint32_t index = 0;  // position in the scene's light list

 private:
  LightType type_;
};

// LightSource directive: point, spot, distant, infinite (constant, or an environment map whose
// relative file name resolves against `dir`).
std::unique_ptr<Light> createLight(const std::string& type, const ParamList& params,
                                   const FileLocation& where, const Transform& transform,
                                   const std::filesystem::path& dir = ".");

struct AreaLightSpec {
  std::string type;
  ParamList params;
  FileLocation where;
  std::filesystem::path dir = ".";  // of the scene file that names it (relative file names)
};

// AreaLightSource "diffuse" on a shape: one light per primitive of the shape ("volume" lights
// are made by createVolumeLights, volume_light.h).
std::vector<std::unique_ptr<Light>> createAreaLights(const AreaLightSpec& spec, const Shape& shape);

}  // namespace molten::render
