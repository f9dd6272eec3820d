// Pixel samplers: stratification of the pixel position, faster convergence than independent
// sampling on smooth integrands, and the Sobol' generator matrices read from Boost.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>

#include "sampler.h"

using namespace molten::render;

namespace {

struct Case {
  const char* name;
  SamplerKind kind;
  Randomization randomization = Randomization::FastOwen;
};

const Case kLowDiscrepancy[] = {
    {"zsobol", SamplerKind::ZSobol},
    {"zsobol owen", SamplerKind::ZSobol, Randomization::Owen},
    {"paddedsobol", SamplerKind::PaddedSobol},
    {"paddedsobol none", SamplerKind::PaddedSobol, Randomization::None},
    {"sobol", SamplerKind::Sobol},
    {"halton", SamplerKind::Halton, Randomization::PermuteDigits},
    {"halton owen", SamplerKind::Halton, Randomization::Owen},
    {"halton none", SamplerKind::Halton, Randomization::None},
    {"stratified", SamplerKind::Stratified},
    {"pmj02bn", SamplerKind::PMJ02BN},
};

SamplerSettings settingsOf(const Case& c) {
  SamplerSettings s;
  s.kind = c.kind;
  s.randomization = c.randomization;
  return s;
}

// Halton's pixel positions are stratified on 2^a x 3^b grids, the others on 2^a x 2^b grids.
std::pair<int, int> gridOf(SamplerKind kind) {
  return kind == SamplerKind::Halton ? std::pair{4, 9} : std::pair{4, 4};
}

}  // namespace

TEST(Sampler, PixelPositionsAreStratified) {
  for (const Case& c : kLowDiscrepancy) {
    const auto [nx, ny] = gridOf(c.kind);
    const int spp = nx * ny;
    SamplerSettings settings = settingsOf(c);
    settings.xSamples = nx;
    settings.ySamples = ny;
    const SamplerSetup setup(settings, std::uint32_t(spp), 3, 100, 60);
    PixelSampler sampler(setup);
    for (int px : {0, 7, 99})
      for (int py : {0, 31, 59}) {
        std::vector<int> count(std::size_t(nx * ny), 0);
        for (int i = 0; i < spp; ++i) {
          sampler.startPixelSample(px, py, std::uint32_t(i));
          const Vec2f u = sampler.getPixel2D();
          ASSERT_GE(u.x, 0.f);
          ASSERT_LT(u.x, 1.f);
          ASSERT_GE(u.y, 0.f);
          ASSERT_LT(u.y, 1.f);
          ++count[std::size_t(int(u.y * float(ny)) * nx + int(u.x * float(nx)))];
        }
        for (int n : count) EXPECT_EQ(n, 1) << c.name << " pixel " << px << "," << py;
      }
  }
}

TEST(Sampler, ZSobolPixelsOfABlockShareOneStratifiedPointSet) {
  // One sample in each pixel of a 4x4 block: the block's 16 points of a later 2D dimension
  // are one Owen-scrambled (0,2)-net, so one falls in each cell of every 2^a x 2^b grid of 16.
  const SamplerSetup setup(SamplerSettings{}, 1, 0, 64, 64);
  PixelSampler sampler(setup);
  for (int nx : {1, 2, 4, 8, 16}) {
    const int ny = 16 / nx;
    std::vector<int> count(16, 0);
    for (int y = 4; y < 8; ++y)
      for (int x = 8; x < 12; ++x) {
        sampler.startPixelSample(x, y, 0);
        sampler.getPixel2D();
        const Vec2f u = sampler.get2D();
        ++count[std::size_t(int(u.y * float(ny)) * nx + int(u.x * float(nx)))];
      }
    for (int n : count) EXPECT_EQ(n, 1) << nx << "x" << ny;
  }
}

TEST(Sampler, SmoothIntegralsConvergeFasterThanIndependentSampling) {
  // ∫∫ e^u sin(πv) du dv = (e − 1) 2/π and ∫ u² du = 1/3, estimated in each of 256 pixels with
  // the pixel's 256 samples; the RMS error over the pixels against independent sampling's.
  const double exact2D = (std::exp(1.0) - 1) * 2 / M_PI, exact1D = 1.0 / 3;
  constexpr int kPixels = 16, kSpp = 256;
  auto rmsErrors = [&](const SamplerSettings& settings) {
    const SamplerSetup setup(settings, kSpp, 5, kPixels, kPixels);
    PixelSampler sampler(setup);
    double se1 = 0, se2 = 0;
    for (int py = 0; py < kPixels; ++py)
      for (int px = 0; px < kPixels; ++px) {
        double sum1 = 0, sum2 = 0;
        for (int i = 0; i < kSpp; ++i) {
          sampler.startPixelSample(px, py, std::uint32_t(i));
          sampler.getPixel2D();
          sampler.skip2D();
          const float u1 = sampler.get1D();
          const Vec2f u = sampler.get2D();
          sum1 += double(u1) * u1;
          sum2 += std::exp(double(u.x)) * std::sin(M_PI * u.y);
        }
        se1 += std::pow(sum1 / kSpp - exact1D, 2);
        se2 += std::pow(sum2 / kSpp - exact2D, 2);
      }
    return std::pair{std::sqrt(se1 / (kPixels * kPixels)), std::sqrt(se2 / (kPixels * kPixels))};
  };
  SamplerSettings independent;
  independent.kind = SamplerKind::Independent;
  const auto [random1D, random2D] = rmsErrors(independent);
  // Independent sampling's RMS error is σ/√256: σ(u²) = 0.298, σ(e^u sin πv) = 0.670.
  EXPECT_NEAR(random1D, 0.298 / 16, 0.2 * 0.298 / 16);
  EXPECT_NEAR(random2D, 0.670 / 16, 0.2 * 0.670 / 16);
  for (const Case& c : kLowDiscrepancy) {
    SamplerSettings settings = settingsOf(c);
    settings.xSamples = settings.ySamples = 16;
    const auto [e1, e2] = rmsErrors(settings);
    // Stratified and jittered points have errors O(N^-1) or better, 16x fewer than O(N^-1/2)
    // at N = 256; a factor 4 leaves room for the logarithmic factors of Halton and Sobol'.
    EXPECT_LT(e1, random1D / 4) << c.name;
    EXPECT_LT(e2, random2D / 4) << c.name;
    RecordProperty(std::string(c.name) + "_rms_error_ratio_2d", std::to_string(e2 / random2D));
  }
}

TEST(Sampler, SobolMatricesAreJoeKuos) {
  // Dimension 0 is van der Corput's sequence; dimension 1 has primitive polynomial x + 1.
  // (The samplers evaluate these two without the matrices: the reversed index, and
  // sobol1Reversed, checked below against the matrix on 64-bit indices.)
  std::uint32_t d = 1u << 31;
  for (int k = 0; k < 64; ++k) {
    EXPECT_EQ(sobolMatrix(0)[k], k < 32 ? 1u << (31 - k) : 0u) << k;
    EXPECT_EQ(sobolMatrix(1)[k], d) << k;
    d ^= d >> 1;
  }
  auto point = [](std::uint64_t index, int dimension) {
    std::uint32_t v = 0;
    for (int k = 0; index; index >>= 1, ++k)
      if (index & 1) v ^= sobolMatrix(dimension)[k];
    return v;
  };
  for (std::uint64_t i = 0; i < 4096; ++i) {
    const std::uint64_t index = i < 64 ? std::uint64_t(1) << i : mixBits(i) >> (i % 64);
    ASSERT_EQ(reverseBits32(sobol1Reversed(index)), point(index, 1)) << std::hex << index;
  }
  // Every dimension's first 2^10 points fall one in each interval of length 2^-10, and
  // dimensions 0 and 1 form a (0,2)-sequence: one point in each elementary interval of area
  // 2^-10 of every shape.
  for (int dimension = 0; dimension < kSobolDimensions; ++dimension) {
    std::set<std::uint32_t> intervals;
    for (std::uint32_t i = 0; i < 1024; ++i) intervals.insert(point(i, dimension) >> 22);
    ASSERT_EQ(intervals.size(), 1024u) << "dimension " << dimension;
  }
  auto top = [](std::uint32_t v, int bits) { return bits == 0 ? 0 : v >> (32 - bits); };
  for (int a = 0; a <= 10; ++a) {
    std::set<std::uint32_t> cells;
    for (std::uint32_t i = 0; i < 1024; ++i)
      cells.insert((top(point(i, 0), a) << (10 - a)) | top(point(i, 1), 10 - a));
    EXPECT_EQ(cells.size(), 1024u) << a;
  }
}

TEST(Sampler, StratifiedFactorsAnOverriddenSampleCount) {
  // --spp 12 with xsamples 4, ysamples 4: 4 x 3 strata, each holding one pixel position.
  SamplerSettings settings;
  settings.kind = SamplerKind::Stratified;
  const SamplerSetup setup(settings, 12, 0, 8, 8);
  PixelSampler sampler(setup);
  std::set<std::pair<int, int>> strata;
  for (int i = 0; i < 12; ++i) {
    sampler.startPixelSample(2, 3, std::uint32_t(i));
    const Vec2f u = sampler.getPixel2D();
    strata.insert({int(u.x * 4), int(u.y * 3)});
  }
  EXPECT_EQ(strata.size(), 12u);
}

TEST(Sampler, NestedUniformScrambleIsAPrefixPreservingPermutation) {
  // A permutation of [0, 2^bits) in which two numbers sharing their top t bits map to two
  // numbers sharing their top t bits (zsobol's Morton indices: a pixel's samples stay together).
  for (int bits : {1, 7, 12}) {
    std::set<std::uint64_t> images;
    for (std::uint64_t v = 0; v < (std::uint64_t(1) << bits); ++v) {
      const std::uint64_t s = nestedUniformScramble(v, bits, 0x1234567u);
      ASSERT_LT(s, std::uint64_t(1) << bits);
      images.insert(s);
    }
    EXPECT_EQ(images.size(), std::size_t(1) << bits);
  }
  for (int bits : {20, 40, 60})
    for (std::uint64_t v :
         {std::uint64_t(0x0123456789abcdefull), std::uint64_t(0xfedcba987654321ull)})
      for (int t = 0; t < bits; ++t) {
        const std::uint64_t a = v & ((std::uint64_t(1) << bits) - 1);
        const std::uint64_t b = a ^ (std::uint64_t(1) << (bits - 1 - t));  // differs below t bits
        const std::uint64_t sa = nestedUniformScramble(a, bits, 99),
                            sb = nestedUniformScramble(b, bits, 99);
        ASSERT_EQ(sa >> (bits - t), sb >> (bits - t)) << bits << " " << t;
        ASSERT_NE(sa, sb);
      }
}

TEST(Sampler, HaltonAndSobolPixelsAreStrataOfOneSequenceOverTheImage) {
  // Sample n of every pixel, placed on the film, is one point of the sequence's n-th block: with
  // sample 0, the pixel positions of a film of 2^a x 3^b (halton) or 2^m x 2^m (sobol) pixels
  // are the sequence's first points, unscrambled.
  auto radicalInverse = [](std::uint64_t i, double base) {
    double v = 0, f = 1 / base;
    for (; i; i /= std::uint64_t(base), f /= base) v += double(i % std::uint64_t(base)) * f;
    return v;
  };
  auto sobol = [](std::uint32_t i, int dimension) {
    std::uint32_t v = 0;
    for (int k = 0; i; i >>= 1, ++k)
      if (i & 1) v ^= sobolMatrix(dimension)[k];
    return double(v) * 0x1p-32;
  };
  struct Film {
    SamplerKind kind;
    int width, height;
  };
  for (const Film film : {Film{SamplerKind::Halton, 4, 9}, Film{SamplerKind::Sobol, 8, 8}}) {
    SamplerSettings settings;
    settings.kind = film.kind;
    const SamplerSetup setup(settings, 4, 0, film.width, film.height);
    PixelSampler sampler(setup);
    std::vector<std::pair<double, double>> onFilm, expected;
    for (int y = 0; y < film.height; ++y)
      for (int x = 0; x < film.width; ++x) {
        sampler.startPixelSample(x, y, 0);
        const Vec2f u = sampler.getPixel2D();
        onFilm.push_back({(x + double(u.x)) / film.width, (y + double(u.y)) / film.height});
      }
    for (std::uint32_t i = 0; i < std::uint32_t(film.width * film.height); ++i)
      expected.push_back(film.kind == SamplerKind::Halton
                             ? std::pair{radicalInverse(i, 2), radicalInverse(i, 3)}
                             : std::pair{sobol(i, 0), sobol(i, 1)});
    std::sort(onFilm.begin(), onFilm.end());
    std::sort(expected.begin(), expected.end());
    for (std::size_t i = 0; i < expected.size(); ++i) {
      EXPECT_NEAR(onFilm[i].first, expected[i].first, 1e-6) << i;
      EXPECT_NEAR(onFilm[i].second, expected[i].second, 1e-6) << i;
    }
  }
}
