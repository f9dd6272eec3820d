#include "bxdf.h"

#include <complex>
#include <limits>

#include "sampler.h"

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

// The probabilities of choosing reflection R and transmission T, the lobes left out set to 0.
std::pair<float, float> lobeProbabilities(Lobes lobes, float R, float T) {
  return {lobes == Lobes::Transmission ? 0.f : R, lobes == Lobes::Reflection ? 0.f : T};
}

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

float frConductor(float cosThetaI, float eta, float k) { return frComplex(cosThetaI, {eta, k}); }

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

Rgb DielectricBxdf::f(const Vec3f& wo, const Vec3f& wi, Transport mode) const {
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
  return Rgb(mode == Transport::Radiance ? ft / sqr(etap) : ft);
}

std::optional<BsdfSample> DielectricBxdf::sample(const Vec3f& wo, float uc, Vec2f u, Lobes lobes,
                                                 Transport mode) const {
  auto scaled = [mode](float ft, float etap) {
    return mode == Transport::Radiance ? ft / sqr(etap) : ft;
  };
  if (isSpecular()) {
    const float R = frDielectric(cosTheta(wo), eta), T = 1 - R;
    const auto [pr, pt] = lobeProbabilities(lobes, R, T);
    if (pr + pt == 0) return std::nullopt;
    if (uc < pr / (pr + pt)) {
      const Vec3f wi(-wo.x, -wo.y, wo.z);
      return BsdfSample{Rgb(R / absCosTheta(wi)), wi, pr / (pr + pt), true, false};
    }
    Vec3f wi;
    float etap;
    if (!refract(wo, Vec3f(0, 0, 1), eta, &etap, &wi)) return std::nullopt;
    return BsdfSample{Rgb(scaled(T / absCosTheta(wi), etap)), wi, pt / (pr + pt), true, true, etap};
  }
  const Vec3f wm = distribution.sampleWm(wo, u);
  const float R = frDielectric(dot(wo, wm), eta), T = 1 - R;
  const auto [pr, pt] = lobeProbabilities(lobes, R, T);
  if (pr + pt == 0) return std::nullopt;
  if (uc < pr / (pr + pt)) {
    const Vec3f wi = reflect(wo, wm);
    if (!sameHemisphere(wo, wi)) return std::nullopt;
    const float pdf = distribution.pdf(wo, wm) / (4 * absDot(wo, wm)) * pr / (pr + pt);
    const float f =
        distribution.D(wm) * distribution.G(wo, wi) * R / (4 * cosTheta(wi) * cosTheta(wo));
    return BsdfSample{Rgb(f), wi, pdf};
  }
  float etap;
  Vec3f wi;
  if (!refract(wo, wm, eta, &etap, &wi) || sameHemisphere(wo, wi) || wi.z == 0) return std::nullopt;
  const float denom = sqr(dot(wi, wm) + dot(wo, wm) / etap);
  const float dwmDwi = absDot(wi, wm) / denom;
  const float pdf = distribution.pdf(wo, wm) * dwmDwi * pt / (pr + pt);
  const float ft = T * distribution.D(wm) * distribution.G(wo, wi) *
                   std::fabs(dot(wi, wm) * dot(wo, wm) / (cosTheta(wi) * cosTheta(wo) * denom));
  return BsdfSample{Rgb(scaled(ft, etap)), wi, pdf, false, true, etap};
}

float DielectricBxdf::pdf(const Vec3f& wo, const Vec3f& wi, Lobes lobes) const {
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
  const auto [pr, pt] = lobeProbabilities(lobes, R, T);
  if (pr + pt == 0) return 0;
  if (reflection) return distribution.pdf(wo, wm) / (4 * absDot(wo, wm)) * pr / (pr + pt);
  const float denom = sqr(dot(wi, wm) + dot(wo, wm) / etap);
  return distribution.pdf(wo, wm) * absDot(wi, wm) / denom * pt / (pr + pt);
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

Rgb ConductorBxdf::fresnel(float cosTheta) const { return scale * frConductor(cosTheta, eta, k); }

Rgb ConductorBxdf::f(const Vec3f& wo, const Vec3f& wi) const {
  if (!sameHemisphere(wo, wi) || isSpecular()) return {};
  const float cosO = absCosTheta(wo), cosI = absCosTheta(wi);
  if (cosI == 0 || cosO == 0) return {};
  Vec3f wm = wi + wo;
  if (lengthSquared(wm) == 0) return {};
  wm = normalize(wm);
  const Rgb F = fresnel(absDot(wo, wm));
  return F * (distribution.D(wm) * distribution.G(wo, wi) / (4 * cosI * cosO));
}

std::optional<BsdfSample> ConductorBxdf::sample(const Vec3f& wo, float, Vec2f u) const {
  if (isSpecular()) {
    const Vec3f wi(-wo.x, -wo.y, wo.z);
    return BsdfSample{fresnel(absCosTheta(wi)) / absCosTheta(wi), wi, 1, true};
  }
  if (wo.z == 0) return std::nullopt;
  const Vec3f wm = distribution.sampleWm(wo, u);
  const Vec3f wi = reflect(wo, wm);
  if (!sameHemisphere(wo, wi)) return std::nullopt;
  const float pdf = distribution.pdf(wo, wm) / (4 * absDot(wo, wm));
  const float cosO = absCosTheta(wo), cosI = absCosTheta(wi);
  if (cosI == 0 || cosO == 0) return std::nullopt;
  const Rgb F = fresnel(absDot(wo, wm));
  return BsdfSample{F * (distribution.D(wm) * distribution.G(wo, wi) / (4 * cosI * cosO)), wi, pdf};
}

float ConductorBxdf::pdf(const Vec3f& wo, const Vec3f& wi) const {
  if (!sameHemisphere(wo, wi) || isSpecular()) return 0;
  Vec3f wm = wo + wi;
  if (lengthSquared(wm) == 0) return 0;
  wm = faceForward(normalize(wm), Vec3f(0, 0, 1));
  return distribution.pdf(wo, wm) / (4 * absDot(wo, wm));
}

// --- coated diffuse and coated conductor ---

namespace {

// Uniform floats in [0, 1) from a hashed seed: the random numbers of the layered walks.
class WalkRng {
 public:
  explicit WalkRng(std::uint64_t seed) : state_(seed) {}
  float operator()() {
    state_ += 0x9e3779b97f4a7c15ull;
    return std::min(float(mixBits(state_) >> 40) * 0x1p-24f, kOneMinusEpsilon);
  }

 private:
  std::uint64_t state_;
};

std::uint64_t hashDirections(const Vec3f& a, const Vec3f& b) {
  return hashValues(floatPairBits(a.x, a.y), floatPairBits(a.z, b.x), floatPairBits(b.y, b.z),
                    0x6c61796572ull);
}

bool usable(const std::optional<BsdfSample>& s) {
  return s && !s->f.isBlack() && s->pdf > 0 && s->wi.z != 0;
}

// Transmittance of the slab over a height dz along w (optical depth |dz / cos|).
float slabTransmittance(float dz, const Vec3f& w) {
  if (std::fabs(dz) <= std::numeric_limits<float>::min()) return 1;
  return std::exp(-std::fabs(dz / w.z));
}

float sampleExponential(float u, float a) { return -std::log(1 - u) / a; }

// Henyey-Greenstein with both directions pointing away from the scattering point (pbrt-v4's
// convention): g > 0 scatters forward, toward -wo.
float henyeyGreenstein(float cosTheta, float g) {
  const float denom = 1 + g * g + 2 * g * cosTheta;
  return (1 - g * g) / (4 * kPi * denom * safeSqrt(denom));
}

struct PhaseSample {
  Vec3f wi;
  float p;  // the phase function's value, which is also the density
};

PhaseSample sampleHenyeyGreenstein(const Vec3f& wo, float g, Vec2f u) {
  const float cosTheta =
      std::fabs(g) < 1e-3f ? 1 - 2 * u.x
                           : -1 / (2 * g) * (1 + g * g - sqr((1 - g * g) / (1 + g - 2 * g * u.x)));
  const float sinTheta = safeSqrt(1 - cosTheta * cosTheta);
  const Vec3f wi =
      Frame::fromZ(wo).fromLocal(sphericalDirection(sinTheta, cosTheta, 2 * kPi * u.y));
  return {wi, henyeyGreenstein(cosTheta, g)};
}

}  // namespace

// The walk starts below the coat (z = thickness) and ends when it leaves through the coat;
// light can only leave on wo's side, as the base transmits nothing. Each vertex adds the light
// that reaches wi through the coat: along wis (sampled into the slab from wi, the adjoint) and
// along the direction the walk samples next, combined by the power heuristic where both can
// find it (a specular coat or base leaves only one of them).
template <class Base>
Rgb CoatedBxdf<Base>::f(Vec3f wo, Vec3f wi) const {
  if (wo.z < 0) {  // two-sided: seen from below, the layers are mirrored
    wo = -wo;
    wi = -wi;
  }
  if (!sameHemisphere(wo, wi)) return {};
  Rgb f = top.f(wo, wi) * float(nSamples);
  WalkRng r(hashDirections(wo, wi));
  const bool glossyCoat = !top.isSpecular(), glossyBase = !bottom.isSpecular();
  // Light from inside the slab along -w out through the coat toward wi, weighted against the
  // walk's own density `walkPdf` of that direction (none: only the walk finds it). As in
  // pbrt-v4, the other strategy's density is taken as the coat's forward one, pdf(-w -> wi),
  // not the density of wis reaching -w: the weights then do not sum to one and f() comes out
  // above what sample()'s walks average (by 8% of the albedo at roughness 0.15), but this is
  // what pbrt-v4 renders. On killeroo-simple the roughness-0.15 killeroo matches pbrt-v4's
  // image within 0.1% this way, and is 3% darker with the reverse density.
  auto exitThroughCoat = [&](const Vec3f& w, std::optional<float> walkPdf) {
    const Rgb fExit = top.f(-w, wi);
    if (fExit.isBlack() || !walkPdf) return fExit;
    return fExit * powerHeuristic(*walkPdf, top.pdf(-w, wi, Lobes::Transmission));
  };
  for (int s = 0; s < nSamples; ++s) {
    const auto wos = top.sample(wo, r(), {r(), r()}, Lobes::Transmission);
    if (!usable(wos)) continue;
    const auto wis = top.sample(wi, r(), {r(), r()}, Lobes::Transmission, Transport::Importance);
    if (!usable(wis)) continue;
    Rgb beta = wos->f * (absCosTheta(wos->wi) / wos->pdf);
    float z = thickness;
    Vec3f w = wos->wi;
    for (int depth = 0; depth < maxDepth; ++depth) {
      if (depth > 3 && beta.maxComponent() < 0.25f) {
        const float q = std::max(0.f, 1 - beta.maxComponent());
        if (r() < q) break;
        beta = beta / (1 - q);
      }
      if (albedo.isBlack()) {
        z = z == thickness ? 0 : thickness;
        beta *= slabTransmittance(thickness, w);
      } else {
        const float zp = z + std::copysign(sampleExponential(r(), 1 / absCosTheta(w)), w.z);
        if (zp == z) continue;
        if (0 < zp && zp < thickness) {
          // Scattered in the slab: toward wi along wis, then on in a sampled direction.
          const float pToExit = henyeyGreenstein(dot(-w, -wis->wi), g);
          const float wt = glossyCoat ? powerHeuristic(wis->pdf, pToExit) : 1;
          f += beta * albedo * wis->f *
               (pToExit * wt * slabTransmittance(zp - thickness, wis->wi) / wis->pdf);
          const PhaseSample ps = sampleHenyeyGreenstein(-w, g, {r(), r()});
          if (ps.p == 0 || ps.wi.z == 0) continue;
          beta *= albedo;  // the phase function over its own density
          w = ps.wi;
          z = zp;
          if (w.z > 0 && glossyCoat)
            f += beta * exitThroughCoat(w, ps.p) * slabTransmittance(zp - thickness, w);
          continue;
        }
        z = std::clamp(zp, 0.f, thickness);
      }
      if (z == thickness) {  // back down off the coat's underside
        const auto bs = top.sample(-w, r(), {r(), r()}, Lobes::Reflection);
        if (!usable(bs)) break;
        beta *= bs->f * (absCosTheta(bs->wi) / bs->pdf);
        w = bs->wi;
        continue;
      }
      // On the base.
      if (glossyBase) {
        const float baseToExit = bottom.pdf(-w, -wis->wi);
        const float wt = glossyCoat ? powerHeuristic(wis->pdf, baseToExit) : 1;
        f += beta * bottom.f(-w, -wis->wi) * wis->f *
             (absCosTheta(wis->wi) * wt * slabTransmittance(thickness, wis->wi) / wis->pdf);
      }
      const auto bs = bottom.sample(-w, r(), {r(), r()});
      if (!usable(bs)) break;
      beta *= bs->f * (absCosTheta(bs->wi) / bs->pdf);
      w = bs->wi;
      if (glossyCoat)
        f += beta * exitThroughCoat(w, glossyBase ? std::optional(bs->pdf) : std::nullopt) *
             slabTransmittance(thickness, w);
    }
  }
  return f / float(nSamples);
}

// A walk from wo until it leaves through the coat; f and pdf are the products along it, so
// f / pdf is the walk's weight while pdf is only proportional to the density of wi (MIS asks
// pdf(), as pbrt-v4 does, also for the coat's own reflection). The sample is specular when
// every event on the walk was.
template <class Base>
std::optional<BsdfSample> CoatedBxdf<Base>::sample(Vec3f wo, float uc, Vec2f u) const {
  const bool flip = wo.z < 0;
  if (flip) wo = -wo;
  auto bs = top.sample(wo, uc, u);
  if (!usable(bs)) return std::nullopt;
  if (!bs->transmission) {
    if (flip) bs->wi = -bs->wi;
    bs->pdfIsProportional = true;
    return bs;
  }
  WalkRng r(hashValues(floatPairBits(wo.x, wo.y), floatPairBits(wo.z, uc), floatPairBits(u.x, u.y),
                       0x73616d706c65ull));
  Rgb f = bs->f * absCosTheta(bs->wi);
  float pdf = bs->pdf, z = thickness;
  Vec3f w = bs->wi;
  bool specularPath = bs->specular;
  for (int depth = 0; depth < maxDepth; ++depth) {
    const float rrBeta = f.maxComponent() / pdf;
    if (depth > 3 && rrBeta < 0.25f) {
      const float q = std::max(0.f, 1 - rrBeta);
      if (r() < q) return std::nullopt;
      pdf *= 1 - q;
    }
    if (w.z == 0) return std::nullopt;
    // The product of densities underflows on long walks through a scattering slab; only
    // f / pdf matters (the pdf is proportional), so it is kept in range.
    if (pdf < 1e-20f) {
      f = f / pdf;
      pdf = 1;
    }
    if (albedo.isBlack()) {
      z = z == thickness ? 0 : thickness;
      f *= slabTransmittance(thickness, w);
    } else {
      const float zp = z + std::copysign(sampleExponential(r(), 1 / absCosTheta(w)), w.z);
      if (zp == z) return std::nullopt;
      if (0 < zp && zp < thickness) {
        const PhaseSample ps = sampleHenyeyGreenstein(-w, g, {r(), r()});
        if (ps.p == 0 || ps.wi.z == 0) return std::nullopt;
        f *= albedo * ps.p;
        pdf *= ps.p;
        specularPath = false;
        w = ps.wi;
        z = zp;
        continue;
      }
      z = std::clamp(zp, 0.f, thickness);
    }
    const float uc2 = r();
    const Vec2f u2{r(), r()};
    const auto is = z == 0 ? bottom.sample(-w, uc2, u2) : top.sample(-w, uc2, u2);
    if (!usable(is)) return std::nullopt;
    f *= is->f;
    pdf *= is->pdf;
    specularPath = specularPath && is->specular;
    w = is->wi;
    if (is->transmission) {  // out through the coat
      BsdfSample out{f, flip ? -w : w, pdf, specularPath};
      out.transmission = !sameHemisphere(wo, w);
      out.pdfIsProportional = true;
      return out;
    }
    f *= absCosTheta(is->wi);
  }
  return std::nullopt;
}

// pbrt-v4's estimate: the coat's reflection plus the walks' transmit-reflect-transmit density
// (MIS over its two ways to sample it where neither interface is specular), mixed with 10% of
// the uniform sphere's density.
template <class Base>
float CoatedBxdf<Base>::pdf(Vec3f wo, Vec3f wi) const {
  if (wo.z < 0) {
    wo = -wo;
    wi = -wi;
  }
  float pdfSum = 0;
  if (sameHemisphere(wo, wi)) {
    pdfSum = float(nSamples) * top.pdf(wo, wi, Lobes::Reflection);
    WalkRng r(hashDirections(wi, wo));
    for (int s = 0; s < nSamples; ++s) {
      const auto wos = top.sample(wo, r(), {r(), r()}, Lobes::Transmission);
      const auto wis = top.sample(wi, r(), {r(), r()}, Lobes::Transmission, Transport::Importance);
      if (!usable(wos) || !usable(wis)) continue;
      if (top.isSpecular()) {
        pdfSum += bottom.pdf(-wos->wi, -wis->wi);
        continue;
      }
      const auto rs = bottom.sample(-wos->wi, r(), {r(), r()});
      if (!usable(rs)) continue;
      const float tPdf = top.pdf(-rs->wi, wi);
      if (bottom.isSpecular()) {
        pdfSum += tPdf;
        continue;
      }
      const float rPdf = bottom.pdf(-wos->wi, -wis->wi);
      pdfSum += powerHeuristic(wis->pdf, rPdf) * rPdf;
      pdfSum += powerHeuristic(rs->pdf, tPdf) * tPdf;
    }
  }
  return 0.1f / (4 * kPi) + 0.9f * pdfSum / float(nSamples);
}

template struct CoatedBxdf<DiffuseBxdf>;
template struct CoatedBxdf<ConductorBxdf>;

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
