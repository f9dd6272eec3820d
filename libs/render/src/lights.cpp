#include "lights.h"

#include "area_lights.h"
#include "environment_light.h"
#include "materials.h"
#include "sampler.h"

namespace molten::render {

Rgb Light::L(const SurfaceInteraction&, const Vec3f&, float) const { return {}; }
Rgb Light::Li(const LightLiSample& ls, float u) const {
  return ls.surface ? L(*ls.surface, -ls.wi, u) : ls.L;
}
Rgb Light::Le(const Vec3f&) const { return {}; }

namespace {

Rgb readEmission(const ParamList& params, const char* name) {
  const Rgb L = params.getRgb(name, SpectrumType::Illuminant).value_or(Rgb(1));
  return L * params.getFloat("scale", 1);
}

// pbrt-v4's DiffuseAreaLight: the same radiance everywhere, one-sided unless twoSided; none
// where the shape's alpha masks it (below 1: at a point whose hash exceeds the alpha).
struct DiffuseEmission {
  Rgb Le;
  bool twoSided = false;
  const FloatTexture* alpha = nullptr;
  Rgb L(const SurfaceInteraction& si, const Vec3f& w, float) const {
    if (alpha && !alphaKeeps(alpha->evaluate({si.uv, si.p, w, si.n}), hashValues(floatPairBits(si.p.x, si.p.y),
                                                                floatPairBits(si.p.z, 0), 0, 0)))
      return {};
    return twoSided || dot(si.n, w) > 0 ? Le : Rgb();
  }
  float phi(const Shape& shape, std::uint32_t prim) const {
    return kPi * (twoSided ? 2 : 1) * shape.area(prim) * Le.luminance();
  }
  bool emitsBothSides() const { return twoSided; }
};

// A point emitting into every direction (pbrt-v4's point and spot light bounds use the power
// 4π·I of the full sphere, so that phi/d² scales as the intensity does).
LightBounds pointBounds(const Vec3f& p, const Rgb& I) {
  LightBounds b;
  b.bounds.extend(p);
  b.phi = 4 * kPi * I.luminance();
  b.cosThetaO = -1;
  return b;
}

class PointLight final : public Light {
 public:
  PointLight(Vec3f p, Rgb I) : Light(LightType::DeltaPosition), p_(p), I_(I) {}
  std::optional<LightLiSample> sampleLi(const LightSampleContext& ctx, Vec2f) const override {
    const Vec3f d = p_ - ctx.p;
    const float d2 = lengthSquared(d);
    if (d2 == 0) return std::nullopt;
    return LightLiSample{I_ / d2, d / std::sqrt(d2), 1, p_, {}};
  }
  float pdfLi(const LightSampleContext&, const Vec3f&, const Vec3f&, const Vec3f&) const override {
    return 0;
  }
  float phi() const override { return 4 * kPi * I_.luminance(); }
  std::optional<LightBounds> bounds() const override { return pointBounds(p_, I_); }

 private:
  Vec3f p_;
  Rgb I_;
};

class SpotLight final : public Light {
 public:
  SpotLight(Vec3f p, Vec3f axis, Rgb I, float cosFalloffEnd, float cosFalloffStart)
      : Light(LightType::DeltaPosition),
        p_(p),
        axis_(axis),
        I_(I),
        cosEnd_(cosFalloffEnd),
        cosStart_(cosFalloffStart) {}
  std::optional<LightLiSample> sampleLi(const LightSampleContext& ctx, Vec2f) const override {
    const Vec3f d = p_ - ctx.p;
    const float d2 = lengthSquared(d);
    if (d2 == 0) return std::nullopt;
    const Vec3f wi = d / std::sqrt(d2);
    const Rgb I = I_ * falloff(dot(-wi, axis_));
    if (I.isBlack()) return std::nullopt;
    return LightLiSample{I / d2, wi, 1, p_, {}};
  }
  float pdfLi(const LightSampleContext&, const Vec3f&, const Vec3f&, const Vec3f&) const override {
    return 0;
  }
  float phi() const override {
    return I_.luminance() * 2 * kPi * ((1 - cosStart_) + (cosStart_ - cosEnd_) / 2);
  }
  std::optional<LightBounds> bounds() const override {
    // Full intensity within the falloff start, none beyond its end.
    LightBounds b = pointBounds(p_, I_);
    b.w = axis_;
    b.cosThetaO = cosStart_;
    b.cosThetaE = std::cos(std::acos(std::clamp(cosEnd_, -1.f, 1.f)) -
                           std::acos(std::clamp(cosStart_, -1.f, 1.f)));
    return b;
  }

 private:
  float falloff(float cosTheta) const {  // pbrt-v4's smoothstep falloff
    if (cosTheta <= cosEnd_) return 0;
    if (cosTheta >= cosStart_) return 1;
    const float t = (cosTheta - cosEnd_) / (cosStart_ - cosEnd_);
    return t * t * (3 - 2 * t);
  }
  Vec3f p_, axis_;
  Rgb I_;
  float cosEnd_, cosStart_;
};

class DistantLight final : public Light {
 public:
  DistantLight(Vec3f towardLight, Rgb L)
      : Light(LightType::DeltaDirection), w_(towardLight), L_(L) {}
  void preprocess(const Bounds3f& b) override {
    center_ = (b.lo + b.hi) * 0.5f;
    radius_ = b.empty() ? 0 : length(b.hi - center_);
  }
  std::optional<LightLiSample> sampleLi(const LightSampleContext& ctx, Vec2f) const override {
    return LightLiSample{L_, w_, 1, ctx.p + w_ * (2 * radius_ + length(ctx.p - center_)), {}};
  }
  float pdfLi(const LightSampleContext&, const Vec3f&, const Vec3f&, const Vec3f&) const override {
    return 0;
  }
  float phi() const override { return kPi * radius_ * radius_ * L_.luminance(); }
  std::optional<LightBounds> bounds() const override { return std::nullopt; }

 private:
  Vec3f w_;
  Rgb L_;
  Vec3f center_;
  float radius_ = 0;
};

class UniformInfiniteLight final : public Light {
 public:
  explicit UniformInfiniteLight(Rgb L) : Light(LightType::Infinite), L_(L) {}
  void preprocess(const Bounds3f& b) override {
    center_ = (b.lo + b.hi) * 0.5f;
    radius_ = b.empty() ? 0 : length(b.hi - center_);
  }
  std::optional<LightLiSample> sampleLi(const LightSampleContext& ctx, Vec2f u) const override {
    const Vec3f wi = sampleUniformSphere(u);
    return LightLiSample{L_, wi, kUniformSpherePdf,
                         ctx.p + wi * (2 * radius_ + length(ctx.p - center_)), {}};
  }
  float pdfLi(const LightSampleContext&, const Vec3f&, const Vec3f&, const Vec3f&) const override {
    return kUniformSpherePdf;
  }
  Rgb Le(const Vec3f&) const override { return L_; }
  float phi() const override { return 4 * kPi * kPi * radius_ * radius_ * L_.luminance(); }
  std::optional<LightBounds> bounds() const override { return std::nullopt; }

 private:
  Rgb L_;
  Vec3f center_;
  float radius_ = 0;
};

}  // namespace

std::unique_ptr<Light> createLight(const std::string& type, const ParamList& params,
                                   const FileLocation& where, const Transform& transform,
                                   const std::filesystem::path& dir) {
  if (type == "point") {
    const Vec3f from = params.getPoint3("from").value_or(Vec3f(0, 0, 0));
    return std::make_unique<PointLight>(transform.point(from), readEmission(params, "I"));
  }
  if (type == "spot") {
    const Vec3f from = params.getPoint3("from").value_or(Vec3f(0, 0, 0));
    const Vec3f to = params.getPoint3("to").value_or(Vec3f(0, 0, 1));
    if (from == to) throw InputError(where, "spot light: \"from\" and \"to\" must differ");
    const float cone = params.getFloat("coneangle", 30);
    const float delta = params.getFloat("conedelta", 5);
    const float toRad = kPi / 180;
    return std::make_unique<SpotLight>(
        transform.point(from), normalize(transform.vector(to - from)), readEmission(params, "I"),
        std::cos(cone * toRad), std::cos((cone - delta) * toRad));
  }
  if (type == "distant") {
    const Vec3f from = params.getPoint3("from").value_or(Vec3f(0, 0, 0));
    const Vec3f to = params.getPoint3("to").value_or(Vec3f(0, 0, 1));
    if (from == to) throw InputError(where, "distant light: \"from\" and \"to\" must differ");
    return std::make_unique<DistantLight>(normalize(transform.vector(from - to)),
                                          readEmission(params, "L"));
  }
  if (type == "infinite") {
    const std::string name = params.getString("filename", "");
    if (name.empty()) return std::make_unique<UniformInfiniteLight>(readEmission(params, "L"));
    const Param* file = params.find("filename");
    if (params.find("L"))
      throw InputError(file->where, "infinite light: give either \"L\" or \"filename\", not both");
    const std::filesystem::path path = sceneFilePath(name, dir);
    return createEnvironmentLight(path, params.getFloat("scale", 1), transform, file->where);
  }
  throw InputError(where, "unsupported light type; supported: point, spot, distant, infinite",
                   type);
}

std::vector<std::unique_ptr<Light>> createAreaLights(const AreaLightSpec& spec,
                                                     const Shape& shape) {
  if (spec.type != "diffuse")
    throw InputError(spec.where, "unsupported area light type; supported: diffuse, volume",
                     spec.type);
  // As in pbrt-v4, a shape of constant alpha 0 is an invisible light: rays never hit it, so it
  // is sampled as a delta light (without MIS) and emits everywhere.
  const FloatTexture* alpha = shape.alpha.get();
  const bool invisible = alpha && alpha->isConstant() && alpha->evaluate({}) == 0;
  return createShapeLights(
      shape,
      DiffuseEmission{readEmission(spec.params, "L"), spec.params.getBool("twosided", false),
                      invisible ? nullptr : alpha},
      invisible ? LightType::DeltaPosition : LightType::Area);
}

}  // namespace molten::render
