#pragma once
// pbrt-v4's perspective camera (fov on the shorter image axis, raster y downward, thin lens) and
// pixel-filter importance sampling.

#include <array>
#include <vector>

#include "scene_data.h"

namespace molten::render {

class PerspectiveCamera {
 public:
  PerspectiveCamera(const CameraSettings& settings, int xResolution, int yResolution);
  // pFilm in raster coordinates of the full image; returns a world-space ray (unit direction).
  void generateRay(Vec2f pFilm, Vec2f uLens, Vec3f* origin, Vec3f* direction) const;
  bool hasLens() const { return lensRadius_ > 0; }
  float xResolution() const { return xRes_; }
  float yResolution() const { return yRes_; }

 private:
  Transform worldFromCamera_;
  float tanHalfFov_;
  float screen_[4];  // x0 x1 y0 y1
  float xRes_, yRes_;
  float lensRadius_, focalDistance_;
};

// How far a surface point moves from one pixel to the next, where no ray differentials are
// known (molten traces none): pbrt-v4's camera approximation, which its bump mapping takes
// its finite-difference step from. A ray from the lens centre through the point, turned by the
// smallest change of direction between neighbouring pixels anywhere on the film, meets the
// point's tangent plane at dp/dx (and dp/dy) from it; both are scaled by max(1/8, 1/√spp), as
// pbrt-v4 scales its ray differentials for the samples per pixel.
class PixelFootprint {
 public:
  PixelFootprint(const PerspectiveCamera& camera, int samplesPerPixel);
  PixelFootprint() = default;  // none: dpdxy is zero
  // dp/dx and dp/dy at p on a surface with normal n (zero where the plane is edge-on).
  std::array<Vec3f, 2> dpdxy(const Vec3f& p, const Vec3f& n) const;

 private:
  Vec3f origin_;
  // The smallest change of a unit ray direction to its neighbour in x and in y, in the frame
  // around the ray (Frame::fromZ).
  std::array<Vec3f, 2> turn_{};
  float scale_ = 0;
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
