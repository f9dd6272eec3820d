#include "bxdf.h"

#include <complex>

namespace molten::render {
namespace {

float cosTheta(const Vec3f& w) { return w.z; }
float cos2Theta(const Vec3f& w) { return w.z * w.z; }
float absCosTheta(const Vec3f& w) { return std::fabs(w.z); }
float sin2Theta(const Vec3f& w) { return std::max(0.f, 1 - cos2Theta(w)); }
float tan2Theta(const Vec3f& w) { return sin2Theta(w) / cos2Theta(w); }
float cosPhi(const Vec3f& w) {
  const float s = std::sqrt(sin2Theta(w));
  return s == 0 ? 1 : std::clamp(w.x / s, -1.f, 1.f);
}
float sinPhi(const Vec3f& w) {
  const float s = std::sqrt(sin2Theta(w));
  return s == 0 ? 0 : std::clamp(w.y / s, -1.f, 1.f);
}
bool sameHemisphere(const Vec3f& a, const Vec3f& b) { return a.z * b.z > 0; }

float frComplex(float cosThetaI, std::complex<float> eta) {
  using Complex = std::complex<float>;
  cosThetaI = std::clamp(cosThetaI, 0.f, 1.f);
  const float sin2ThetaI = 1 - cosThetaI * cosThetaI;
  const Complex sin2ThetaT = sin2ThetaI / (eta * eta);
  const Complex cosThetaT = std::sqrt(Complex(1) - sin2ThetaT);
  const Complex rParl = (eta * cosThetaI - cosThetaT) / (eta * cosThetaI + cosThetaT);
  const Complex rPerp = (cosThetaI - eta * cosThetaT) / (cosThetaI + eta * cosThetaT);
  return (std::norm(rParl) + std::norm(rPerp)) / 2;
}

}  // namespace

float frDielectric(float cosThetaI, float eta) {
  cosThetaI = std::clamp(cosThetaI, -1.f, 1.f);
  if (cosThetaI < 0) {
    eta = 1 / eta;
    cosThetaI = -cosThetaI;
  }
  const float sin2ThetaI = 1 - cosThetaI * cosThetaI;
  const float sin2ThetaT = sin2ThetaI / (eta * eta);
  if (sin2ThetaT >= 1) return 1;
  const float cosThetaT = safeSqrt(1 - sin2ThetaT);
  const float rParl = (eta * cosThetaI - cosThetaT) / (eta * cosThetaI + cosThetaT);
  const float rPerp = (cosThetaI - eta * cosThetaT) / (cosThetaI + eta * cosThetaT);
  return (rParl * rParl + rPerp * rPerp) / 2;
}

Rgb frConductor(float cosThetaI, const Rgb& eta, const Rgb& k) {
  return {frComplex(cosThetaI, {eta.r, k.r}), frComplex(cosThetaI, {eta.g, k.g}),
          frComplex(cosThetaI, {eta.b, k.b})};
}

bool refract(const Vec3f& wi, Vec3f n, float eta, float* etap, Vec3f* wt) {
  float cosThetaI = dot(n, wi);
  if (cosThetaI < 0) {
    eta = 1 / eta;
    cosThetaI = -cosThetaI;
    n = -n;
  }
  const float sin2ThetaI = std::max(0.f, 1 - cosThetaI * cosThetaI);
  const float sin2ThetaT = sin2ThetaI / (eta * eta);
  if (sin2ThetaT >= 1) return false;
  const float cosThetaT = safeSqrt(1 - sin2ThetaT);
  *wt = -wi / eta + n * (cosThetaI / eta - cosThetaT);
  if (etap) *etap = eta;
  return true;
}

// --- Trowbridge-Reitz ---

float TrowbridgeReitz::D(const Vec3f& wm) const {
  const float t2 = tan2Theta(wm);
  if (std::isinf(t2)) return 0;
  const float cos4Theta = sqr(cos2Theta(wm));
  if (cos4Theta < 1e-16f) return 0;
  const float e = t2 * (sqr(cosPhi(wm) / alphaX_) + sqr(sinPhi(wm) / alphaY_));
  return 1 / (kPi * alphaX_ * alphaY_ * cos4Theta * sqr(1 + e));
}

float TrowbridgeReitz::lambda(const Vec3f& w) const {
  const float t2 = tan2Theta(w);
  if (std::isinf(t2)) return 0;
  const float alpha2 = sqr(cosPhi(w) * alphaX_) + sqr(sinPhi(w) * alphaY_);
  return (std::sqrt(1 + alpha2 * t2) - 1) / 2;
}

float TrowbridgeReitz::D(const Vec3f& w, const Vec3f& wm) const {
  return G1(w) / absCosTheta(w) * D(wm) * absDot(w, wm);
}

Vec3f TrowbridgeReitz::sampleWm(const Vec3f& w, Vec2f u) const {
  Vec3f wh = normalize(Vec3f(alphaX_ * w.x, alphaY_ * w.y, w.z));
  if (wh.z < 0) wh = -wh;
  const Vec3f t1 = wh.z < 0.99999f ? normalize(cross(Vec3f(0, 0, 1), wh)) : Vec3f(1, 0, 0);
  const Vec3f t2 = cross(wh, t1);
  Vec2f p = sampleUniformDiskPolar(u);
  const float h = std::sqrt(1 - p.x * p.x);
  const float s = (1 + wh.z) / 2;
  p.y = (1 - s) * h + s * p.y;
  const float pz = safeSqrt(1 - p.x * p.x - p.y * p.y);
  const Vec3f nh = t1 * p.x + t2 * p.y + wh * pz;
  return normalize(Vec3f(alphaX_ * nh.x, alphaY_ * nh.y, std::max(1e-6f, nh.z)));
}

// --- diffuse ---

Rgb DiffuseBxdf::f(const Vec3f& wo, const Vec3f& wi) const {
  return sameHemisphere(wo, wi) ? R * kInvPi : Rgb();
}

std::optional<BsdfSample> DiffuseBxdf::sample(const Vec3f& wo, float, Vec2f u) const {
  Vec3f wi = sampleCosineHemisphere(u);
  if (wo.z < 0) wi.z = -wi.z;
  const float pdf = absCosTheta(wi) * kInvPi;
  if (pdf == 0) return std::nullopt;
  return BsdfSample{R * kInvPi, wi, pdf};
}

float DiffuseBxdf::pdf(const Vec3f& wo, const Vec3f& wi) const {
  return sameHemisphere(wo, wi) ? absCosTheta(wi) * kInvPi : 0;
}

// --- diffuse transmission ---

Rgb DiffuseTransmissionBxdf::f(const Vec3f& wo, const Vec3f& wi) const {
  return (sameHemisphere(wo, wi) ? R : T) * kInvPi;
}

std::optional<BsdfSample> DiffuseTransmissionBxdf::sample(const Vec3f& wo, float uc,
                                                          Vec2f u) const {
  const float pr = R.maxComponent(), pt = T.maxComponent();
  if (pr + pt == 0) return std::nullopt;
  Vec3f wi = sampleCosineHemisphere(u);
  const bool reflect = uc < pr / (pr + pt);
  // On wo's side for reflection, on the other for transmission.
  if ((wo.z > 0) != reflect) wi.z = -wi.z;
  const float pdf = absCosTheta(wi) * kInvPi * (reflect ? pr : pt) / (pr + pt);
  if (pdf == 0) return std::nullopt;
  return BsdfSample{(reflect ? R : T) * kInvPi, wi, pdf, false, !reflect};
}

float DiffuseTransmissionBxdf::pdf(const Vec3f& wo, const Vec3f& wi) const {
  const float pr = R.maxComponent(), pt = T.maxComponent();
  if (pr + pt == 0) return 0;
  return absCosTheta(wi) * kInvPi * (sameHemisphere(wo, wi) ? pr : pt) / (pr + pt);
}

// --- dielectric ---

Rgb DielectricBxdf::f(const Vec3f& wo, const Vec3f& wi) const {
  if (isSpecular()) return {};
  const float cosO = cosTheta(wo), cosI = cosTheta(wi);
  const bool reflection = cosI * cosO > 0;
  float etap = 1;
  if (!reflection) etap = cosO > 0 ? eta : 1 / eta;
  Vec3f wm = wi * etap + wo;
  if (cosI == 0 || cosO == 0 || lengthSquared(wm) == 0) return {};
  wm = faceForward(normalize(wm), Vec3f(0, 0, 1));
  if (dot(wm, wi) * cosI < 0 || dot(wm, wo) * cosO < 0) return {};
  const float F = frDielectric(dot(wo, wm), eta);
  if (reflection)
    return Rgb(distribution.D(wm) * distribution.G(wo, wi) * F / std::fabs(4 * cosI * cosO));
  const float denom = sqr(dot(wi, wm) + dot(wo, wm) / etap) * cosI * cosO;
  const float ft = distribution.D(wm) * (1 - F) * distribution.G(wo, wi) *
                   std::fabs(dot(wi, wm) * dot(wo, wm) / denom);
  return Rgb(ft / sqr(etap));
}

std::optional<BsdfSample> DielectricBxdf::sample(const Vec3f& wo, float uc, Vec2f u) const {
  if (isSpecular()) {
    const float R = frDielectric(cosTheta(wo), eta), T = 1 - R;
    if (uc < R / (R + T)) {
      const Vec3f wi(-wo.x, -wo.y, wo.z);
      return BsdfSample{Rgb(R / absCosTheta(wi)), wi, R / (R + T), true, false};
    }
    Vec3f wi;
    float etap;
    if (!refract(wo, Vec3f(0, 0, 1), eta, &etap, &wi)) return std::nullopt;
    const float ft = T / absCosTheta(wi) / sqr(etap);
    return BsdfSample{Rgb(ft), wi, T / (R + T), true, true, etap};
  }
  const Vec3f wm = distribution.sampleWm(wo, u);
  const float R = frDielectric(dot(wo, wm), eta), T = 1 - R;
  if (uc < R / (R + T)) {
    const Vec3f wi = reflect(wo, wm);
    if (!sameHemisphere(wo, wi)) return std::nullopt;
    const float pdf = distribution.pdf(wo, wm) / (4 * absDot(wo, wm)) * R / (R + T);
    const float f =
        distribution.D(wm) * distribution.G(wo, wi) * R / (4 * cosTheta(wi) * cosTheta(wo));
    return BsdfSample{Rgb(f), wi, pdf};
  }
  float etap;
  Vec3f wi;
  if (!refract(wo, wm, eta, &etap, &wi) || sameHemisphere(wo, wi) || wi.z == 0) return std::nullopt;
  const float denom = sqr(dot(wi, wm) + dot(wo, wm) / etap);
  const float dwmDwi = absDot(wi, wm) / denom;
  const float pdf = distribution.pdf(wo, wm) * dwmDwi * T / (R + T);
  const float ft = T * distribution.D(wm) * distribution.G(wo, wi) *
                   std::fabs(dot(wi, wm) * dot(wo, wm) / (cosTheta(wi) * cosTheta(wo) * denom)) /
                   sqr(etap);
  return BsdfSample{Rgb(ft), wi, pdf, false, true, etap};
}

float DielectricBxdf::pdf(const Vec3f& wo, const Vec3f& wi) const {
  if (isSpecular()) return 0;
  const float cosO = cosTheta(wo), cosI = cosTheta(wi);
  const bool reflection = cosI * cosO > 0;
  float etap = 1;
  if (!reflection) etap = cosO > 0 ? eta : 1 / eta;
  Vec3f wm = wi * etap + wo;
  if (cosI == 0 || cosO == 0 || lengthSquared(wm) == 0) return 0;
  wm = faceForward(normalize(wm), Vec3f(0, 0, 1));
  if (dot(wm, wi) * cosI < 0 || dot(wm, wo) * cosO < 0) return 0;
  const float R = frDielectric(dot(wo, wm), eta), T = 1 - R;
  if (reflection) return distribution.pdf(wo, wm) / (4 * absDot(wo, wm)) * R / (R + T);
  const float denom = sqr(dot(wi, wm) + dot(wo, wm) / etap);
  return distribution.pdf(wo, wm) * absDot(wi, wm) / denom * T / (R + T);
}

// --- thin dielectric ---

std::optional<BsdfSample> ThinDielectricBxdf::sample(const Vec3f& wo, float uc, Vec2f) const {
  float R = frDielectric(absCosTheta(wo), eta), T = 1 - R;
  // The geometric series of the internal reflections: R + T^2 R / (1 - R^2) in all.
  if (R < 1) {
    R += T * T * R / (1 - R * R);
    T = 1 - R;
  }
  if (uc < R / (R + T)) {
    const Vec3f wi(-wo.x, -wo.y, wo.z);
    return BsdfSample{Rgb(R / absCosTheta(wi)), wi, R / (R + T), true, false};
  }
  const Vec3f wi = -wo;
  return BsdfSample{Rgb(T / absCosTheta(wi)), wi, T / (R + T), true, true};
}

// --- conductor ---

Rgb ConductorBxdf::f(const Vec3f& wo, const Vec3f& wi) const {
  if (!sameHemisphere(wo, wi) || isSpecular()) return {};
  const float cosO = absCosTheta(wo), cosI = absCosTheta(wi);
  if (cosI == 0 || cosO == 0) return {};
  Vec3f wm = wi + wo;
  if (lengthSquared(wm) == 0) return {};
  wm = normalize(wm);
  const Rgb F = frConductor(absDot(wo, wm), eta, k);
  return F * (distribution.D(wm) * distribution.G(wo, wi) / (4 * cosI * cosO));
}

std::optional<BsdfSample> ConductorBxdf::sample(const Vec3f& wo, float, Vec2f u) const {
  if (isSpecular()) {
    const Vec3f wi(-wo.x, -wo.y, wo.z);
    return BsdfSample{frConductor(absCosTheta(wi), eta, k) / absCosTheta(wi), wi, 1, true};
  }
  if (wo.z == 0) return std::nullopt;
  const Vec3f wm = distribution.sampleWm(wo, u);
  const Vec3f wi = reflect(wo, wm);
  if (!sameHemisphere(wo, wi)) return std::nullopt;
  const float pdf = distribution.pdf(wo, wm) / (4 * absDot(wo, wm));
  const float cosO = absCosTheta(wo), cosI = absCosTheta(wi);
  if (cosI == 0 || cosO == 0) return std::nullopt;
  const Rgb F = frConductor(absDot(wo, wm), eta, k);
  return BsdfSample{F * (distribution.D(wm) * distribution.G(wo, wi) / (4 * cosI * cosO)), wi, pdf};
}

float ConductorBxdf::pdf(const Vec3f& wo, const Vec3f& wi) const {
  if (!sameHemisphere(wo, wi) || isSpecular()) return 0;
  Vec3f wm = wo + wi;
  if (lengthSquared(wm) == 0) return 0;
  wm = faceForward(normalize(wm), Vec3f(0, 0, 1));
  return distribution.pdf(wo, wm) / (4 * absDot(wo, wm));
}

// --- BSDF in the world frame ---

Rgb Bsdf::f(const Vec3f& woWorld, const Vec3f& wiWorld) const {
  const Vec3f wo = frame_.toLocal(woWorld), wi = frame_.toLocal(wiWorld);
  if (wo.z == 0) return {};
  return std::visit([&](const auto& b) { return b.f(wo, wi); }, bxdf_);
}

std::optional<BsdfSample> Bsdf::sample(const Vec3f& woWorld, float uc, Vec2f u) const {
  const Vec3f wo = frame_.toLocal(woWorld);
  if (wo.z == 0) return std::nullopt;
  auto s = std::visit([&](const auto& b) { return b.sample(wo, uc, u); }, bxdf_);
  if (!s || s->f.isBlack() || s->pdf == 0 || s->wi.z == 0) return std::nullopt;
  s->wi = frame_.fromLocal(s->wi);
  return s;
}

float Bsdf::pdf(const Vec3f& woWorld, const Vec3f& wiWorld) const {
  const Vec3f wo = frame_.toLocal(woWorld), wi = frame_.toLocal(wiWorld);
  if (wo.z == 0) return 0;
  return std::visit([&](const auto& b) { return b.pdf(wo, wi); }, bxdf_);
}

}  // namespace molten::render
