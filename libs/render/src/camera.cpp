#include "camera.h"

#include <limits>

namespace molten::render {

PerspectiveCamera::PerspectiveCamera(const CameraSettings& s, int xResolution, int yResolution)
    : worldFromCamera_(s.worldFromCamera),
      tanHalfFov_(std::tan(s.fov * kPi / 360)),
      xRes_(float(xResolution)),
      yRes_(float(yResolution)),
      lensRadius_(s.lensRadius),
      focalDistance_(s.focalDistance) {
  if (s.screenWindow) {
    for (int i = 0; i < 4; ++i) screen_[i] = (*s.screenWindow)[std::size_t(i)];
  } else {
    const float frame = s.frameAspectRatio > 0 ? s.frameAspectRatio : xRes_ / yRes_;
    if (frame > 1) {
      screen_[0] = -frame, screen_[1] = frame, screen_[2] = -1, screen_[3] = 1;
    } else {
      screen_[0] = -1, screen_[1] = 1, screen_[2] = -1 / frame, screen_[3] = 1 / frame;
    }
  }
}

void PerspectiveCamera::generateRay(Vec2f pFilm, Vec2f uLens, Vec3f* origin,
                                    Vec3f* direction) const {
  // Raster -> screen: x grows to the right, raster y grows downward (screen y upward).
  const float sx = screen_[0] + pFilm.x / xRes_ * (screen_[1] - screen_[0]);
  const float sy = screen_[3] - pFilm.y / yRes_ * (screen_[3] - screen_[2]);
  Vec3f o(0, 0, 0);
  Vec3f d = normalize(Vec3f(sx * tanHalfFov_, sy * tanHalfFov_, 1));
  if (lensRadius_ > 0) {
    const Vec2f lens = sampleUniformDiskConcentric(uLens);
    const Vec3f focus = d * (focalDistance_ / d.z);
    o = Vec3f(lens.x * lensRadius_, lens.y * lensRadius_, 0);
    d = normalize(focus - o);
  }
  *origin = worldFromCamera_.point(o);
  *direction = normalize(worldFromCamera_.vector(d));
}

PixelFootprint::PixelFootprint(const PerspectiveCamera& camera, int samplesPerPixel)
    : scale_(std::max(0.125f, 1 / std::sqrt(float(samplesPerPixel)))) {
  const Vec2f lensCentre{0.5f, 0.5f};
  Vec3f d;
  camera.generateRay({0, 0}, lensCentre, &origin_, &d);
  // Along the film's diagonal, as pbrt-v4 searches it.
  constexpr int kSteps = 512;
  constexpr float kInf = std::numeric_limits<float>::infinity();
  turn_.fill(Vec3f(kInf, kInf, kInf));
  for (int i = 0; i < kSteps; ++i) {
    const float f = float(i) / float(kSteps - 1);
    const Vec2f pFilm{f * camera.xResolution(), f * camera.yResolution()};
    Vec3f o;
    camera.generateRay(pFilm, lensCentre, &o, &d);
    const Frame frame = Frame::fromZ(d);
    const Vec2f neighbours[2] = {{pFilm.x + 1, pFilm.y}, {pFilm.x, pFilm.y + 1}};
    for (int axis = 0; axis < 2; ++axis) {
      Vec3f dNext;
      camera.generateRay(neighbours[axis], lensCentre, &o, &dNext);
      const Vec3f turn = normalize(frame.toLocal(dNext)) - Vec3f(0, 0, 1);
      if (length(turn) < length(turn_[std::size_t(axis)])) turn_[std::size_t(axis)] = turn;
    }
  }
}

std::array<Vec3f, 2> PixelFootprint::dpdxy(const Vec3f& p, const Vec3f& n) const {
  const Vec3f toP = p - origin_;
  const Frame frame = Frame::fromZ(normalize(toP));
  std::array<Vec3f, 2> dp;
  for (std::size_t axis = 0; axis < 2; ++axis) {
    const Vec3f dir = frame.fromLocal(turn_[axis] + Vec3f(0, 0, 1));
    const float t = dot(n, toP) / dot(n, dir);
    dp[axis] = std::isfinite(t) ? (origin_ + dir * t - p) * scale_ : Vec3f(0, 0, 0);
  }
  return dp;
}

FilterSampler::FilterSampler(const FilterSettings& s)
    : x_(makeAxis(s, s.xRadius)), y_(makeAxis(s, s.yRadius)) {}

FilterSampler::Axis FilterSampler::makeAxis(const FilterSettings& s, float radius) {
  Axis axis{radius, s.sigma, {}};
  if (s.kind == FilterKind::Box) return axis;
  // pbrt-v4's Gaussian, shifted to reach 0 at the radius; tabulated as exact-enough bin averages.
  auto gauss = [&](double x) { return double(axis.gaussian(float(x))); };
  const int bins = 64, sub = 32;
  std::vector<double> cdf{0};
  for (int i = 0; i < bins; ++i) {
    double sum = 0;
    for (int k = 0; k < sub; ++k) {
      const double x = -radius + (i + (k + 0.5) / sub) * (2.0 * radius / bins);
      sum += std::max(0.0, gauss(x) - gauss(radius));
    }
    cdf.push_back(cdf.back() + sum / sub);
  }
  const int entries = 1025;
  for (int k = 0, i = 0; k < entries; ++k) {
    const double u = double(k) / (entries - 1) * cdf.back();
    while (i < bins - 1 && cdf[std::size_t(i) + 1] < u) ++i;
    const double width = cdf[std::size_t(i) + 1] - cdf[std::size_t(i)];
    const double t = width > 0 ? std::clamp((u - cdf[std::size_t(i)]) / width, 0.0, 1.0) : 0.5;
    axis.inverseCdf.push_back(float(-radius + (i + t) * (2.0 * radius / bins)));
  }
  return axis;
}

float FilterSampler::Axis::sample(float u) const {
  if (inverseCdf.empty()) return (2 * u - 1) * radius;
  const float scaled = u * float(inverseCdf.size() - 1);
  const std::size_t i = std::min(std::size_t(scaled), inverseCdf.size() - 2);
  const float t = scaled - float(i);
  return (1 - t) * inverseCdf[i] + t * inverseCdf[i + 1];
}

Vec2f FilterSampler::sample(Vec2f u) const { return {x_.sample(u.x), y_.sample(u.y)}; }

}  // namespace molten::render
