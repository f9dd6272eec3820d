#include "lights.h"

#include "environment_light.h"

namespace molten::render {

Rgb Light::L(const Vec3f&, const Vec3f&, Vec2f, const Vec3f&) const { return {}; }
Rgb Light::Le(const Vec3f&) const { return {}; }

namespace {

Rgb readEmission(const ParamList& params, const char* name) {
  const Rgb L = params.getRgb(name).value_or(Rgb(1));
  return L * params.getFloat("scale", 1);
}

class PointLight final : public Light {
 public:
  PointLight(Vec3f p, Rgb I) : Light(LightType::DeltaPosition), p_(p), I_(I) {}
  std::optional<LightLiSample> sampleLi(const LightSampleContext& ctx, Vec2f) const override {
    const Vec3f d = p_ - ctx.p;
    const float d2 = lengthSquared(d);
    if (d2 == 0) return std::nullopt;
    return LightLiSample{I_ / d2, d / std::sqrt(d2), 1, p_};
  }
  float pdfLi(const LightSampleContext&, const Vec3f&, const Vec3f&, const Vec3f&) const override {
    return 0;
  }
  float phi() const override { return 4 * kPi * I_.luminance(); }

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
    return LightLiSample{I / d2, wi, 1, p_};
  }
  float pdfLi(const LightSampleContext&, const Vec3f&, const Vec3f&, const Vec3f&) const override {
    return 0;
  }
  float phi() const override {
    return I_.luminance() * 2 * kPi * ((1 - cosStart_) + (cosStart_ - cosEnd_) / 2);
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
    return LightLiSample{L_, w_, 1, ctx.p + w_ * (2 * radius_ + length(ctx.p - center_))};
  }
  float pdfLi(const LightSampleContext&, const Vec3f&, const Vec3f&, const Vec3f&) const override {
    return 0;
  }
  float phi() const override { return kPi * radius_ * radius_ * L_.luminance(); }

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
                         ctx.p + wi * (2 * radius_ + length(ctx.p - center_))};
  }
  float pdfLi(const LightSampleContext&, const Vec3f&, const Vec3f&, const Vec3f&) const override {
    return kUniformSpherePdf;
  }
  Rgb Le(const Vec3f&) const override { return L_; }
  float phi() const override { return 4 * kPi * kPi * radius_ * radius_ * L_.luminance(); }

 private:
  Rgb L_;
  Vec3f center_;
  float radius_ = 0;
};

// Diffuse emission of one triangle of a mesh, sampled uniformly by area.
class TriangleAreaLight final : public Light {
 public:
  TriangleAreaLight(const TriangleMesh& mesh, std::uint32_t tri, Rgb L, bool twoSided)
      : Light(LightType::Area),
        mesh_(&mesh),
        tri_(tri),
        L_(L),
        n_(mesh.normal(tri)),
        area_(mesh.area(tri)),
        twoSided_(twoSided) {}
  std::optional<LightLiSample> sampleLi(const LightSampleContext& ctx, Vec2f u) const override {
    const auto b = sampleUniformTriangle(u);
    const std::uint32_t* idx = &mesh_->indices[3 * tri_];
    const Vec3f p = mesh_->p[idx[0]] * b[0] + mesh_->p[idx[1]] * b[1] + mesh_->p[idx[2]] * b[2];
    const Vec3f n = n_;
    const Vec3f d = p - ctx.p;
    const float d2 = lengthSquared(d);
    if (d2 == 0) return std::nullopt;
    const Vec3f wi = d / std::sqrt(d2);
    const float cosLight = absDot(n, wi);
    if (cosLight == 0) return std::nullopt;
    const Rgb Le = L(p, n, {}, -wi);
    if (Le.isBlack()) return std::nullopt;
    return LightLiSample{Le, wi, d2 / (cosLight * area_), p};
  }
  float pdfLi(const LightSampleContext& ctx, const Vec3f& wi, const Vec3f& pLight,
              const Vec3f& nLight) const override {
    const float cosLight = absDot(nLight, wi);
    if (cosLight == 0) return 0;
    return lengthSquared(pLight - ctx.p) / (cosLight * area_);
  }
  Rgb L(const Vec3f&, const Vec3f& n, Vec2f, const Vec3f& w) const override {
    return twoSided_ || dot(n, w) > 0 ? L_ : Rgb();
  }
  float phi() const override { return kPi * (twoSided_ ? 2 : 1) * area_ * L_.luminance(); }

 private:
  const TriangleMesh* mesh_;
  std::uint32_t tri_;
  Rgb L_;
  Vec3f n_;  // cached: sampling needs them on every call
  float area_;
  bool twoSided_;
};

// Diffuse emission of a sphere, sampled by the solid angle of its cone (pbrt-v4's Sphere::Sample).
class SphereAreaLight final : public Light {
 public:
  SphereAreaLight(const Sphere& sphere, Rgb L, bool twoSided)
      : Light(LightType::Area), sphere_(&sphere), L_(L), twoSided_(twoSided) {}
  std::optional<LightLiSample> sampleLi(const LightSampleContext& ctx, Vec2f u) const override {
    const Vec3f c = sphere_->center;
    const float r = sphere_->radius;
    const float dc2 = lengthSquared(c - ctx.p);
    if (dc2 <= r * r) {  // inside: sample by area
      const Vec3f n = sampleUniformSphere(u);
      const Vec3f p = c + n * r;
      const Vec3f d = p - ctx.p;
      const float d2 = lengthSquared(d);
      if (d2 == 0) return std::nullopt;
      const Vec3f wi = d / std::sqrt(d2);
      const Vec3f ns = sphere_->reverseOrientation ? -n : n;
      const float cosLight = absDot(n, wi);
      if (cosLight == 0) return std::nullopt;
      const Rgb Le = L(p, ns, {}, -wi);
      if (Le.isBlack()) return std::nullopt;
      return LightLiSample{Le, wi, d2 / (cosLight * sphere_->area()), p};
    }
    const float dc = std::sqrt(dc2);
    const float sinThetaMax = r / dc, sin2ThetaMax = sinThetaMax * sinThetaMax;
    const float cosThetaMax = safeSqrt(1 - sin2ThetaMax);
    float oneMinusCosThetaMax = 1 - cosThetaMax;
    float cosTheta = (cosThetaMax - 1) * u.x + 1;
    float sin2Theta = 1 - cosTheta * cosTheta;
    if (sin2ThetaMax < 0.00068523f) {  // small cones: Taylor expansion for precision
      sin2Theta = sin2ThetaMax * u.x;
      cosTheta = std::sqrt(1 - sin2Theta);
      oneMinusCosThetaMax = sin2ThetaMax / 2;
    }
    const float cosAlpha =
        sin2Theta / sinThetaMax + cosTheta * safeSqrt(1 - sin2Theta / sin2ThetaMax);
    const float sinAlpha = safeSqrt(1 - cosAlpha * cosAlpha);
    const Vec3f w = sphericalDirection(sinAlpha, cosAlpha, 2 * kPi * u.y);
    const Frame frame = Frame::fromZ((c - ctx.p) / dc);
    const Vec3f n = frame.fromLocal(-w);
    const Vec3f p = c + n * r;
    const Vec3f wi = normalize(p - ctx.p);
    const Rgb Le = L(p, sphere_->reverseOrientation ? -n : n, {}, -wi);
    if (Le.isBlack()) return std::nullopt;
    return LightLiSample{Le, wi, 1 / (2 * kPi * oneMinusCosThetaMax), p};
  }
  float pdfLi(const LightSampleContext& ctx, const Vec3f& wi, const Vec3f& pLight,
              const Vec3f& nLight) const override {
    const Vec3f c = sphere_->center;
    const float r = sphere_->radius;
    const float dc2 = lengthSquared(c - ctx.p);
    if (dc2 <= r * r) {
      const float cosLight = absDot(nLight, wi);
      return cosLight == 0 ? 0 : lengthSquared(pLight - ctx.p) / (cosLight * sphere_->area());
    }
    const float sin2ThetaMax = r * r / dc2;
    const float cosThetaMax = safeSqrt(1 - sin2ThetaMax);
    const float oneMinusCosThetaMax =
        sin2ThetaMax < 0.00068523f ? sin2ThetaMax / 2 : 1 - cosThetaMax;
    return 1 / (2 * kPi * oneMinusCosThetaMax);
  }
  Rgb L(const Vec3f&, const Vec3f& n, Vec2f, const Vec3f& w) const override {
    return twoSided_ || dot(n, w) > 0 ? L_ : Rgb();
  }
  float phi() const override {
    return kPi * (twoSided_ ? 2 : 1) * sphere_->area() * L_.luminance();
  }

 private:
  const Sphere* sphere_;
  Rgb L_;
  bool twoSided_;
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
    const std::filesystem::path path =
        std::filesystem::path(name).is_absolute() ? std::filesystem::path(name) : dir / name;
    return createEnvironmentLight(path, params.getFloat("scale", 1), transform, file->where);
  }
  throw InputError(where, "unsupported light type; supported: point, spot, distant, infinite",
                   type);
}

std::vector<std::unique_ptr<Light>> createAreaLights(const AreaLightSpec& spec,
                                                     const Shape& shape) {
  if (spec.type != "diffuse")
    throw InputError(spec.where, "unsupported area light type; supported: diffuse", spec.type);
  const Rgb L = readEmission(spec.params, "L");
  const bool twoSided = spec.params.getBool("twosided", false);
  std::vector<std::unique_ptr<Light>> lights;
  if (const auto* mesh = std::get_if<TriangleMesh>(&shape.geometry)) {
    for (std::uint32_t t = 0; t < mesh->triangleCount(); ++t)
      lights.push_back(std::make_unique<TriangleAreaLight>(*mesh, t, L, twoSided));
  } else {
    lights.push_back(
        std::make_unique<SphereAreaLight>(std::get<Sphere>(shape.geometry), L, twoSided));
  }
  return lights;
}

}  // namespace molten::render
