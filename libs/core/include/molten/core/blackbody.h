#pragma once
// Blackbody colour: Planck's law integrated against the CIE 1931 2° colour-matching functions
// (the multi-lobe Gaussian fit of Wyman, Sloan and Shirley, JCGT 2013), XYZ -> linear Rec.709.
//
// Which mode the tools use by default: temperature grids in molten-render's VolumeLight use
// Normalized (as pbrt-v4 does: colour from the temperature, brightness from "scale").
// molten-voxelize writes temperatures in Kelvin; with --bake-rgb it bakes the colour, by
// default Normalized as well (--blackbody physical for the T⁴ brightness).

#include "molten/core/rgb.h"

namespace molten {

enum class BlackbodyMode {
  // Luminance 1: the colour of a black body at that temperature, brightness left to the caller.
  Normalized,
  // Absolute: the Normalized colour times the black body's total radiance σT⁴/π, expressed in
  // W·sr⁻¹·mm⁻² (1e-6 of the SI W·sr⁻¹·m⁻², the unit Cycles uses), so luminance is σT⁴/π·1e-6
  // (≈ 0.09 at 1500 K, 1.0 at ≈ 2730 K, 32 at 6500 K) and grows exactly as T⁴.
  Physical,
};

// Spectral radiance of a black body (Planck's law) in W·sr⁻¹·m⁻²·nm⁻¹.
double planckRadiance(double wavelengthNm, double kelvin);

struct Xyz {
  double x = 0, y = 0, z = 0;
};

// CIE 1931 2° colour-matching functions at a wavelength (analytic multi-lobe fit).
Xyz cieColourMatching(double wavelengthNm);

// Linear Rec.709 (sRGB primaries, D65 white) from CIE XYZ.
Rgb xyzToLinearRec709(const Xyz& xyz);

// Chromaticity-preserving colour of a black body; components are clamped at 0 where the
// colour lies outside the Rec.709 gamut (below about 1900 K blue goes negative), and Normalized
// is rescaled so that luminance stays exactly 1. Zero for kelvin <= 0.
Rgb blackbodyRgb(double kelvin, BlackbodyMode mode);

// XYZ of a black body, ∫ B(λ,T)·(x̄,ȳ,z̄)(λ) dλ over 360–830 nm, in W·sr⁻¹·m⁻² (ȳ-weighted).
Xyz blackbodyXyz(double kelvin);

}  // namespace molten
