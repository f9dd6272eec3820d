#pragma once
// pbrt-v4's perspective camera (fov on the shorter image axis, raster y downward, thin lens) and
// pixel-filter importance sampling.

#include <vector>

#include "scene_data.h"

namespace molten::render {

class PerspectiveCamera {
 public:
  PerspectiveCamera(const CameraSettings& settings, int xResolution, int yResolution);
  // pFilm in raster coordinates of the full image; returns a world-space ray (unit direction).
  void generateRay(Vec2f pFilm, Vec2f uLens, Vec3f* origin, Vec3f* direction) const;

 private:
  Transform worldFromCamera_;
  float tanHalfFov_;
  float screen_[4];  // x0 x1 y0 y1
  float xRes_, yRes_;
  float lensRadius_, focalDistance_;
};

// Samples a filter offset from the pixel centre in proportion to the filter's value, with a
// weight of mean 1 (the pixel value is then the plain mean of weight * radiance, which makes
// partial renders merge exactly by sample counts).
class FilterSampler {
 public:
  explicit FilterSampler(const FilterSettings& settings);
  Vec2f sample(Vec2f u, float* weight) const;

 private:
  struct Axis {
    float radius, sigma;
    std::vector<float> value;  // bin averages of the 1D filter (empty: box)
    std::vector<float> cdf;
    float sample(float u, float* weight) const;
    float gaussian(float x) const { return std::exp(-x * x / (2 * sigma * sigma)); }
  };
  static Axis makeAxis(const FilterSettings& s, float radius);
  Axis x_, y_;
};

}  // namespace molten::render
