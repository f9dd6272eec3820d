#pragma once
// The Embree scene over all shapes: closest hits and occlusion. Embree's headers stay in
// accel.cpp; a hit is reported as (shape index, primitive index, barycentrics, distance).

#include <cstdint>
#include <deque>
#include <functional>
#include <memory>

#include "shapes.h"

namespace molten::render {

struct RayHit {
  float t = 0;
  std::uint32_t shape = 0, prim = 0;
  float u = 0, v = 0;
};

class Accel {
 public:
  // Throws molten::Interrupted when `stopRequested` returns true during the build (Embree's
  // progress monitor asks it, so a long build stops soon).
  explicit Accel(const std::deque<Shape>& shapes,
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
  // The shape a hit's `shape` index names.
  const Shape& shape(std::uint32_t id) const { return (*shapes_)[id]; }
  // The RTCScene, for benchmarks that trace bare rays against the same scene.
  void* embreeScene() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  const std::deque<Shape>* shapes_;
  Bounds3f bounds_;
};

}  // namespace molten::render
