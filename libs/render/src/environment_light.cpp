// pbrt-v4's image infinite light: an equal-area octahedral environment map (square image),
// looked up at the nearest texel and importance-sampled by its piecewise-constant luminance.

#include "environment_light.h"

#include <numeric>

#include "molten/image/image.h"

namespace molten::render {

Vec3f equalAreaSquareToSphere(Vec2f p) {
  const float u = 2 * p.x - 1, v = 2 * p.y - 1;
  const float up = std::fabs(u), vp = std::fabs(v);
  const float signedDistance = 1 - (up + vp);
  const float r = 1 - std::fabs(signedDistance);
  const float phi = (r == 0 ? 1 : (vp - up) / r + 1) * kPi / 4;
  const float z = std::copysign(1 - r * r, signedDistance);
  const float cosPhi = std::copysign(std::cos(phi), u), sinPhi = std::copysign(std::sin(phi), v);
  return {cosPhi * r * safeSqrt(2 - r * r), sinPhi * r * safeSqrt(2 - r * r), z};
}

Vec2f equalAreaSphereToSquare(const Vec3f& d) {
  const float x = std::fabs(d.x), y = std::fabs(d.y), z = std::fabs(d.z);
  const float r = safeSqrt(1 - z);
  const float a = std::max(x, y), b = a == 0 ? 0 : std::min(x, y) / a;
  float phi = std::atan(b) * 2 / kPi;
  if (x < y) phi = 1 - phi;
  float v = phi * r, u = r - v;
  if (d.z < 0) {
    std::swap(u, v);
    u = 1 - u;
    v = 1 - v;
  }
  u = std::copysign(u, d.x);
  v = std::copysign(v, d.y);
  return {0.5f * (u + 1), 0.5f * (v + 1)};
}

namespace {

class EnvironmentLight final : public Light {
 public:
  EnvironmentLight(Image rgb, float scale, const Transform& worldFromLight)
      : Light(LightType::Infinite),
        image_(std::move(rgb)),
        scale_(scale),
        worldFromLight_(worldFromLight) {
    const int n = image_.width;
    std::vector<double> weight(std::size_t(n) * n);
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x)
        weight[std::size_t(y) * n + x] = std::max(0.f, texel(x, y).luminance());
    // Marginal over rows, conditional within each row.
    rowCdf_.assign(std::size_t(n) + 1, 0);
    columnCdf_.assign(std::size_t(n) * (n + 1), 0);
    for (int y = 0; y < n; ++y) {
      double* cdf = &columnCdf_[std::size_t(y) * (n + 1)];
      for (int x = 0; x < n; ++x) cdf[x + 1] = cdf[x] + weight[std::size_t(y) * n + x];
      rowCdf_[std::size_t(y) + 1] = rowCdf_[std::size_t(y)] + cdf[n];
    }
    total_ = rowCdf_.back();
    meanLuminance_ = total_ / double(n * n);
  }

  void preprocess(const Bounds3f& b) override {
    center_ = (b.lo + b.hi) * 0.5f;
    radius_ = b.empty() ? 0 : length(b.hi - center_);
  }

  std::optional<LightLiSample> sampleLi(const LightSampleContext& ctx, Vec2f u) const override {
    if (!(total_ > 0)) return std::nullopt;
    const int n = image_.width;
    const int y = pick(&rowCdf_[0], n, u.y * total_);
    const double* cdf = &columnCdf_[std::size_t(y) * (n + 1)];
    const int x = pick(cdf, n, u.x * cdf[n]);
    // Uniform within the texel: reuse the fractional positions of u inside the chosen bins.
    const double fy = (u.y * total_ - rowCdf_[std::size_t(y)]) /
                      (rowCdf_[std::size_t(y) + 1] - rowCdf_[std::size_t(y)]);
    const double fx = (u.x * cdf[n] - cdf[x]) / (cdf[x + 1] - cdf[x]);
    const Vec2f uv{float((x + std::clamp(fx, 0.0, 1.0)) / n),
                   float((y + std::clamp(fy, 0.0, 1.0)) / n)};
    const Vec3f wLight = equalAreaSquareToSphere(uv);
    const Vec3f wi = normalize(worldFromLight_.vector(wLight));
    const float pdf = texelPdf(x, y);
    if (pdf == 0) return std::nullopt;
    return LightLiSample{texel(x, y) * scale_, wi, pdf,
                         ctx.p + wi * (2 * radius_ + length(ctx.p - center_)), {}};
  }

  float pdfLi(const LightSampleContext&, const Vec3f& wi, const Vec3f&,
              const Vec3f&) const override {
    const auto [x, y] = texelOf(wi);
    return texelPdf(x, y);
  }

  Rgb Le(const Vec3f& dir) const override {
    const auto [x, y] = texelOf(dir);
    return texel(x, y) * scale_;
  }

  std::optional<LightBounds> bounds() const override { return std::nullopt; }
  float phi() const override {
    return float(4 * kPi * kPi * radius_ * radius_ * scale_ * meanLuminance_);
  }

 private:
  static int pick(const double* cdf, int n, double value) {
    // cdf[i] <= value < cdf[i + 1]: bin i is never empty.
    const int i = int(std::upper_bound(cdf, cdf + n + 1, value) - cdf) - 1;
    return std::clamp(i, 0, n - 1);
  }
  std::pair<int, int> texelOf(const Vec3f& dirWorld) const {
    const Vec2f uv = equalAreaSphereToSquare(normalize(worldFromLight_.inverse().vector(dirWorld)));
    const int n = image_.width;
    return {std::clamp(int(uv.x * n), 0, n - 1), std::clamp(int(uv.y * n), 0, n - 1)};
  }
  // Solid-angle density: texel probability spread over its 4 pi / n^2 steradians.
  float texelPdf(int x, int y) const {
    if (!(total_ > 0)) return 0;
    const double w = std::max(0.f, texel(x, y).luminance());
    return float(w / total_ * double(image_.width) * double(image_.width) / (4 * kPi));
  }
  Rgb texel(int x, int y) const {
    return {image_.at(x, y, 0), image_.at(x, y, 1), image_.at(x, y, 2)};
  }

  Image image_;
  float scale_;
  Transform worldFromLight_;
  std::vector<double> rowCdf_, columnCdf_;
  double total_ = 0, meanLuminance_ = 0;
  Vec3f center_;
  float radius_ = 0;
};

}  // namespace

std::unique_ptr<Light> createEnvironmentLight(const std::filesystem::path& file, float scale,
                                              const Transform& worldFromLight,
                                              const FileLocation& where) {
  Image rgb = readLinearRgb(file, where);
  if (rgb.width != rgb.height)
    throw InputError(where,
                     "infinite light: the environment map must be square (pbrt-v4's equal-area "
                     "octahedral layout), got " +
                         std::to_string(rgb.width) + "x" + std::to_string(rgb.height),
                     file.string());
  return std::make_unique<EnvironmentLight>(std::move(rgb), scale, worldFromLight);
}

}  // namespace molten::render
