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
  bool hasLens() const { return lensRadius_ > 0; }

 private:
  Transform worldFromCamera_;
  float tanHalfFov_;
  float screen_[4];  // x0 x1 y0 y1
  float xRes_, yRes_;
  float lensRadius_, focalDistance_;
};

// Samples a filter offset from the pixel centre in proportion to the filter's value. The Gaussian
// is tabulated per axis (bin averages) and sampled through its inverse CDF, stored at 1024 evenly
// spaced probabilities and interpolated linearly; that piecewise-constant density is the filter
// actually applied, so every sample has weight 1: the pixel value is the plain mean of the
// radiance samples, and partial renders merge exactly by their sample counts.
class FilterSampler {
 public:
  explicit FilterSampler(const FilterSettings& settings);
  Vec2f sample(Vec2f u) const;

 private:
  struct Axis {
    float radius, sigma;
    std::vector<float> inverseCdf;  // x at u = k / (size - 1) (empty: box)
    float sample(float u) const;
    float gaussian(float x) const { return std::exp(-x * x / (2 * sigma * sigma)); }
  };
  static Axis makeAxis(const FilterSettings& s, float radius);
  Axis x_, y_;
};

}  // namespace molten::render
