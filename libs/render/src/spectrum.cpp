#include "spectrum.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>

#include "bxdf.h"
#include "molten/core/blackbody.h"

namespace molten::render {
namespace {

// CIE standard illuminant D65 (CIE 015), relative spectral power every 10 nm from 360 to
// 830 nm; the CIE's 5 nm table is the linear interpolation of these values.
constexpr std::array<double, 48> kD65 = {
    46.6383, 52.0891, 49.9755, 54.6482, 82.7549, 91.486,  93.4318, 86.6823, 104.865, 117.008,
    117.812, 114.861, 115.923, 108.811, 109.354, 107.802, 104.79,  107.689, 104.405, 104.046,
    100,     96.3342, 95.788,  88.6856, 90.0062, 89.5991, 87.6987, 83.2886, 83.6992, 80.0268,
    80.2146, 82.2778, 78.2842, 69.7213, 71.6091, 74.349,  61.604,  69.8856, 75.087,  63.5927,
    46.4182, 66.8054, 63.3828, 64.304,  59.4519, 51.959,  57.4406, 60.3125};

Spectrum scaledToLuminance1(const Spectrum& s);

const Spectrum& d65() {
  static const Spectrum d65 = [] {
    std::vector<double> lambda, value;
    for (std::size_t i = 0; i < kD65.size(); ++i) {
      lambda.push_back(double(Spectrum::kMinNm) + 10.0 * double(i));
      value.push_back(kD65[i]);
    }
    return scaledToLuminance1(Spectrum::piecewiseLinear(lambda, value));
  }();
  return d65;
}

// ∫ s·(x̄,ȳ,z̄) dλ at 1 nm steps, divided by ∫ ȳ dλ (so that s = 1 has Y = 1).
Xyz toXyz(const Spectrum& s) {
  Xyz sum;
  double ySum = 0;
  for (int nm = Spectrum::kMinNm; nm <= Spectrum::kMaxNm; ++nm) {
    const Xyz c = cieColourMatching(nm);
    sum.x += c.x * s.at(nm);
    sum.y += c.y * s.at(nm);
    sum.z += c.z * s.at(nm);
    ySum += c.y;
  }
  return {sum.x / ySum, sum.y / ySum, sum.z / ySum};
}

Spectrum scaledToLuminance1(const Spectrum& s) {
  const double y = toXyz(s).y;
  std::vector<double> lambda, value;
  for (int nm = Spectrum::kMinNm; nm <= Spectrum::kMaxNm; ++nm) {
    lambda.push_back(nm);
    value.push_back(y > 0 ? s.at(nm) / y : 0);
  }
  return Spectrum::piecewiseLinear(lambda, value);
}

// Rec.709 weights per nanometre of a reflectance under D65, normalized so that S = 1 gives 1.
struct ReflectanceWeights {
  std::array<Rgb, Spectrum::kCount> w;
  ReflectanceWeights() {
    Rgb white;
    for (int i = 0; i < Spectrum::kCount; ++i) {
      const int nm = Spectrum::kMinNm + i;
      const Xyz c = cieColourMatching(nm);
      const double e = d65().at(nm);
      w[std::size_t(i)] = xyzToLinearRec709({c.x * e, c.y * e, c.z * e});
      white += w[std::size_t(i)];
    }
    for (Rgb& v : w) v = {v.r / white.r, v.g / white.g, v.b / white.b};
  }
  template <class F>
  Rgb project(F&& valueAt) const {
    double r = 0, g = 0, b = 0;
    for (int i = 0; i < Spectrum::kCount; ++i) {
      const double v = valueAt(Spectrum::kMinNm + i);
      r += w[std::size_t(i)].r * v;
      g += w[std::size_t(i)].g * v;
      b += w[std::size_t(i)].b * v;
    }
    return {float(std::max(r, 0.0)), float(std::max(g, 0.0)), float(std::max(b, 0.0))};
  }
};

const ReflectanceWeights& reflectanceWeights() {
  static const ReflectanceWeights weights;
  return weights;
}

float channel(const Rgb& c, int i) { return i == 0 ? c.r : i == 1 ? c.g : c.b; }
void setChannel(Rgb& c, int i, float v) { (i == 0 ? c.r : i == 1 ? c.g : c.b) = v; }

struct ChannelFit {
  float eta = 1, k = 0, scale = 1;
  double error = 0;  // Σ μ·(scale·F(μ) − target)²
};

// The conductor whose Fresnel curve matches `target` (reflectance at the cosines `mu`, the last
// being 1): η scanned over the range where some k ≥ 0 gives the normal-incidence reflectance
// R0 = target.back(), k from R0 = ((η−1)² + k²)/((η+1)² + k²).
ChannelFit fitFresnel(const std::vector<float>& mu, const std::vector<float>& target) {
  const double r0 = std::clamp(double(target.back()), 1e-6, 0.9999);
  const double s = std::sqrt(r0);
  const double etaLo = (1 - s) / (1 + s), etaHi = (1 + s) / (1 - s);
  auto kOf = [&](double eta) {
    return std::sqrt(std::max(0.0, (r0 * (eta + 1) * (eta + 1) - (eta - 1) * (eta - 1)) / (1 - r0)));
  };
  auto error = [&](double eta) {
    const double k = kOf(eta);
    double e = 0;
    for (std::size_t i = 0; i < mu.size(); ++i) {
      const double d = frConductor(mu[i], float(eta), float(k)) - target[i];
      e += mu[i] * d * d;
    }
    return e;
  };
  // A scan in log η, then golden-section search in the bracket around the best sample.
  constexpr int kScan = 48;
  const double logLo = std::log(etaLo), logHi = std::log(etaHi);
  int best = 0;
  double bestError = std::numeric_limits<double>::infinity();
  for (int i = 0; i <= kScan; ++i) {
    const double e = error(std::exp(logLo + (logHi - logLo) * i / kScan));
    if (e < bestError) bestError = e, best = i;
  }
  double a = logLo + (logHi - logLo) * std::max(best - 1, 0) / kScan;
  double b = logLo + (logHi - logLo) * std::min(best + 1, kScan) / kScan;
  const double phi = (std::sqrt(5.0) - 1) / 2;
  for (int iteration = 0; iteration < 24; ++iteration) {
    const double c = b - phi * (b - a), d = a + phi * (b - a);
    if (error(std::exp(c)) < error(std::exp(d)))
      b = d;
    else
      a = c;
  }
  const double eta = std::exp((a + b) / 2);
  return {float(eta), float(kOf(eta)), 1, error(eta)};
}

// A channel whose target exceeds 1 somewhere (a colour outside the gamut) is fitted as
// scale·F with the scale that fits best, scanned from the one that just brings it below 1.
ChannelFit fitChannel(const std::vector<float>& mu, const std::vector<float>& target) {
  const float peak = *std::max_element(target.begin(), target.end());
  if (peak <= 0.9999f) return fitFresnel(mu, target);
  ChannelFit best;
  best.error = std::numeric_limits<double>::infinity();
  constexpr int kScales = 12;
  for (int i = 0; i < kScales; ++i) {
    const float scale = peak / (0.9999f - 0.15f * float(i) / kScales);
    std::vector<float> scaled;
    for (float t : target) scaled.push_back(t / scale);
    ChannelFit fit = fitFresnel(mu, scaled);
    fit.scale = scale;
    fit.error *= double(scale) * scale;
    if (fit.error < best.error) best = fit;
  }
  return best;
}

}  // namespace

Spectrum Spectrum::piecewiseLinear(const std::vector<double>& lambda,
                                   const std::vector<double>& value) {
  Spectrum s;
  for (int nm = kMinNm; nm <= kMaxNm; ++nm) {
    auto upper = std::lower_bound(lambda.begin(), lambda.end(), double(nm));
    double v = 0;
    if (upper != lambda.end()) {
      const std::size_t j = std::size_t(upper - lambda.begin());
      if (*upper == nm) {
        v = value[j];
      } else if (j > 0) {
        const double t = (nm - lambda[j - 1]) / (lambda[j] - lambda[j - 1]);
        v = value[j - 1] + t * (value[j] - value[j - 1]);
      }
    }
    s.values_[std::size_t(nm - kMinNm)] = v;
  }
  return s;
}

Spectrum Spectrum::blackbody(double kelvin) {
  Spectrum s;
  if (!(kelvin > 0)) return s;
  // Wien's displacement law gives the peak, in nm.
  const double peak = planckRadiance(2.8977721e6 / kelvin, kelvin);
  for (int nm = kMinNm; nm <= kMaxNm; ++nm)
    s.values_[std::size_t(nm - kMinNm)] = planckRadiance(nm, kelvin) / peak;
  return s;
}

std::optional<Spectrum> Spectrum::namedIlluminant(const std::string& name) {
  if (name == "stdillum-D65") return d65();
  if (name == "stdillum-A") {
    // CIE illuminant A is defined by this formula (CIE 015), c2 = 1.435e7 nm·K, T = 2848 K.
    constexpr double kC2OverT = 1.435e7 / 2848;
    Spectrum a;
    for (int nm = kMinNm; nm <= kMaxNm; ++nm)
      a.values_[std::size_t(nm - kMinNm)] =
          100 * std::pow(560.0 / nm, 5) * std::expm1(kC2OverT / 560) / std::expm1(kC2OverT / nm);
    return scaledToLuminance1(a);
  }
  return std::nullopt;
}

double Spectrum::at(double nm) const {
  const double x = std::clamp(nm, double(kMinNm), double(kMaxNm)) - kMinNm;
  const std::size_t i = std::min(std::size_t(x), std::size_t(kCount - 2));
  const double t = x - double(i);
  return values_[i] * (1 - t) + values_[i + 1] * t;
}

Spectrum readSpectrumFile(const std::filesystem::path& file, const FileLocation& namedBy) {
  std::ifstream in(file, std::ios::binary);
  std::error_code ec;
  if (!in || !std::filesystem::is_regular_file(file, ec))
    throw InputError(namedBy, "cannot read the spectrum file", file.string());
  std::vector<double> lambda, value;
  std::string line;
  std::int64_t lineNumber = 0, firstLine = 0;
  while (std::getline(in, line)) {
    ++lineNumber;
    const std::string_view text(line.data(), std::min(line.find('#'), line.size()));
    std::size_t pos = 0;
    while (true) {
      pos = text.find_first_not_of(" \t\r\f\v,", pos);
      if (pos == std::string_view::npos) break;
      const std::size_t end = std::min(text.find_first_of(" \t\r\f\v,", pos), text.size());
      const std::string_view word = text.substr(pos, end - pos);
      const FileLocation at{file.string(), lineNumber, std::int64_t(pos + 1)};
      double v = 0;
      const auto [ptr, err] = std::from_chars(word.data(), word.data() + word.size(), v);
      if (err != std::errc() || ptr != word.data() + word.size() || !std::isfinite(v))
        throw InputError(at, "spectrum file: expected a number", word);
      if (lambda.size() == value.size()) {
        if (!lambda.empty() && v <= lambda.back())
          throw InputError(at, "spectrum file: wavelengths must increase (previous " +
                                   std::to_string(lambda.back()) + " nm)",
                           word);
        lambda.push_back(v);
        if (lambda.size() == 1) firstLine = lineNumber;
      } else {
        value.push_back(v);
      }
      pos = end;
    }
  }
  if (lambda.empty()) throw InputError(FileLocation{file.string()}, "spectrum file: no values");
  if (lambda.size() != value.size())
    throw InputError(FileLocation{file.string(), lineNumber},
                     "spectrum file: odd number of values (a wavelength without its value)");
  if (lambda.back() < Spectrum::kMinNm || lambda.front() > Spectrum::kMaxNm)
    throw InputError(FileLocation{file.string(), firstLine},
                     "spectrum file: no wavelength within 360-830 nm");
  return Spectrum::piecewiseLinear(lambda, value);
}

Rgb reflectanceRgb(const Spectrum& s) {
  return reflectanceWeights().project([&](int nm) { return s.at(nm); });
}

Rgb emissionRgb(const Spectrum& s) {
  const Rgb c = xyzToLinearRec709(toXyz(s));
  const Rgb clamped(std::max(c.r, 0.f), std::max(c.g, 0.f), std::max(c.b, 0.f));
  const float y = clamped.luminance();
  return y > 0 ? clamped / y : Rgb();
}

ConductorRgb conductorRgb(const Spectrum& eta, const Spectrum& k, float outsideEta) {
  constexpr int kAngles = 64;
  std::vector<float> mu;
  for (int i = 0; i < kAngles; ++i) mu.push_back((float(i) + 0.5f) / kAngles);
  mu.push_back(1);
  std::array<std::vector<float>, 3> target;
  for (float m : mu) {
    const Rgb f = reflectanceWeights().project([&](int nm) {
      return frConductor(m, float(eta.at(nm)) / outsideEta, float(k.at(nm)) / outsideEta);
    });
    for (int c = 0; c < 3; ++c) target[std::size_t(c)].push_back(channel(f, c));
  }
  ConductorRgb result;
  for (int c = 0; c < 3; ++c) {
    const ChannelFit fit = fitChannel(mu, target[std::size_t(c)]);
    setChannel(result.eta, c, fit.eta);
    setChannel(result.k, c, fit.k);
    setChannel(result.scale, c, fit.scale);
    double weights = 0;
    for (float m : mu) weights += m;
    result.fresnelError = std::max(result.fresnelError, float(std::sqrt(fit.error / weights)));
  }
  return result;
}

}  // namespace molten::render
