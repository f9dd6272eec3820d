#pragma once
// Linear Rec.709 RGB radiance, the colour space used throughout molten.

namespace molten {

struct Rgb {
  float r = 0, g = 0, b = 0;

  constexpr Rgb() = default;
  constexpr Rgb(float r_, float g_, float b_) : r(r_), g(g_), b(b_) {}
  constexpr explicit Rgb(float v) : r(v), g(v), b(v) {}

  constexpr Rgb operator+(const Rgb& o) const { return {r + o.r, g + o.g, b + o.b}; }
  constexpr Rgb operator-(const Rgb& o) const { return {r - o.r, g - o.g, b - o.b}; }
  constexpr Rgb operator*(const Rgb& o) const { return {r * o.r, g * o.g, b * o.b}; }
  constexpr Rgb operator*(float s) const { return {r * s, g * s, b * s}; }
  constexpr Rgb operator/(float s) const { return {r / s, g / s, b / s}; }
  constexpr Rgb& operator+=(const Rgb& o) { return *this = *this + o; }
  constexpr Rgb& operator*=(const Rgb& o) { return *this = *this * o; }
  constexpr Rgb& operator*=(float s) { return *this = *this * s; }
  constexpr bool operator==(const Rgb&) const = default;

  constexpr bool isBlack() const { return r == 0 && g == 0 && b == 0; }
  constexpr float maxComponent() const { return r > g ? (r > b ? r : b) : (g > b ? g : b); }
  // Relative luminance Y of linear Rec.709.
  constexpr float luminance() const { return 0.2126f * r + 0.7152f * g + 0.0722f * b; }
};

constexpr Rgb operator*(float s, const Rgb& c) { return c * s; }

}  // namespace molten
