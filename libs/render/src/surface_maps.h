#pragma once
// pbrt-v4's bump mapping ("float displacement") and normal mapping ("string normalmap"): the
// shading normal that a material's map gives a surface point.

#include <array>

#include "materials.h"
#include "shapes.h"

namespace molten::render {

// The finite-difference steps in u and v of bump mapping, as pbrt-v4 takes them: half the sum
// of |du/dx| and |du/dy| (and of v), where dp/dx and dp/dy are how far the point moves on its
// tangent plane from one pixel to the next, solved for u and v by least squares over dp/du and
// dp/dv; pbrt-v4's fixed 0.0005 where that is zero (no footprint).
Vec2f bumpSteps(const SurfacePartials& d, const std::array<Vec3f, 2>& dpdxy);

// The shading normal of a bump map: the surface moved along its shading normal by the
// displacement texture, whose derivatives are forward differences with `steps` in uv; on the
// side of si.n.
Vec3f bumpedNormal(const FloatTexture& displacement, const SurfaceInteraction& si,
                   const SurfacePartials& d, Vec2f steps);

// The shading normal of a normal map: its RGB c at si.uv gives 2c - 1 in the frame whose x axis
// is the shading dp/du and whose z axis is the shading normal; on the side of si.n.
Vec3f normalMappedNormal(const RgbTexture& normalMap, const SurfaceInteraction& si,
                         const SurfacePartials& d);

// The shading normal of `material`'s normal map, or else its bump map, at si (with the partial
// derivatives there and the pixel footprint dp/dx, dp/dy that sets the bump steps).
Vec3f mappedShadingNormal(const Material& material, const SurfaceInteraction& si,
                          const SurfacePartials& d, const std::array<Vec3f, 2>& dpdxy);

}  // namespace molten::render
