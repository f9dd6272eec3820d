#pragma once
// Spectra given to scene parameters (.spd files, inline [λ v …] lists, "blackbody" T, pbrt-v4's
// stdillum-* names) and their reduction to linear Rec.709, the way pbrt-v4's RGB film sees them:
// its RGB lights emit the colour space's white (D65) times an RGB, and its spectral lights are
// scaled to a luminance of 1 nit.

#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "molten/core/error.h"
#include "molten/core/rgb.h"

namespace molten::render {

// A spectrum sampled every nanometre over pbrt-v4's visible range, 360–830 nm.
class Spectrum {
 public:
  static constexpr int kMinNm = 360, kMaxNm = 830, kCount = kMaxNm - kMinNm + 1;

  // Linear between the samples (wavelengths increasing), zero outside them, as pbrt-v4's
  // PiecewiseLinearSpectrum.
  static Spectrum piecewiseLinear(const std::vector<double>& lambda,
                                  const std::vector<double>& value);
  // Planck's law at `kelvin`, divided by its peak (pbrt-v4's BlackbodySpectrum).
  static Spectrum blackbody(double kelvin);
  // pbrt-v4's "stdillum-A" and "stdillum-D65", scaled to luminance 1; nullopt for other names.
  static std::optional<Spectrum> namedIlluminant(const std::string& name);
  static constexpr const char* kIlluminantNames = "stdillum-{A,D65}";

  double at(int nm) const { return values_[std::size_t(nm - kMinNm)]; }
  // Linear interpolation at a wavelength inside the range.
  double at(double nm) const;

 private:
  std::array<double, kCount> values_{};
};

// Reads pbrt-v4's spectrum file format: "λ value" pairs of numbers separated by white space,
// '#' to the end of a line a comment, wavelengths in nm and increasing. Errors name the line and
// the value at fault; `namedBy` (the parameter naming the file) is where an unreadable file is.
Spectrum readSpectrumFile(const std::filesystem::path& file, const FileLocation& namedBy);

// What pbrt-v4 sees of a reflectance (or any other unbounded quantity, such as an absorption
// coefficient) lit by the colour space's white: ∫ S·D65·(x̄,ȳ,z̄) to Rec.709, per channel
// divided by the same for S = 1, so that a constant spectrum c gives (c, c, c). Negative
// channels (outside the gamut) are clamped to 0.
Rgb reflectanceRgb(const Spectrum& s);
// The colour of an emission spectrum at luminance 1, as pbrt-v4 scales spectral lights
// (negative channels clamped to 0, then rescaled to luminance 1).
Rgb emissionRgb(const Spectrum& s);

// A conductor's spectral complex IOR η + ik reduced to one (η, k) pair per channel, such that
// the per-channel Fresnel reflectance follows what pbrt-v4 renders: the spectral Fresnel
// reflectance, reduced as a reflectance (reflectanceRgb) at each angle. The pair matches it
// exactly at normal incidence and best (cosine-weighted least squares) over all angles. A
// saturated metal (gold) reflects more than 1 in a channel (red) at some angles once reduced;
// that channel gets the factor `scale` > 1 on its Fresnel reflectance, fitted with the pair.
// Under a dielectric of index `outsideEta` (a coat), the pair is the conductor's index relative
// to it, η/outsideEta + ik/outsideEta, and is fitted to that interface's reflectance.
struct ConductorRgb {
  Rgb eta, k, scale = Rgb(1);
  // The cosine-weighted RMS difference between the fitted and the reduced spectral Fresnel
  // reflectance over the hemisphere, in the worst channel.
  float fresnelError = 0;
};
ConductorRgb conductorRgb(const Spectrum& eta, const Spectrum& k, float outsideEta = 1);

}  // namespace molten::render
