#pragma once
// Area lights: one light per primitive of a shape, sampled by area (triangles) or by solid angle
// (spheres, pbrt-v4's Sphere::Sample). What the surface emits is a small `Emission` policy:
//   Rgb L(const SurfaceInteraction& si, const Vec3f& w, float u) const;  // leaving si toward w
//   float phi(const Shape& shape, std::uint32_t prim) const;     // power of one primitive
//   bool emitsBothSides() const;  // else only toward the side the oriented normal points to
// so the diffuse light and the VolumeLight share the sampling and its pdf, and a light is only
// a pointer to its shape, a primitive index and the policy (no copies of mesh or field).
// sampleLi leaves L to Light::Li (LightLiSample::surface): only a point on the emitting side.

#include <cstdint>
#include <optional>

#include "lights.h"

namespace molten::render {

// Whether a light whose emission is `e` can emit from si toward w (its side, for one-sided ones).
template <class Emission>
bool emitsToward(const Emission& e, const SurfaceInteraction& si, const Vec3f& w) {
  return e.emitsBothSides() || dot(si.n, w) > 0;
}

template <class Emission>
class TriangleLight final : public Light {
 public:
  TriangleLight(const Shape& shape, std::uint32_t tri, Emission emission, LightType type)
      : Light(type), shape_(&shape), tri_(tri), area_(mesh().area(tri)), emission_(emission) {}
  std::optional<LightLiSample> sampleLi(const LightSampleContext& ctx, Vec2f u) const override {
    const auto b = sampleUniformTriangle(u);
    const std::uint32_t* idx = &mesh().indices[3 * tri_];
    const Vec3f p = mesh().p[idx[0]] * b[0] + mesh().p[idx[1]] * b[1] + mesh().p[idx[2]] * b[2];
    const Vec3f d = p - ctx.p;
    const float d2 = lengthSquared(d);
    if (d2 == 0) return std::nullopt;
    const Vec3f wi = d / std::sqrt(d2);
    const SurfaceInteraction si = shape_->interaction(tri_, b[1], b[2], p, {}, 0, false);
    const float cosLight = absDot(si.n, wi);
    if (cosLight == 0 || !emitsToward(emission_, si, -wi)) return std::nullopt;
    return LightLiSample{{}, wi, d2 / (cosLight * area_), si.p, si};
  }
  float pdfLi(const LightSampleContext& ctx, const Vec3f& wi, const Vec3f& pLight,
              const Vec3f& nLight) const override {
    const float cosLight = absDot(nLight, wi);
    if (cosLight == 0) return 0;
    return lengthSquared(pLight - ctx.p) / (cosLight * area_);
  }
  Rgb L(const SurfaceInteraction& si, const Vec3f& w, float u) const override {
    return emission_.L(si, w, u);
  }
  void preprocess(const Bounds3f&) override { phi_ = emission_.phi(*shape_, tri_); }
  float phi() const override { return phi_; }
  std::optional<LightBounds> bounds() const override {
    const std::uint32_t* idx = &mesh().indices[3 * tri_];
    LightBounds b;
    for (int k = 0; k < 3; ++k) b.bounds.extend(mesh().p[idx[k]]);
    b.twoSided = emission_.emitsBothSides();
    // The side Shape::interaction orients the geometric normal to: toward the interpolated
    // shading normal if there is one, which may change sides inside the face when the vertex
    // normals disagree (then both sides may emit).
    Vec3f n = mesh().normal(tri_);
    if (!mesh().n.empty()) {
      n = mesh().flipNormals ? -n : n;  // undo: interaction ignores flipNormals with normals
      int positive = 0, negative = 0;
      for (int k = 0; k < 3; ++k) {
        const float c = dot(n, mesh().n[idx[k]]);
        positive += c > 0;
        negative += c < 0;
      }
      if (negative > 0 && positive == 0) n = -n;
      if (negative > 0 && positive > 0) b.twoSided = true;
    }
    // A degenerate face (no normal) emits nothing: phi 0 keeps it out of the BVH.
    b.phi = area_ > 0 && std::isfinite(n.x + n.y + n.z) ? phi_ : 0.f;
    b.w = b.phi > 0 ? n : Vec3f(0, 0, 1);
    return b;
  }

 private:
  const TriangleMesh& mesh() const { return std::get<TriangleMesh>(shape_->geometry); }
  const Shape* shape_;
  std::uint32_t tri_;
  float area_;
  float phi_ = 0;
  Emission emission_;
};

template <class Emission>
class SphereLight final : public Light {
 public:
  SphereLight(const Shape& shape, Emission emission, LightType type)
      : Light(type), shape_(&shape), emission_(emission) {}
  std::optional<LightLiSample> sampleLi(const LightSampleContext& ctx, Vec2f u) const override {
    const Sphere& sphere = std::get<Sphere>(shape_->geometry);
    const Vec3f c = sphere.center;
    const float r = sphere.radius;
    const float dc2 = lengthSquared(c - ctx.p);
    if (dc2 <= r * r) {  // inside: sample by area
      const Vec3f p = c + sampleUniformSphere(u) * r;
      const Vec3f d = p - ctx.p;
      const float d2 = lengthSquared(d);
      if (d2 == 0) return std::nullopt;
      const Vec3f wi = d / std::sqrt(d2);
      const SurfaceInteraction si = shape_->interaction(0, 0, 0, p, {}, 0, withUv());
      const float cosLight = absDot(si.n, wi);
      if (cosLight == 0 || !emitsToward(emission_, si, -wi)) return std::nullopt;
      return LightLiSample{{}, wi, d2 / (cosLight * sphere.area()), si.p, si};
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
    const SurfaceInteraction si =
        shape_->interaction(0, 0, 0, c + frame.fromLocal(-w) * r, {}, 0, withUv());
    const Vec3f wi = normalize(si.p - ctx.p);
    if (!emitsToward(emission_, si, -wi)) return std::nullopt;
    return LightLiSample{{}, wi, 1 / (2 * kPi * oneMinusCosThetaMax), si.p, si};
  }
  float pdfLi(const LightSampleContext& ctx, const Vec3f& wi, const Vec3f& pLight,
              const Vec3f& nLight) const override {
    const Sphere& sphere = std::get<Sphere>(shape_->geometry);
    const float r = sphere.radius;
    const float dc2 = lengthSquared(sphere.center - ctx.p);
    if (dc2 <= r * r) {
      const float cosLight = absDot(nLight, wi);
      return cosLight == 0 ? 0 : lengthSquared(pLight - ctx.p) / (cosLight * sphere.area());
    }
    const float sin2ThetaMax = r * r / dc2;
    const float cosThetaMax = safeSqrt(1 - sin2ThetaMax);
    const float oneMinusCosThetaMax =
        sin2ThetaMax < 0.00068523f ? sin2ThetaMax / 2 : 1 - cosThetaMax;
    return 1 / (2 * kPi * oneMinusCosThetaMax);
  }
  Rgb L(const SurfaceInteraction& si, const Vec3f& w, float u) const override {
    return emission_.L(si, w, u);
  }
  void preprocess(const Bounds3f&) override { phi_ = emission_.phi(*shape_, 0); }
  float phi() const override { return phi_; }
  std::optional<LightBounds> bounds() const override {
    LightBounds b;
    b.bounds = shape_->bounds();
    b.phi = phi_;
    b.cosThetaO = -1;  // normals in every direction
    b.twoSided = emission_.emitsBothSides();
    return b;
  }

 private:
  bool withUv() const { return shape_->alpha != nullptr; }  // the emission's alpha reads uv
  const Shape* shape_;
  float phi_ = 0;
  Emission emission_;
};

// Creates the lights of every primitive of `shape` with one emission policy; `type` is Area,
// or DeltaPosition for a light that rays cannot hit (sampled without MIS).
template <class Emission>
std::vector<std::unique_ptr<Light>> createShapeLights(const Shape& shape, const Emission& e,
                                                      LightType type = LightType::Area) {
  std::vector<std::unique_ptr<Light>> lights;
  if (std::holds_alternative<TriangleMesh>(shape.geometry)) {
    for (std::uint32_t t = 0; t < shape.primitiveCount(); ++t)
      lights.push_back(std::make_unique<TriangleLight<Emission>>(shape, t, e, type));
  } else {
    lights.push_back(std::make_unique<SphereLight<Emission>>(shape, e, type));
  }
  return lights;
}

}  // namespace molten::render
