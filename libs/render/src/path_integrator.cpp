#include "path_integrator.h"

#include <limits>

#include "surface_maps.h"

namespace molten::render {
namespace {
constexpr float kShadowEpsilon = 1e-4f;  // pbrt-v4's ShadowEpsilon
constexpr int kMaxInterfaceCrossings = 256;

Rgb albedoOf(const Bxdf& bxdf) {
  if (const auto* d = std::get_if<DiffuseBxdf>(&bxdf)) return d->R;
  if (const auto* c = std::get_if<ConductorBxdf>(&bxdf)) return c->fresnel(1);
  if (const auto* t = std::get_if<DiffuseTransmissionBxdf>(&bxdf)) return t->R + t->T;
  if (const auto* l = std::get_if<CoatedDiffuseBxdf>(&bxdf)) return l->bottom.R;
  if (const auto* l = std::get_if<CoatedConductorBxdf>(&bxdf)) return l->bottom.fresnel(1);
  return Rgb(1);  // dielectrics: the charts' glass regions are albedo 1
}

bool absorbingInterfaces(const SceneData& scene) {
  for (const Shape& shape : scene.shapes)
    if (!shape.material && shape.volume && shape.volume->absorbs()) return true;
  return false;
}
}  // namespace

PathIntegrator::PathIntegrator(const SceneData& scene, int maxDepth, LightStrategy strategy,
                               const PixelFootprint& footprint)
    : scene_(scene),
      maxDepth_(maxDepth),
      strategy_(strategy),
      footprint_(footprint),
      absorbingInterfaces_(absorbingInterfaces(scene)) {}

Rgb PathIntegrator::shadowTransmittance(const Vec3f& origin, const Vec3f& target,
                                        RayCounters& rays) const {
  ++rays.shadow;
  if (!absorbingInterfaces_)
    return scene_.accel->occluded(origin, target - origin, 1 - kShadowEpsilon) ? Rgb() : Rgb(1);
  // Follow the segment through the "interface" surfaces on it, attenuating by σa inside each.
  Rgb T(1);
  Vec3f o = origin, entry = origin;  // where the segment entered the volume it is in (or began)
  const VolumeEmitter* entered = nullptr;  // the volume the last crossing entered, if any
  const Vec3f dir = normalize(target - origin);
  for (int crossings = 0; crossings <= kMaxInterfaceCrossings; ++crossings) {
    const float remaining = length(target - o) * (1 - kShadowEpsilon);
    RayHit hit;
    if (!scene_.accel->intersect(o, dir, remaining, &hit)) break;
    const Shape& shape = scene_.accel->shape(hit);
    if (shape.material) return {};
    const SurfaceInteraction si = scene_.accel->interaction(hit, o, dir, false);
    const bool leaving = dot(si.n, dir) > 0;
    if (shape.volume && leaving) T *= shape.volume->transmittance(length(si.p - entry));
    entered = shape.volume && !leaving ? shape.volume : nullptr;
    entry = si.p;
    o = si.spawnOrigin(dir);
    ++rays.shadow;
  }
  // A target inside the volume the segment last entered: its last piece ran inside.
  if (entered) T *= entered->transmittance(length(target - entry));
  return T;
}

Rgb PathIntegrator::sampleLd(const SurfaceInteraction& si, const Bsdf& bsdf, const Vec3f& wo,
                             PixelSampler& sampler, RayCounters& rays) const {
  const LightSampleContext ctx{si.p, si.n};
  const float uLight = sampler.get1D();
  const Vec2f uPoint = sampler.get2D();
  const float uLe = sampler.get1D();
  const auto sampled = scene_.lightSampler->sample(ctx, uLight);
  if (!sampled) return {};
  const auto ls = sampled->light->sampleLi(ctx, uPoint);
  if (!ls || ls->pdf == 0) return {};
  const Rgb f = bsdf.f(wo, ls->wi) * absDot(ls->wi, si.ns);
  if (f.isBlack()) return {};
  // The light's radiance last: a VolumeLight's costs an interior ray and a line integral.
  const Vec3f origin = si.spawnOrigin(ls->wi);
  const Rgb T = shadowTransmittance(origin, ls->pLight, rays);
  if (T.isBlack()) return {};
  const Rgb L = sampled->light->Li(*ls, uLe) * T;
  if (L.isBlack()) return {};
  const float pLight = sampled->p * ls->pdf;
  if (sampled->light->isDelta() || strategy_ == LightStrategy::LightSamplingOnly)
    return L * f / pLight;
  const float pBsdf = bsdf.pdf(wo, ls->wi);
  return L * f * (powerHeuristic(pLight, pBsdf) / pLight);
}

// Long on purpose, like pbrt-v4's PathIntegrator::Li: one bounce loop whose state (beta, the MIS
// terms, the glass the path is inside and whether Le_s covers it) every step reads and updates.
Rgb PathIntegrator::Li(Vec3f origin, Vec3f dir, PixelSampler& sampler, RayCounters& rays,
                       FirstHit* first) const {
  Rgb L, beta(1);
  bool specularBounce = false;
  int depth = 0, interfaceCrossings = 0;
  float pBsdf = 1, etaScale = 1, distance = 0;
  LightSampleContext previous;
  const VolumeEmitter* inside = nullptr;  // the glass the current segment runs in, if any
  // Whether the current interior segment's emission is already in the Le_s of the point where
  // the path entered the glass (DESIGN §8 rule 3): true from a refraction in from outside
  // through every internal specular reflection on the same glass, as Le_s's chain goes. A path
  // that starts inside, or leaves a surface inside the glass, is not covered.
  bool covered = false;
  auto addsInteriorEmission = [&] { return scene_.integrator.volumeReference || !covered; };
  // Whether emission found by following the path is added with weight 1 (camera rays, after
  // specular bounces, or when light sampling is off), with an MIS weight, or not at all.
  auto emissionWeight = [&](const Light& light, const Vec3f& pLight, const Vec3f& nLight) -> float {
    if (depth == 0 || specularBounce || strategy_ == LightStrategy::BsdfSamplingOnly) return 1;
    if (strategy_ == LightStrategy::LightSamplingOnly) return 0;
    const float pLightSample =
        scene_.lightSampler->pmf(previous, light) * light.pdfLi(previous, dir, pLight, nLight);
    return powerHeuristic(pBsdf, pLightSample);
  };

  while (true) {
    RayHit hit;
    const bool found =
        scene_.accel->intersect(origin, dir, std::numeric_limits<float>::infinity(), &hit);
    if (!found) {
      // An interior ray that leaves an open mesh: its segment ends at the field's bounds, as in
      // the VolumeLight's Le_s, so that both modes integrate the same segments.
      if (inside && addsInteriorEmission())
        L += beta * inside->E(origin, dir, inside->escapeLength(origin, dir), sampler.get1D());
      for (const Light* light : scene_.infiniteLights) {
        const Rgb Le = light->Le(dir);
        if (!Le.isBlack()) L += beta * Le * emissionWeight(*light, {}, {});
      }
      break;
    }
    const Shape& shape = scene_.accel->shape(hit);
    SurfaceInteraction si = scene_.accel->interaction(
        hit, origin, dir, shape.material && shape.material->usesUv());
    const Vec3f wo = -dir;
    if (shape.volume) si.ns = glassShadingNormal(si, wo);
    distance += hit.t;
    if (shape.volume && dot(si.n, dir) > 0) {  // the segment just traced ran inside the glass
      const float length = molten::length(si.p - origin);
      if (addsInteriorEmission())
        L += beta * shape.volume->E(origin, dir, length, sampler.get1D());
      beta *= shape.volume->transmittance(length);
    }
    if (const Light* area = scene_.areaLight(hit)) {
      const Rgb Le = area->L(si, wo, sampler.get1D());
      if (!Le.isBlack()) L += beta * Le * emissionWeight(*area, si.p, si.n);
    }
    if (!shape.material) {
      // "interface": no surface. The ray goes on unchanged and so does the path's state (its
      // specular flag and the previous vertex of the MIS weights): NEE's shadow rays pass
      // through interfaces too (DESIGN §8 rule 3).
      if (++interfaceCrossings > kMaxInterfaceCrossings) break;
      const bool entering = shape.volume && dot(si.n, dir) < 0;
      inside = entering ? shape.volume : nullptr;
      covered = entering;  // the interface's Le_s (η = 1) holds the segment it enters
      origin = si.spawnOrigin(dir);
      ++(depth == 0 ? rays.camera : rays.bounce);
      continue;
    }
    if (depth++ == maxDepth_) break;
    const MaterialContext context{si.uv, si.p, wo, si.n};
    const Material& material = shape.material->resolve(context);
    if (material.mapsNormals())
      si.ns = mappedShadingNormal(material, si, scene_.accel->partials(hit, si),
                                  footprint_.dpdxy(si.p, si.n));
    const Bxdf bxdf = material.bxdf(context);
    const Bsdf bsdf(bxdf, si.ns);
    if (first && !first->valid) *first = {albedoOf(bxdf), si.ns, distance, true};

    if (!bsdf.isSpecular() && strategy_ != LightStrategy::BsdfSamplingOnly)
      L += beta * sampleLd(si, bsdf, wo, sampler, rays);

    const float uc = sampler.get1D();
    const auto bs = bsdf.sample(wo, uc, sampler.get2D());
    if (!bs) break;
    beta *= bs->f * (absDot(bs->wi, si.ns) / bs->pdf);
    pBsdf = bs->pdfIsProportional ? bsdf.pdf(wo, bs->wi) : bs->pdf;
    specularBounce = bs->specular;
    if (bs->transmission) etaScale *= sqr(bs->etap);
    previous = {si.p, si.n};
    // Le_s's chain is a refraction in from outside, then mirror reflections inside; any other
    // way into (or on inside) the glass, such as a shading normal's refraction that stays
    // inside, is not in it.
    const bool intoGlass = shape.volume && dot(si.n, bs->wi) < 0;
    covered = intoGlass && bs->specular &&
              (dot(si.n, wo) > 0 ? bs->transmission : covered && !bs->transmission);
    inside = intoGlass ? shape.volume : nullptr;
    origin = si.spawnOrigin(bs->wi);
    dir = bs->wi;
    ++rays.bounce;

    // Russian roulette on the throughput without the radiance-scaling of refraction.
    const Rgb rrBeta = beta * etaScale;
    if (rrBeta.maxComponent() < 1 && depth > 1) {
      const float q = std::max(0.f, 1 - rrBeta.maxComponent());
      if (sampler.get1D() < q) break;
      beta = beta / (1 - q);
    }
  }
  return L;
}

}  // namespace molten::render
