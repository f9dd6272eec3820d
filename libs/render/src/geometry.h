#pragma once
// Geometry for the renderer: 2-vectors, affine transforms, orthonormal frames, bounds and the
// floating-point error bounds used for robust ray offsets (pbrt-v4, "Managing rounding error").

#include <algorithm>
#include <array>
#include <bit>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

#include "molten/core/matrix4.h"
#include "molten/core/vec.h"

namespace molten::render {

inline constexpr float kPi = 3.14159265358979323846f;
inline constexpr float kInvPi = 0.31830988618379067154f;
inline constexpr float kOneMinusEpsilon = 0x1.fffffep-1f;

struct Vec2f {
  float x = 0, y = 0;
  constexpr float operator[](int i) const { return i == 0 ? x : y; }
};

inline float sqr(float v) { return v * v; }
inline float safeSqrt(float v) { return std::sqrt(std::max(0.f, v)); }
inline float lengthSquared(const Vec3f& v) { return dot(v, v); }
inline Vec3f abs(const Vec3f& v) { return {std::fabs(v.x), std::fabs(v.y), std::fabs(v.z)}; }
inline float absDot(const Vec3f& a, const Vec3f& b) { return std::fabs(dot(a, b)); }
inline Vec3f faceForward(const Vec3f& n, const Vec3f& v) { return dot(n, v) < 0 ? -n : n; }
inline float maxComponent(const Vec3f& v) { return std::max(v.x, std::max(v.y, v.z)); }
// The mirror reflection of wo about n.
inline Vec3f reflect(const Vec3f& wo, const Vec3f& n) { return -wo + n * (2 * dot(wo, n)); }

// Machine-epsilon bound of n floating-point operations (pbrt's gamma(n)).
constexpr float gamma(int n) {
  constexpr float e = std::numeric_limits<float>::epsilon() * 0.5f;
  return (n * e) / (1 - n * e);
}

// std::nextafter toward +inf and -inf, on the bits: every ray spawn takes up to three, and the
// library call cost more than the rest of the offset.
inline float nextFloatUp(float v) {
  if (std::isnan(v) || v == std::numeric_limits<float>::infinity()) return v;
  if (v == 0) return std::numeric_limits<float>::denorm_min();  // from -0 too
  const std::uint32_t bits = std::bit_cast<std::uint32_t>(v);
  return std::bit_cast<float>(v > 0 ? bits + 1 : bits - 1);
}
inline float nextFloatDown(float v) { return -nextFloatUp(-v); }

// Moves a surface point off its surface along the geometric normal, past the point's rounding
// error, to the side that `w` points to, so a ray spawned there cannot re-hit the same surface.
inline Vec3f offsetRayOrigin(const Vec3f& p, const Vec3f& pError, const Vec3f& n, const Vec3f& w) {
  const float d = dot(abs(n), pError);
  const Vec3f side = dot(w, n) < 0 ? -n : n;
  Vec3f po = p + side * d;
  // One more ulp along the normal, so that a point exactly on an axis-aligned plane moves off it.
  for (int i = 0; i < 3; ++i) {
    if (side[i] > 0)
      po[i] = nextFloatUp(po[i]);
    else if (side[i] < 0)
      po[i] = nextFloatDown(po[i]);
  }
  return po;
}

struct Bounds3f {
  Vec3f lo{std::numeric_limits<float>::infinity(), std::numeric_limits<float>::infinity(),
           std::numeric_limits<float>::infinity()};
  Vec3f hi{-std::numeric_limits<float>::infinity(), -std::numeric_limits<float>::infinity(),
           -std::numeric_limits<float>::infinity()};
  void extend(const Vec3f& p) {
    lo = molten::min(lo, p);
    hi = molten::max(hi, p);
  }
  void extend(const Bounds3f& b) {
    lo = molten::min(lo, b.lo);
    hi = molten::max(hi, b.hi);
  }
  bool empty() const { return lo.x > hi.x; }
};

// Orthonormal frame around a unit z axis (Duff et al. 2017).
struct Frame {
  Vec3f x, y, z;
  static Frame fromZ(const Vec3f& n) {
    const float sign = std::copysign(1.f, n.z);
    const float a = -1 / (sign + n.z);
    const float b = n.x * n.y * a;
    return {{1 + sign * n.x * n.x * a, sign * b, -sign * n.x}, {b, sign + n.y * n.y * a, -n.y}, n};
  }
  Vec3f toLocal(const Vec3f& v) const { return {dot(v, x), dot(v, y), dot(v, z)}; }
  Vec3f fromLocal(const Vec3f& v) const { return x * v.x + y * v.y + z * v.z; }
};

// An affine transform as a 4x4 matrix with its inverse (column vectors: p' = m * p).
class Transform {
 public:
  using Matrix = Matrix4;
  Transform() : m_(identity()), inv_(identity()) {}
  Transform(const Matrix& m, const Matrix& inv) : m_(m), inv_(inv) {}
  // Returns false when m is singular.
  static bool fromMatrix(const Matrix& m, Transform* out);

  static Transform translate(const Vec3d& d);
  static Transform scale(const Vec3d& s);
  static Transform rotate(double degrees, Vec3d axis);
  // pbrt-v4's LookAt: camera-from-world for a left-handed camera looking along +z.
  static bool lookAt(const Vec3d& pos, const Vec3d& look, const Vec3d& up, Transform* out);

  Transform operator*(const Transform& t) const;
  Transform inverse() const { return {inv_, m_}; }
  const Matrix& matrix() const { return m_; }
  bool isIdentity() const { return m_ == identity(); }

  Vec3f point(const Vec3f& p) const;
  // A bound on the error of point(p) when p itself is off by up to pError per axis: the
  // propagated error plus the rounding of a float evaluation (pbrt-v4's bound), which also
  // covers Embree's own float copy of the matrix.
  Vec3f pointError(const Vec3f& p, const Vec3f& pError) const;
  Vec3f vector(const Vec3f& v) const;
  Vec3f normal(const Vec3f& n) const;  // by the inverse transpose
  // The box around the eight transformed corners of b.
  Bounds3f bounds(const Bounds3f& b) const;
  bool isAffine() const;  // the last row is (0 0 0 1)
  bool swapsHandedness() const;
  // If the linear part is a rotation times a uniform scale, returns that scale, else 0.
  double uniformScale() const;

 private:
  static Matrix identity();
  Matrix m_, inv_;
};

inline Vec3f sphericalDirection(float sinTheta, float cosTheta, float phi) {
  return {std::clamp(sinTheta, -1.f, 1.f) * std::cos(phi),
          std::clamp(sinTheta, -1.f, 1.f) * std::sin(phi), std::clamp(cosTheta, -1.f, 1.f)};
}

// Sampling routines (pbrt-v4 names and conventions).
inline Vec2f sampleUniformDiskConcentric(Vec2f u) {
  const float ox = 2 * u.x - 1, oy = 2 * u.y - 1;
  if (ox == 0 && oy == 0) return {0, 0};
  float r, theta;
  if (std::fabs(ox) > std::fabs(oy)) {
    r = ox;
    theta = kPi / 4 * (oy / ox);
  } else {
    r = oy;
    theta = kPi / 2 - kPi / 4 * (ox / oy);
  }
  return {r * std::cos(theta), r * std::sin(theta)};
}
inline Vec2f sampleUniformDiskPolar(Vec2f u) {
  const float r = std::sqrt(u.x), theta = 2 * kPi * u.y;
  return {r * std::cos(theta), r * std::sin(theta)};
}
inline Vec3f sampleCosineHemisphere(Vec2f u) {
  const Vec2f d = sampleUniformDiskConcentric(u);
  return {d.x, d.y, safeSqrt(1 - d.x * d.x - d.y * d.y)};
}
inline Vec3f sampleUniformSphere(Vec2f u) {
  const float z = 1 - 2 * u.x, r = safeSqrt(1 - z * z), phi = 2 * kPi * u.y;
  return {r * std::cos(phi), r * std::sin(phi), z};
}
inline constexpr float kUniformSpherePdf = 1 / (4 * kPi);
// Barycentrics of a uniform point on a triangle (pbrt-v4's area-preserving mapping).
inline std::array<float, 3> sampleUniformTriangle(Vec2f u) {
  float b0, b1;
  if (u.x < u.y) {
    b0 = u.x / 2;
    b1 = u.y - b0;
  } else {
    b1 = u.y / 2;
    b0 = u.x - b1;
  }
  return {b0, b1, 1 - b0 - b1};
}
inline float powerHeuristic(float fPdf, float gPdf) {
  const float f = fPdf * fPdf, g = gPdf * gPdf;
  if (std::isinf(f)) return 1;
  return f + g > 0 ? f / (f + g) : 0;
}

}  // namespace molten::render
