#pragma once
// BSDFs in the local shading frame (z = shading normal), following pbrt-v4's BxDFs: Lambertian
// diffuse, diffuse transmission, dielectric (smooth or GGX rough), thin dielectric, conductor
// (smooth or GGX rough), coated diffuse and coated conductor (stochastic layers). Transmission
// carries the radiance-mode 1/eta^2 factor (DESIGN §3).

#include <optional>
#include <variant>

#include "geometry.h"
#include "molten/core/rgb.h"

namespace molten::render {

struct BsdfSample {
  Rgb f;
  Vec3f wi;
  float pdf = 0;
  bool specular = false;
  bool transmission = false;
  float etap = 1;  // relative IOR along the sampled transmission
  // The pdf is only proportional to the density (a layered BxDF's random walk): f / pdf is
  // the right weight, but MIS must ask pdf() (pbrt-v4's pdfIsProportional).
  bool pdfIsProportional = false;
};

// Which lobes of a BxDF to sample (pbrt-v4's BxDFReflTransFlags), and what the path carries:
// radiance (transmission scaled by 1/eta^2) or importance (the adjoint, unscaled).
enum class Lobes { All, Reflection, Transmission };
enum class Transport { Radiance, Importance };

// Trowbridge-Reitz (GGX) microfacet distribution with visible-normal sampling.
class TrowbridgeReitz {
 public:
  TrowbridgeReitz() = default;
  TrowbridgeReitz(float ax, float ay) : alphaX_(ax), alphaY_(ay) {}
  static float roughnessToAlpha(float roughness) { return std::sqrt(roughness); }
  bool effectivelySmooth() const { return std::max(alphaX_, alphaY_) < 1e-3f; }
  float D(const Vec3f& wm) const;
  float lambda(const Vec3f& w) const;
  float G1(const Vec3f& w) const { return 1 / (1 + lambda(w)); }
  float G(const Vec3f& wo, const Vec3f& wi) const { return 1 / (1 + lambda(wo) + lambda(wi)); }
  float D(const Vec3f& w, const Vec3f& wm) const;  // distribution of visible normals
  float pdf(const Vec3f& w, const Vec3f& wm) const { return D(w, wm); }
  Vec3f sampleWm(const Vec3f& w, Vec2f u) const;

 private:
  float alphaX_ = 0, alphaY_ = 0;
};

struct DiffuseBxdf {
  Rgb R;
  Rgb f(const Vec3f& wo, const Vec3f& wi) const;
  std::optional<BsdfSample> sample(const Vec3f& wo, float uc, Vec2f u) const;
  float pdf(const Vec3f& wo, const Vec3f& wi) const;
  bool isSpecular() const { return false; }
};

// Lambertian reflection R and Lambertian transmission T to the other side (pbrt-v4's
// DiffuseTransmissionBxDF); the side is sampled in proportion to the largest channel of each.
struct DiffuseTransmissionBxdf {
  Rgb R, T;
  Rgb f(const Vec3f& wo, const Vec3f& wi) const;
  std::optional<BsdfSample> sample(const Vec3f& wo, float uc, Vec2f u) const;
  float pdf(const Vec3f& wo, const Vec3f& wi) const;
  bool isSpecular() const { return false; }
};

struct DielectricBxdf {
  float eta = 1.5f;
  TrowbridgeReitz distribution;
  Rgb f(const Vec3f& wo, const Vec3f& wi, Transport mode = Transport::Radiance) const;
  std::optional<BsdfSample> sample(const Vec3f& wo, float uc, Vec2f u, Lobes lobes = Lobes::All,
                                   Transport mode = Transport::Radiance) const;
  float pdf(const Vec3f& wo, const Vec3f& wi, Lobes lobes = Lobes::All) const;
  bool isSpecular() const { return eta == 1 || distribution.effectivelySmooth(); }
};

// A thin sheet of dielectric (pbrt-v4's ThinDielectricBxDF): the light reflected between its two
// faces adds up to R' = 2R / (1 + R); what is transmitted leaves along -wo, undeviated.
struct ThinDielectricBxdf {
  float eta = 1.5f;
  Rgb f(const Vec3f&, const Vec3f&) const { return {}; }
  std::optional<BsdfSample> sample(const Vec3f& wo, float uc, Vec2f u) const;
  float pdf(const Vec3f&, const Vec3f&) const { return 0; }
  bool isSpecular() const { return true; }
};

struct ConductorBxdf {
  Rgb eta, k;
  TrowbridgeReitz distribution;
  // A factor on the Fresnel reflectance per channel: 1, except for a spectral conductor reduced
  // to RGB whose colour lies outside the Rec.709 gamut and so reflects more than 1 in a channel
  // (spectrum.h, conductorRgb).
  Rgb scale = Rgb(1);
  Rgb fresnel(float cosTheta) const;  // scale times the Fresnel reflectance
  Rgb f(const Vec3f& wo, const Vec3f& wi) const;
  std::optional<BsdfSample> sample(const Vec3f& wo, float uc, Vec2f u) const;
  float pdf(const Vec3f& wo, const Vec3f& wi) const;
  bool isSpecular() const { return distribution.effectivelySmooth(); }
};

// pbrt-v4's LayeredBxDF with a dielectric coat on top of a base that only reflects: a diffuse
// base is its CoatedDiffuseBxDF, a conductor its CoatedConductorBxDF. A slab of thickness lies
// between them (absorbing, or scattering with albedo and a Henyey-Greenstein phase function of
// asymmetry g); f, sample and the pdf estimate are random walks between the two interfaces (at
// most maxDepth events, nSamples walks for f and pdf). The walks' random numbers come from
// hashes of the directions, so each call repeats exactly.
template <class Base>
struct CoatedBxdf {
  DielectricBxdf top;
  Base bottom;
  float thickness = 0.01f;
  Rgb albedo;
  float g = 0;
  int maxDepth = 10, nSamples = 1;
  Rgb f(Vec3f wo, Vec3f wi) const;
  std::optional<BsdfSample> sample(Vec3f wo, float uc, Vec2f u) const;
  float pdf(Vec3f wo, Vec3f wi) const;
  // Only a smooth coat over a smooth base with a clear slab is a pure mirror (pbrt-v4's flags).
  bool isSpecular() const { return top.isSpecular() && bottom.isSpecular() && albedo.isBlack(); }
};
using CoatedDiffuseBxdf = CoatedBxdf<DiffuseBxdf>;
using CoatedConductorBxdf = CoatedBxdf<ConductorBxdf>;
extern template struct CoatedBxdf<DiffuseBxdf>;
extern template struct CoatedBxdf<ConductorBxdf>;

using Bxdf = std::variant<DiffuseBxdf, DiffuseTransmissionBxdf, DielectricBxdf, ThinDielectricBxdf,
                          ConductorBxdf, CoatedDiffuseBxdf, CoatedConductorBxdf>;

// Unpolarized Fresnel reflectance of a dielectric interface; cosTheta_i < 0 means from inside.
float frDielectric(float cosThetaI, float eta);
// Fresnel reflectance of a conductor with complex IOR eta + i k, per channel.
Rgb frConductor(float cosThetaI, const Rgb& eta, const Rgb& k);
float frConductor(float cosThetaI, float eta, float k);
// Refraction of wi about n (in wi's hemisphere convention); false on total internal reflection.
bool refract(const Vec3f& wi, Vec3f n, float eta, float* etap, Vec3f* wt);

// A BxDF placed in the shading frame of a surface point.
class Bsdf {
 public:
  Bsdf(const Bxdf& bxdf, const Vec3f& ns) : bxdf_(bxdf), frame_(Frame::fromZ(ns)) {}
  Rgb f(const Vec3f& woWorld, const Vec3f& wiWorld) const;
  std::optional<BsdfSample> sample(const Vec3f& woWorld, float uc, Vec2f u) const;
  float pdf(const Vec3f& woWorld, const Vec3f& wiWorld) const;
  bool isSpecular() const {
    return std::visit([](const auto& b) { return b.isSpecular(); }, bxdf_);
  }

 private:
  Bxdf bxdf_;
  Frame frame_;
};

}  // namespace molten::render
