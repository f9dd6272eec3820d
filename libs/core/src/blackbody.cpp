#include "molten/core/blackbody.h"

#include <array>
#include <cmath>

namespace molten {

namespace {

constexpr double kPlanck = 6.62607015e-34;     // J·s
constexpr double kLightSpeed = 299792458.0;    // m/s
constexpr double kBoltzmann = 1.380649e-23;    // J/K
constexpr double kStefanBoltzmann = 5.670374419e-8;  // W·m⁻²·K⁻⁴
constexpr double kPi = 3.14159265358979323846;
constexpr double kSecondRadiation = kPlanck * kLightSpeed / kBoltzmann;  // c2, m·K

constexpr double kLambdaMin = 360, kLambdaMax = 830;  // nm, the CIE tabulation range
constexpr int kLambdaSteps = 470;                     // 1 nm, Simpson's rule (even count)
constexpr double kLambdaStep = (kLambdaMax - kLambdaMin) / kLambdaSteps;

// One lobe of the fit: a Gaussian with different widths left and right of its peak.
double lobe(double lambda, double mu, double sigmaLeft, double sigmaRight) {
  const double t = (lambda - mu) / (lambda < mu ? sigmaLeft : sigmaRight);
  return std::exp(-0.5 * t * t);
}

// Simpson weights times the colour-matching functions on the wavelength grid, computed once.
struct WeightedCmf {
  std::array<Xyz, kLambdaSteps + 1> w;
  WeightedCmf() {
    for (int i = 0; i <= kLambdaSteps; ++i) {
      const double simpson = (i == 0 || i == kLambdaSteps) ? 1 : (i % 2 ? 4 : 2);
      const Xyz c = cieColourMatching(kLambdaMin + i * kLambdaStep);
      const double f = simpson * kLambdaStep / 3;
      w[i] = {c.x * f, c.y * f, c.z * f};
    }
  }
};

const WeightedCmf& weightedCmf() {
  static const WeightedCmf table;
  return table;
}

// ∫ (x̄,ȳ,z̄) · B(λ,T)/B(λmax of the range,T): the XYZ up to a positive factor, computed without
// overflow or underflow of exp(c2/λT) at any temperature.
Xyz relativeXyz(double kelvin) {
  const WeightedCmf& cmf = weightedCmf();
  const double a = kSecondRadiation * 1e9 / kelvin;  // c2/T in nm
  Xyz sum;
  for (int i = 0; i <= kLambdaSteps; ++i) {
    const double lambda = kLambdaMin + i * kLambdaStep;
    const double r = kLambdaMax / lambda;
    // B(λ)/B(λmax) = (λmax/λ)^5 · exp(-a(1/λ - 1/λmax)) · (1 - e^{-a/λmax}) / (1 - e^{-a/λ})
    const double ratio = std::pow(r, 5) * std::exp(-a * (1 / lambda - 1 / kLambdaMax)) *
                         (-std::expm1(-a / kLambdaMax)) / (-std::expm1(-a / lambda));
    sum.x += cmf.w[i].x * ratio;
    sum.y += cmf.w[i].y * ratio;
    sum.z += cmf.w[i].z * ratio;
  }
  return sum;
}

}  // namespace

double planckRadiance(double wavelengthNm, double kelvin) {
  if (kelvin <= 0) return 0;
  const double lambda = wavelengthNm * 1e-9;
  const double perMetre = 2 * kPlanck * kLightSpeed * kLightSpeed / std::pow(lambda, 5) /
                          std::expm1(kSecondRadiation / (lambda * kelvin));
  return perMetre * 1e-9;
}

Xyz cieColourMatching(double l) {
  return {1.056 * lobe(l, 599.8, 37.9, 31.0) + 0.362 * lobe(l, 442.0, 16.0, 26.7) -
              0.065 * lobe(l, 501.1, 20.4, 26.2),
          0.821 * lobe(l, 568.8, 46.9, 40.5) + 0.286 * lobe(l, 530.9, 16.3, 31.1),
          1.217 * lobe(l, 437.0, 11.8, 36.0) + 0.681 * lobe(l, 459.0, 26.0, 13.8)};
}

Rgb xyzToLinearRec709(const Xyz& c) {
  return {float(3.2404542 * c.x - 1.5371385 * c.y - 0.4985314 * c.z),
          float(-0.9692660 * c.x + 1.8760108 * c.y + 0.0415560 * c.z),
          float(0.0556434 * c.x - 0.2040259 * c.y + 1.0572252 * c.z)};
}

Xyz blackbodyXyz(double kelvin) {
  if (kelvin <= 0) return {};
  const Xyz rel = relativeXyz(kelvin);
  const double scale = planckRadiance(kLambdaMax, kelvin);
  return {rel.x * scale, rel.y * scale, rel.z * scale};
}

Rgb blackbodyRgb(double kelvin, BlackbodyMode mode) {
  if (!(kelvin > 0)) return {};
  const Xyz rel = relativeXyz(kelvin);
  if (!(rel.y > 0)) return {};
  const Rgb linear = xyzToLinearRec709({rel.x / rel.y, 1.0, rel.z / rel.y});
  Rgb clamped(std::fmax(linear.r, 0.f), std::fmax(linear.g, 0.f), std::fmax(linear.b, 0.f));
  clamped *= 1 / clamped.luminance();
  if (mode == BlackbodyMode::Normalized) return clamped;
  const double t2 = kelvin * kelvin;
  return clamped * float(kStefanBoltzmann * t2 * t2 / kPi * 1e-6);
}

}  // namespace molten
