#include "path_integrator.h"

#include <limits>

namespace molten::render {
namespace {
constexpr float kShadowEpsilon = 1e-4f;  // pbrt-v4's ShadowEpsilon
constexpr int kMaxInterfaceCrossings = 256;

// Where the ray being traced runs relative to VolumeLight glass (DESIGN §8).
enum class Interior {
  No,     // outside glass, or not known to be inside
  First,  // refracted in from outside: its emission is already part of Le_s at the entry point
  Later,  // after an internal reflection (or started inside)
};

// The kind of the segment leaving a vertex on `shape` (normal n) toward wi, arriving from wo.
Interior nextInterior(const Shape& shape, const Vec3f& n, const Vec3f& wo, const Vec3f& wi) {
  if (!shape.volume || dot(n, wi) >= 0) return Interior::No;
  return dot(n, wo) > 0 ? Interior::First : Interior::Later;
}

Rgb albedoOf(const Bxdf& bxdf) {
  if (const auto* d = std::get_if<DiffuseBxdf>(&bxdf)) return d->R;
  if (const auto* c = std::get_if<ConductorBxdf>(&bxdf)) return frConductor(1, c->eta, c->k);
  return Rgb(1);
}
}  // namespace

Rgb PathIntegrator::sampleLd(const SurfaceInteraction& si, const Bsdf& bsdf, const Vec3f& wo,
                             PixelSampler& sampler, RayCounters& rays) const {
  const LightSampleContext ctx{si.p, si.n};
  const float uLight = sampler.get1D();
  const Vec2f uPoint = sampler.get2D();
  const auto sampled = scene_.lightSampler->sample(ctx, uLight);
  if (!sampled) return {};
  const auto ls = sampled->light->sampleLi(ctx, uPoint);
  if (!ls || ls->L.isBlack() || ls->pdf == 0) return {};
  const Rgb f = bsdf.f(wo, ls->wi) * absDot(ls->wi, si.ns);
  if (f.isBlack()) return {};
  const Vec3f origin = si.spawnOrigin(ls->wi);
  ++rays.shadow;
  if (scene_.accel->occluded(origin, ls->pLight - origin, 1 - kShadowEpsilon)) return {};
  const float pLight = sampled->p * ls->pdf;
  if (sampled->light->isDelta() || strategy_ == LightStrategy::LightSamplingOnly)
    return ls->L * f / pLight;
  const float pBsdf = bsdf.pdf(wo, ls->wi);
  return ls->L * f * (powerHeuristic(pLight, pBsdf) / pLight);
}

Rgb PathIntegrator::Li(Vec3f origin, Vec3f dir, PixelSampler& sampler, RayCounters& rays,
                       FirstHit* first) const {
  Rgb L, beta(1);
  bool specularBounce = false;
  int depth = 0, interfaceCrossings = 0;
  float pBsdf = 1, etaScale = 1, distance = 0;
  LightSampleContext previous;
  Interior interior = Interior::No;
  const VolumeEmitter* inside = nullptr;  // the glass the current segment runs in, if any
  // Rule 3 and 4 of DESIGN §8: which interior segments add their emission β·E.
  auto addsInteriorEmission = [&](const VolumeEmitter& volume) {
    if (scene_.integrator.volumeReference) return true;
    return interior != Interior::First && volume.internalEmission();
  };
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
      if (inside && addsInteriorEmission(*inside))
        L += beta * inside->E(origin, dir, inside->escapeLength(origin, dir), sampler.get1D());
      for (const Light* light : scene_.infiniteLights) {
        const Rgb Le = light->Le(dir);
        if (!Le.isBlack()) L += beta * Le * emissionWeight(*light, {}, {});
      }
      break;
    }
    const Shape& shape = scene_.shapes[hit.shape];
    const SurfaceInteraction si = shape.interaction(hit.prim, hit.u, hit.v, origin, dir, hit.t,
                                                    shape.material && shape.material->usesUv());
    const Vec3f wo = -dir;
    distance += hit.t;
    if (shape.volume && dot(si.n, dir) > 0) {  // the segment just traced ran inside the glass
      const float length = molten::length(si.p - origin);
      if (addsInteriorEmission(*shape.volume))
        L += beta * shape.volume->E(origin, dir, length, sampler.get1D());
      beta *= shape.volume->transmittance(length);
    }
    if (const Light* area = scene_.areaLight(hit.shape, hit.prim)) {
      const Rgb Le = area->L(si, wo);
      if (!Le.isBlack()) L += beta * Le * emissionWeight(*area, si.p, si.n);
    }
    if (!shape.material) {  // "interface": continue the ray unchanged, without a bounce
      if (++interfaceCrossings > kMaxInterfaceCrossings) break;
      specularBounce = true;
      interior = nextInterior(shape, si.n, wo, dir);
      inside = interior == Interior::No ? nullptr : shape.volume;
      origin = si.spawnOrigin(dir);
      ++(depth == 0 ? rays.camera : rays.bounce);
      continue;
    }
    if (depth++ == maxDepth_) break;
    const Bxdf bxdf = shape.material->bxdf(si.uv);
    const Bsdf bsdf(bxdf, si.ns);
    if (first && !first->valid) *first = {albedoOf(bxdf), si.ns, distance, true};

    if (!bsdf.isSpecular() && strategy_ != LightStrategy::BsdfSamplingOnly)
      L += beta * sampleLd(si, bsdf, wo, sampler, rays);

    const float uc = sampler.get1D();
    const auto bs = bsdf.sample(wo, uc, sampler.get2D());
    if (!bs) break;
    beta *= bs->f * (absDot(bs->wi, si.ns) / bs->pdf);
    pBsdf = bs->pdf;
    specularBounce = bs->specular;
    if (bs->transmission) etaScale *= sqr(bs->etap);
    previous = {si.p, si.n};
    interior = nextInterior(shape, si.n, wo, bs->wi);
    inside = interior == Interior::No ? nullptr : shape.volume;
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
