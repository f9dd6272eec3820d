#include "molten/core/blackbody.h"

#include <gtest/gtest.h>

#include <cmath>

namespace molten {
namespace {

constexpr double kWienB = 2.897771955e6;  // Wien's displacement constant, nm·K
constexpr double kSigma = 5.670374419e-8;
constexpr double kPi = 3.14159265358979323846;

double chromaticityX(const Xyz& c) { return c.x / (c.x + c.y + c.z); }
double chromaticityY(const Xyz& c) { return c.y / (c.x + c.y + c.z); }

// Golden-section search for the peak of Planck's law.
double peakWavelength(double kelvin) {
  double a = 50, b = 20000;
  const double g = (std::sqrt(5.0) - 1) / 2;
  for (int i = 0; i < 200; ++i) {
    const double c = b - g * (b - a), d = a + g * (b - a);
    if (planckRadiance(c, kelvin) > planckRadiance(d, kelvin)) b = d; else a = c;
  }
  return (a + b) / 2;
}

TEST(Blackbody, PeakFollowsWiensDisplacementLaw) {
  for (double t : {800.0, 1500.0, 3000.0, 5778.0, 10000.0}) {
    EXPECT_NEAR(peakWavelength(t) * t / kWienB, 1.0, 1e-6) << t << " K";
  }
}

TEST(Blackbody, SpectrumIntegratesToStefanBoltzmann) {
  for (double t : {1000.0, 6500.0}) {
    // Trapezoid in log-wavelength over 10 nm .. 1 mm, where Planck's law is smooth.
    double sum = 0;
    const int n = 20000;
    const double l0 = std::log(10.0), l1 = std::log(1e6);
    for (int i = 0; i <= n; ++i) {
      const double l = l0 + (l1 - l0) * i / n, lambda = std::exp(l);
      sum += (i == 0 || i == n ? 0.5 : 1.0) * planckRadiance(lambda, t) * lambda;
    }
    sum *= (l1 - l0) / n;
    EXPECT_NEAR(sum / (kSigma * t * t * t * t / kPi), 1.0, 1e-5) << t << " K";
  }
}

TEST(Blackbody, ColourMatchingFitHasEqualEnergyWhite) {
  // The CIE functions are normalised so that the equal-energy spectrum has X = Y = Z; the
  // published fit reproduces that to about 1 %.
  Xyz sum;
  for (int l = 360; l <= 830; ++l) {
    const Xyz c = cieColourMatching(l);
    sum.x += c.x, sum.y += c.y, sum.z += c.z;
  }
  EXPECT_NEAR(sum.y, 106.86, 1.5);  // ∫ȳ of the tabulated CIE 1931 functions
  EXPECT_NEAR(sum.x / sum.y, 1.0, 0.015);
  EXPECT_NEAR(sum.z / sum.y, 1.0, 0.015);
}

TEST(Blackbody, IlluminantAChromaticityOnPlanckianLocus) {
  // CIE illuminant A is a 2856 K black body: (x, y) = (0.44757, 0.40745). The analytic
  // colour-matching fit is accurate to about 1e-3 in chromaticity.
  const Xyz a = blackbodyXyz(2856);
  EXPECT_NEAR(chromaticityX(a), 0.44757, 2e-3);
  EXPECT_NEAR(chromaticityY(a), 0.40745, 2e-3);
}

TEST(Blackbody, ColourMovesFromRedTowardBlueAsTemperatureRises) {
  double lastX = 1, lastBlueOverRed = 0;
  for (double t = 800; t <= 20000; t *= 1.1) {
    const double x = chromaticityX(blackbodyXyz(t));
    const Rgb c = blackbodyRgb(t, BlackbodyMode::Normalized);
    EXPECT_LT(x, lastX) << t << " K";
    EXPECT_GE(c.b / c.r, lastBlueOverRed) << t << " K";
    lastX = x;
    lastBlueOverRed = c.b / c.r;
  }
  const Rgb warm = blackbodyRgb(1500, BlackbodyMode::Normalized);
  EXPECT_GT(warm.r, warm.g);
  EXPECT_GT(warm.g, warm.b);
  const Rgb hot = blackbodyRgb(15000, BlackbodyMode::Normalized);
  EXPECT_GT(hot.b, hot.g);
  EXPECT_GT(hot.g, hot.r);
}

TEST(Blackbody, SixtyFiveHundredKelvinIsCloseToWhite) {
  // Rec.709 white is D65, which is not a black body: it lies Δuv ≈ 0.003 off the Planckian
  // locus (correlated colour temperature 6504 K). That offset moves the channels by a few
  // percent, so each must be within 0.05 of the white (1, 1, 1).
  const Rgb c = blackbodyRgb(6500, BlackbodyMode::Normalized);
  EXPECT_NEAR(c.r, 1.0, 0.05);
  EXPECT_NEAR(c.g, 1.0, 0.05);
  EXPECT_NEAR(c.b, 1.0, 0.05);
}

TEST(Blackbody, NormalizedHasLuminanceOnePhysicalGrowsAsFourthPower) {
  for (double t : {500.0, 1000.0, 1900.0, 3000.0, 6500.0, 30000.0}) {
    const Rgb n = blackbodyRgb(t, BlackbodyMode::Normalized);
    EXPECT_NEAR(n.luminance(), 1.0, 1e-5) << t << " K";
    EXPECT_GE(std::fmin(n.r, std::fmin(n.g, n.b)), 0.f) << t << " K";
    const Rgb p = blackbodyRgb(t, BlackbodyMode::Physical);
    EXPECT_NEAR(p.luminance() / (kSigma * t * t * t * t / kPi * 1e-6), 1.0, 1e-5) << t << " K";
    EXPECT_NEAR(p.r / n.r, p.luminance(), 1e-4 * p.luminance());
  }
  EXPECT_NEAR(blackbodyRgb(4000, BlackbodyMode::Physical).luminance() /
                  blackbodyRgb(2000, BlackbodyMode::Physical).luminance(), 16.0, 1e-4);
}

TEST(Blackbody, NonPositiveTemperatureEmitsNothingAndExtremesAreFinite) {
  EXPECT_TRUE(blackbodyRgb(0, BlackbodyMode::Normalized).isBlack());
  EXPECT_TRUE(blackbodyRgb(-5, BlackbodyMode::Physical).isBlack());
  EXPECT_TRUE(blackbodyRgb(std::nan(""), BlackbodyMode::Physical).isBlack());
  for (double t : {1.0, 20.0, 1e6}) {
    const Rgb c = blackbodyRgb(t, BlackbodyMode::Normalized);
    EXPECT_TRUE(std::isfinite(c.r) && std::isfinite(c.g) && std::isfinite(c.b)) << t << " K";
    EXPECT_NEAR(c.luminance(), 1.0, 1e-5) << t << " K";
  }
}

}  // namespace
}  // namespace molten
