#pragma once
// Affine 4x4 matrices (row-major, column vectors: p' = m·p), shared by the scene parser and the
// camera reader of molten-voxelize.

#include <array>
#include <cmath>
#include <numbers>

#include "molten/core/vec.h"

namespace molten {

using Matrix4 = std::array<std::array<double, 4>, 4>;

inline Matrix4 identityMatrix() {
  Matrix4 m{};
  for (int i = 0; i < 4; ++i) m[i][i] = 1;
  return m;
}

// Rotation by `degrees` about the unit vector `a` (right-handed, as pbrt-v4's Rotate).
inline Matrix4 rotationMatrix(double degrees, const Vec3d& a) {
  const double theta = degrees * std::numbers::pi / 180;
  const double s = std::sin(theta), c = std::cos(theta);
  Matrix4 m = identityMatrix();
  m[0][0] = a.x * a.x + (1 - a.x * a.x) * c;
  m[0][1] = a.x * a.y * (1 - c) - a.z * s;
  m[0][2] = a.x * a.z * (1 - c) + a.y * s;
  m[1][0] = a.x * a.y * (1 - c) + a.z * s;
  m[1][1] = a.y * a.y + (1 - a.y * a.y) * c;
  m[1][2] = a.y * a.z * (1 - c) - a.x * s;
  m[2][0] = a.x * a.z * (1 - c) - a.y * s;
  m[2][1] = a.y * a.z * (1 - c) + a.x * s;
  m[2][2] = a.z * a.z + (1 - a.z * a.z) * c;
  return m;
}

}  // namespace molten
