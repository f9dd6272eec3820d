#pragma once
// The Embree scene over all shapes: closest hits and occlusion. World-space shapes are
// geometries of one top-level scene; each object of ObjectBegin/ObjectEnd is one scene of its
// own (built once) that every ObjectInstance places with an Embree instance. Embree's headers
// stay in accel.cpp; a hit is reported as (instance, shape index, primitive index,
// barycentrics, distance).

#include <cstdint>
#include <deque>
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "shapes.h"

namespace molten::render {

// ObjectBegin/ObjectEnd: the shapes between them, placed by the transformation in force at each
// Shape (as pbrt-v4 places them), not yet by any instance.
struct ObjectDefinition {
  std::string name;
  FileLocation where;
  std::deque<Shape> shapes;
};

// ObjectInstance: the object's shapes seen through `worldFromObject` (the transformation in
// force at the ObjectInstance line, affine).
struct ObjectInstance {
  std::uint32_t object = 0;
  Transform worldFromObject;
};

inline constexpr std::uint32_t kNoInstance = std::numeric_limits<std::uint32_t>::max();

struct RayHit {
  float t = 0;
  // `shape` indexes the world's shapes when `instance` is kNoInstance, else the shapes of that
  // instance's object.
  std::uint32_t instance = kNoInstance, shape = 0, prim = 0;
  float u = 0, v = 0;
};

class Accel {
 public:
  // The containers must outlive the Accel. Throws molten::Interrupted when `stopRequested`
  // returns true during the build (Embree's progress monitor asks it, so a long build stops
  // soon).
  Accel(const std::deque<Shape>& shapes, const std::vector<ObjectDefinition>& objects,
        const std::vector<ObjectInstance>& instances,
        const std::function<bool()>& stopRequested = {});
  ~Accel();
  Accel(const Accel&) = delete;
  Accel& operator=(const Accel&) = delete;

  // The nearest hit that the shape's alpha keeps (pbrt-v4's stochastic alpha test, accel.cpp).
  bool intersect(const Vec3f& o, const Vec3f& d, float tMax, RayHit* hit) const;
  // True when a surface other than an "interface" lies on the segment o + t d, t < tMax, and
  // its alpha keeps the hit.
  bool occluded(const Vec3f& o, const Vec3f& d, float tMax) const;
  const Bounds3f& bounds() const { return bounds_; }
  // The shape a hit is on (for an instance hit, the object's shape in its object space).
  const Shape& shape(const RayHit& hit) const;
  // The world-space surface point of a hit of the ray o + t d (see Shape::interaction).
  SurfaceInteraction interaction(const RayHit& hit, const Vec3f& o, const Vec3f& d,
                                 bool withUv = true) const;
  // The shape's partial derivatives at `si` (a world-space interaction of `hit`), in world space:
  // an instanced shape's are taken in its object space and carried over.
  SurfacePartials partials(const RayHit& hit, const SurfaceInteraction& si) const;
  // The RTCScene, for benchmarks that trace bare rays against the same scene.
  void* embreeScene() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  const std::deque<Shape>* shapes_;
  const std::vector<ObjectDefinition>* objects_;
  const std::vector<ObjectInstance>* instances_;
  Bounds3f bounds_;
};

}  // namespace molten::render
