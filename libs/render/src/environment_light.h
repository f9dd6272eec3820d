#pragma once
// Environment maps for LightSource "infinite" "string filename" (pbrt-v4's layout).

#include <filesystem>
#include <memory>

#include "lights.h"

namespace molten::render {

// pbrt-v4's equal-area mapping between the unit square and the sphere (Clarberg's octahedral).
Vec3f equalAreaSquareToSphere(Vec2f p);
Vec2f equalAreaSphereToSquare(const Vec3f& d);

// Reads a square EXR (linear) or PNG (sRGB) equal-area octahedral map.
std::unique_ptr<Light> createEnvironmentLight(const std::filesystem::path& file, float scale,
                                              const Transform& worldFromLight,
                                              const FileLocation& where);

}  // namespace molten::render
