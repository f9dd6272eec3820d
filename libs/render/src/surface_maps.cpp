#include "surface_maps.h"

namespace molten::render {
namespace {

// A mapped normal turned to the geometric normal's side; the unmapped one where the map gives
// none (a degenerate frame).
Vec3f orientedShadingNormal(const Vec3f& mapped, const SurfaceInteraction& si) {
  const float len2 = lengthSquared(mapped);
  if (!(len2 > 0) || !std::isfinite(len2)) return si.ns;
  return faceForward(mapped / std::sqrt(len2), si.n);
}

}  // namespace

Vec2f bumpSteps(const SurfacePartials& d, const std::array<Vec3f, 2>& dpdxy) {
  // Least squares for (du/dx, dv/dx) from dp/dx = dp/du du/dx + dp/dv dv/dx (and y): the
  // normal equations with the Gram matrix of dp/du, dp/dv.
  const float a00 = dot(d.dpdu, d.dpdu), a01 = dot(d.dpdu, d.dpdv), a11 = dot(d.dpdv, d.dpdv);
  float invDet = 1 / (a00 * a11 - a01 * a01);
  if (!std::isfinite(invDet)) invDet = 0;
  Vec2f sum;  // |du/dx| + |du/dy|, |dv/dx| + |dv/dy|
  for (const Vec3f& dp : dpdxy) {
    const float bu = dot(d.dpdu, dp), bv = dot(d.dpdv, dp);
    auto bounded = [](float v) { return std::isfinite(v) ? std::clamp(v, -1e8f, 1e8f) : 0.f; };
    sum.x += std::fabs(bounded((a11 * bu - a01 * bv) * invDet));
    sum.y += std::fabs(bounded((a00 * bv - a01 * bu) * invDet));
  }
  constexpr float kFixedStep = 0.0005f;
  return {sum.x > 0 ? sum.x / 2 : kFixedStep, sum.y > 0 ? sum.y / 2 : kFixedStep};
}

Vec3f bumpedNormal(const FloatTexture& displacement, const SurfaceInteraction& si,
                   const SurfacePartials& d, Vec2f steps) {
  // As pbrt-v4, the shifted lookups move the point along dp/du (dp/dv) with the uv.
  const float h = displacement.evaluate({si.uv, si.p, {}, si.n});
  const float hu = displacement.evaluate(
      {{si.uv.x + steps.x, si.uv.y}, si.p + d.dpdus * steps.x, {}, si.n});
  const float hv = displacement.evaluate(
      {{si.uv.x, si.uv.y + steps.y}, si.p + d.dpdvs * steps.y, {}, si.n});
  // p' = p + h ns: dp'/du = dp/du + dh/du ns + h dns/du (and v).
  const Vec3f dpdu = d.dpdus + si.ns * ((hu - h) / steps.x) + d.dndus * h;
  const Vec3f dpdv = d.dpdvs + si.ns * ((hv - h) / steps.y) + d.dndvs * h;
  return orientedShadingNormal(cross(dpdu, dpdv), si);
}

Vec3f normalMappedNormal(const RgbTexture& normalMap, const SurfaceInteraction& si,
                         const SurfacePartials& d) {
  const Rgb c = normalMap.evaluate({si.uv, si.p, {}, si.n});
  const Vec3f local = normalize(Vec3f(2 * c.r - 1, 2 * c.g - 1, 2 * c.b - 1));
  const Vec3f x = normalize(d.dpdus), z = si.ns, y = cross(z, x);
  return orientedShadingNormal(x * local.x + y * local.y + z * local.z, si);
}

Vec3f mappedShadingNormal(const Material& material, const SurfaceInteraction& si,
                          const SurfacePartials& d, const std::array<Vec3f, 2>& dpdxy) {
  if (material.normalMap) return normalMappedNormal(*material.normalMap, si, d);
  return bumpedNormal(*material.displacement, si, d, bumpSteps(d, dpdxy));
}

}  // namespace molten::render
