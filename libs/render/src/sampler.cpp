#include "sampler.h"

#include <algorithm>
#include <bit>
#include <boost/random/sobol.hpp>
#include <cmath>
#include <tuple>

namespace molten::render {
namespace {

int ceilLog2(std::uint32_t n) { return n <= 1 ? 0 : 32 - std::countl_zero(n - 1); }

// zsobol's scramble seeds are tabulated for the dimensions of paths up to about 30 bounces.
constexpr std::uint64_t kZSobolTabulatedDimensions = 256;

// The first kHaltonDimensions primes: Halton dimension d is the radical inverse in base prime d.
// Dimensions past them wrap around to dimension 2 (as pbrt-v4 does past its 1000 primes).
constexpr int kHaltonDimensions = 256;
constexpr std::array<std::uint16_t, kHaltonDimensions> kPrimes = [] {
  std::array<std::uint16_t, kHaltonDimensions> primes{};
  int count = 0;
  for (std::uint16_t n = 2; count < kHaltonDimensions; ++n) {
    bool prime = true;
    for (int i = 0; i < count && primes[i] * primes[i] <= n; ++i) prime = prime && n % primes[i];
    if (prime) primes[count++] = n;
  }
  return primes;
}();

// Digits of base b kept in a Halton coordinate: enough for float precision (b^n >= 2^24).
int haltonDigits(std::uint64_t base) {
  int n = 0;
  for (std::uint64_t scale = 1; scale < (1u << 24); scale *= base) ++n;
  return n;
}

std::uint64_t spreadBits(std::uint32_t v) {
  std::uint64_t x = v;
  x = (x | (x << 16)) & 0x0000ffff0000ffffull;
  x = (x | (x << 8)) & 0x00ff00ff00ff00ffull;
  x = (x | (x << 4)) & 0x0f0f0f0f0f0f0f0full;
  x = (x | (x << 2)) & 0x3333333333333333ull;
  x = (x | (x << 1)) & 0x5555555555555555ull;
  return x;
}
std::uint64_t mortonCode(std::uint32_t x, std::uint32_t y) {
  return spreadBits(x) | (spreadBits(y) << 1);
}

// A nested uniform (Owen) scramble of all 32 bits: each bit is flipped by a hash of the bits
// above it, so points in the same binary interval stay in the same (permuted) interval.
std::uint32_t owenScramble(std::uint32_t v, std::uint32_t seed) {
  std::uint32_t out = v;
  for (int b = 0; b < 32; ++b) {
    const std::uint32_t prefix = b == 0 ? 0 : v >> (32 - b);  // the b bits above bit 31 - b
    const std::uint64_t key = (std::uint64_t(seed) << 32) | (std::uint64_t(1) << b) | prefix;
    if (mixBits(key) & 1) out ^= 1u << (31 - b);
  }
  return out;
}

std::uint32_t scramble(std::uint32_t v, std::uint32_t seed, Randomization r) {
  switch (r) {
    case Randomization::None:
      return v;
    case Randomization::PermuteDigits:
      return v ^ seed;
    case Randomization::FastOwen:
      return fastOwenScramble(v, seed);
    case Randomization::Owen:
      return owenScramble(v, seed);
  }
  return v;
}

std::uint32_t sobolBits(std::uint64_t index, int dimension) {
  if (dimension == 0) return reverseBits32(std::uint32_t(index));
  if (dimension == 1) return reverseBits32(sobol1Reversed(index));
  const std::uint32_t* matrix = sobolMatrix(dimension);
  std::uint32_t v = 0;
  for (int k = 0; index; index >>= 1, ++k)
    if (index & 1) v ^= matrix[k];
  return v;
}

// A scrambled Sobol' coordinate; out of line, so that sobolDimension's common case (Owen-scrambled
// dimensions 0 and 1) inlines into get1D and get2D.
[[gnu::noinline]] float scrambledSobol(std::uint64_t index, int dimension, std::uint32_t seed,
                                       Randomization r) {
  return bitsToFloat(scramble(sobolBits(index, dimension), seed, r));
}

// Inverse of the linear map from the low 2m bits of a Sobol' index to the top m bits of its
// first two coordinates (x bits above y bits). It is invertible because those coordinates form a
// (0,2)-sequence: every 4^m consecutive points put one point in each of the 2^m x 2^m cells.
struct PixelIndexMap {
  std::uint64_t inverse[64] = {};  // column c: the index bits that give output bit c
};

PixelIndexMap pixelIndexMap(int m) {
  const int n = 2 * m;
  std::uint64_t rows[64] = {}, inverseRows[64] = {};  // row r: bits over the index bits
  for (int c = 0; c < n; ++c) {
    const std::uint64_t column =
        (std::uint64_t(sobolBits(std::uint64_t(1) << c, 0) >> (32 - m)) << m) |
        (sobolBits(std::uint64_t(1) << c, 1) >> (32 - m));
    for (int r = 0; r < n; ++r)
      if (column >> r & 1) rows[r] |= std::uint64_t(1) << c;
  }
  for (int r = 0; r < n; ++r) inverseRows[r] = std::uint64_t(1) << r;
  for (int c = 0; c < n; ++c) {  // Gauss-Jordan elimination over GF(2)
    int pivot = c;
    while (!(rows[pivot] >> c & 1)) ++pivot;  // exists: the map is invertible
    std::swap(rows[c], rows[pivot]);
    std::swap(inverseRows[c], inverseRows[pivot]);
    for (int r = 0; r < n; ++r)
      if (r != c && (rows[r] >> c & 1)) {
        rows[r] ^= rows[c];
        inverseRows[r] ^= inverseRows[c];
      }
  }
  PixelIndexMap map;
  for (int r = 0; r < n; ++r)
    for (int c = 0; c < n; ++c)
      if (inverseRows[r] >> c & 1) map.inverse[c] |= std::uint64_t(1) << r;
  return map;
}

constexpr int kMaxLog2Scale = 16;  // a sobol image up to 65,536 pixels on a side
const PixelIndexMap& pixelIndexMapFor(int m) {
  static const std::array<PixelIndexMap, kMaxLog2Scale + 1> maps = [] {
    std::array<PixelIndexMap, kMaxLog2Scale + 1> all;
    for (int m = 0; m <= kMaxLog2Scale; ++m) all[std::size_t(m)] = pixelIndexMap(m);
    return all;
  }();
  return maps[std::size_t(m)];
}

// The index of the n-th Sobol' point whose first two coordinates, scaled by 2^m, fall in pixel
// (x, y): points [n 4^m, (n+1) 4^m) hold one per pixel, and the low 2m bits pick it.
std::uint64_t sobolPixelIndex(int m, std::uint64_t n, std::uint32_t x, std::uint32_t y) {
  if (m == 0) return n;
  const std::uint64_t high = n << (2 * m);
  const std::uint64_t target =
      ((std::uint64_t(x) << m) | y) ^
      ((std::uint64_t(sobolBits(high, 0) >> (32 - m)) << m) | (sobolBits(high, 1) >> (32 - m)));
  std::uint64_t low = 0;
  const PixelIndexMap& map = pixelIndexMapFor(m);
  for (int c = 0; c < 2 * m; ++c)
    if (target >> c & 1) low ^= map.inverse[c];
  return high | low;
}

std::uint64_t inverseRadicalInverse(std::uint64_t inverse, std::uint64_t base, int digits) {
  std::uint64_t index = 0;
  for (int i = 0; i < digits; ++i) {
    index = index * base + inverse % base;
    inverse /= base;
  }
  return index;
}

// x with a x = 1 (mod n), for coprime a and n.
std::uint64_t multiplicativeInverse(std::uint64_t a, std::uint64_t n) {
  std::int64_t r0 = std::int64_t(n), r1 = std::int64_t(a % n), t0 = 0, t1 = 1;
  while (r1 != 0) {
    const std::int64_t q = r0 / r1;
    std::tie(r0, r1) = std::pair{r1, r0 - q * r1};
    std::tie(t0, t1) = std::pair{t1, t0 - q * t1};
  }
  return std::uint64_t((t0 % std::int64_t(n) + std::int64_t(n)) % std::int64_t(n));
}

}  // namespace

const std::uint32_t* sobolMatrix(int dimension) {
  static const std::vector<std::uint32_t> matrices = [] {
    using Lattice = boost::random::qrng_detail::sobol_lattice<std::uint64_t, 64,
                                                              boost::random::default_sobol_table>;
    const Lattice lattice(kSobolDimensions);
    std::vector<std::uint32_t> m(std::size_t(kSobolDimensions) * 64);
    for (std::size_t d = 0; d < std::size_t(kSobolDimensions); ++d)
      for (std::size_t k = 0; k < 64; ++k)
        m[d * 64 + k] = std::uint32_t(*lattice.iter_at(kSobolDimensions * k + d) >> 32);
    return m;
  }();
  return matrices.data() + std::size_t(dimension) * 64;
}

SamplerSetup::SamplerSetup(const SamplerSettings& settings, std::uint32_t samplesPerPixel,
                           std::uint64_t seed, int xResolution, int yResolution)
    : kind_(settings.kind),
      randomization_(settings.randomization),
      spp_(std::max(1u, samplesPerPixel)),
      seed_(seed),
      jitter_(settings.jitter) {
  const std::uint32_t resolution = std::uint32_t(std::max({xResolution, yResolution, 1}));
  switch (kind_) {
    case SamplerKind::Stratified:
      xSamples_ = settings.xSamples;
      ySamples_ = settings.ySamples;
      if (std::uint32_t(xSamples_ * ySamples_) != spp_) {  // --spp: the squarest factorisation
        ySamples_ = int(std::sqrt(double(spp_)));
        while (spp_ % std::uint32_t(ySamples_)) --ySamples_;
        xSamples_ = int(spp_) / ySamples_;
      }
      break;
    case SamplerKind::ZSobol:
      log2Spp_ = ceilLog2(spp_);
      mortonBits_ = 2 * ceilLog2(resolution) + log2Spp_;
      seedHash_ = mixBits(seed_ ^ 0x2545f4914f6cdd1dull);
      {
        // Filled from the functions that read them, which compute what is not yet tabulated.
        std::vector<std::uint32_t> indexSeeds;
        std::vector<std::uint64_t> valueBits;
        for (std::uint64_t d = 0; d < kZSobolTabulatedDimensions; ++d) {
          indexSeeds.push_back(zSobolIndexSeed(d));
          valueBits.push_back(zSobolValueBits(d));
        }
        zSobolIndexSeeds_ = std::move(indexSeeds);
        zSobolValueBits_ = std::move(valueBits);
      }
      break;
    case SamplerKind::Sobol:
      log2Scale_ = std::min(ceilLog2(resolution), kMaxLog2Scale);  // larger films repeat it
      break;
    case SamplerKind::Halton: {
      for (int i = 0; i < 2; ++i) {
        const std::uint64_t base = i == 0 ? 2 : 3;
        const int extent = std::min(i == 0 ? xResolution : yResolution, 128);
        while (haltonScale_[i] < std::uint64_t(extent)) {
          haltonScale_[i] *= base;
          ++haltonExponent_[i];
        }
      }
      haltonInverse_[0] = multiplicativeInverse(haltonScale_[1], haltonScale_[0]);
      haltonInverse_[1] = multiplicativeInverse(haltonScale_[0], haltonScale_[1]);
      if (randomization_ != Randomization::PermuteDigits) break;
      for (int d = 0; d < kHaltonDimensions; ++d) {
        permutationOffset_.push_back(std::uint32_t(digitPermutations_.size()));
        const std::uint32_t base = kPrimes[std::size_t(d)];
        for (int digit = 0; digit < haltonDigits(base); ++digit) {
          const std::uint32_t hash = std::uint32_t(hashValues(seed_, std::uint64_t(d), digit, 1));
          for (std::uint32_t v = 0; v < base; ++v)
            digitPermutations_.push_back(std::uint16_t(permutationElement(v, base, hash)));
        }
      }
      break;
    }
    default:
      break;
  }
}

inline std::uint32_t SamplerSetup::zSobolIndexSeed(std::uint64_t dimension) const {
  return dimension < zSobolIndexSeeds_.size()
             ? zSobolIndexSeeds_[dimension]
             : std::uint32_t(mixBits(seedHash_ ^ (dimension << 32)));
}

inline std::uint64_t SamplerSetup::zSobolValueBits(std::uint64_t dimension) const {
  return dimension < zSobolValueBits_.size() ? zSobolValueBits_[dimension]
                                             : mixBits(seedHash_ ^ dimension);
}

void PixelSampler::startPixelSample(int x, int y, std::uint32_t sampleIndex) {
  index_ = sampleIndex;
  dimension_ = 0;
  switch (setup_.kind_) {
    case SamplerKind::ZSobol: {
      globalIndex_ =
          (mortonCode(std::uint32_t(x), std::uint32_t(y)) << setup_.log2Spp_) | sampleIndex;
      const int bits = setup_.mortonBits_;
      reversedIndex_ =
          bits > 0 && bits <= 32 ? reverseBits32(std::uint32_t(globalIndex_ << (32 - bits))) : 0;
      break;
    }
    case SamplerKind::Sobol:
      globalIndex_ = sobolPixelIndex(setup_.log2Scale_, sampleIndex,
                                     std::uint32_t(x) & ((1u << setup_.log2Scale_) - 1),
                                     std::uint32_t(y) & ((1u << setup_.log2Scale_) - 1));
      break;
    case SamplerKind::Halton: {
      const std::uint64_t stride = setup_.haltonScale_[0] * setup_.haltonScale_[1];
      const std::uint64_t px = std::uint64_t(x % 128), py = std::uint64_t(y % 128);
      const std::uint64_t r0 = inverseRadicalInverse(px, 2, setup_.haltonExponent_[0]);
      const std::uint64_t r1 = inverseRadicalInverse(py, 3, setup_.haltonExponent_[1]);
      globalIndex_ = (r0 * setup_.haltonScale_[1] * setup_.haltonInverse_[0] +
                      r1 * setup_.haltonScale_[0] * setup_.haltonInverse_[1]) %
                         stride +
                     std::uint64_t(sampleIndex) * stride;
      break;
    }
    default:  // the samplers that hash the pixel and the sample index
      pixelHash_ = hashValues(std::uint32_t(x), std::uint32_t(y), setup_.seed_, 0);
      indexHash_ = mixBits(sampleIndex + 0x632be59bd9b4e019ull);
      break;
  }
}

float PixelSampler::jitter(std::uint64_t dimension) const {
  return bitsToFloat(std::uint32_t(mixBits(dimensionHash(dimension) ^ indexHash_) >> 32));
}

// The sample's index in a per-pixel, per-dimension shuffle of the pixel's samples.
std::uint32_t PixelSampler::paddedIndex(std::uint64_t hash) const {
  return permutationElement(index_, setup_.spp_, std::uint32_t(hash));
}

// zsobol: the Morton index of (pixel, sample) under a nested uniform scramble keyed by the
// dimension, so that the pixels of each 2^k x 2^k block share one (0,2)-point set per dimension
// and their errors are spread as blue noise (Ahmed and Wonka 2020, pbrt-v4's ZSobolSampler,
// which permutes base-4 digits where molten flips bits: measured equal, at a fifth of the cost).
inline std::uint64_t PixelSampler::zSobolIndex(std::uint64_t dimension) const {
  const int bits = setup_.mortonBits_;
  const std::uint32_t seed = setup_.zSobolIndexSeed(dimension);
  // nestedUniformScramble, its first bit reversal done once a pixel sample.
  if (bits > 0 && bits <= 32)
    return reverseBits32(laineKarrasPermutation(reversedIndex_, seed)) >> (32 - bits);
  return nestedUniformScramble(globalIndex_, bits, seed);
}

inline float PixelSampler::sobolDimension(std::uint64_t index, int dimension,
                                          std::uint32_t seed) const {
  if (dimension <= 1 && setup_.randomization_ == Randomization::FastOwen)
    return bitsToFloat(scrambledSobol01(index, dimension, seed));
  return scrambledSobol(index, dimension, seed, setup_.randomization_);
}

// Radical inverse of the sequence index in base prime(dimension), its digits randomized.
float PixelSampler::haltonDimension(int dimension) const {
  const std::uint64_t base = kPrimes[std::size_t(dimension)];
  std::uint64_t a = globalIndex_, reversed = 0, scale = 1;
  const int digits = haltonDigits(base);
  const std::uint16_t* permutation =
      setup_.randomization_ == Randomization::PermuteDigits
          ? &setup_.digitPermutations_[setup_.permutationOffset_[std::size_t(dimension)]]
          : nullptr;
  for (int i = 0; i < digits; ++i) {
    const std::uint64_t next = a / base, digit = a - next * base;
    std::uint64_t value = digit;
    if (permutation) {
      value = permutation[std::size_t(i) * base + digit];
    } else if (setup_.randomization_ == Randomization::Owen) {  // keyed by the digits below
      const std::uint64_t lower = globalIndex_ % scale;
      value = permutationElement(std::uint32_t(digit), std::uint32_t(base),
                                 std::uint32_t(hashValues(setup_.seed_, std::uint64_t(dimension),
                                                          std::uint64_t(i), lower)));
    }
    reversed = reversed * base + value;
    scale *= base;
    a = next;
  }
  return std::min(float(double(reversed) / double(scale)), kOneMinusEpsilon);
}

// The next `count` dimensions of a sequence with a limited number of them; past the end they
// wrap around to dimension 2, the first after the pixel position.
int PixelSampler::wrappedDimension(int count) {
  const int limit = setup_.kind_ == SamplerKind::Halton ? kHaltonDimensions : kSobolDimensions;
  if (dimension_ + std::uint64_t(count) > std::uint64_t(limit)) dimension_ = 2;
  const int d = int(dimension_);
  dimension_ += std::uint64_t(count);
  return d;
}

Vec2f PixelSampler::getPixel2D() {
  if (setup_.kind_ == SamplerKind::Halton) {
    dimension_ = 2;
    const std::uint64_t h = globalIndex_;
    // The first two coordinates of the sequence, less the digits that name the pixel.
    float u[2];
    for (int i = 0; i < 2; ++i) {
      const std::uint64_t base = i == 0 ? 2 : 3;
      std::uint64_t a = i == 0 ? h >> setup_.haltonExponent_[0] : h / setup_.haltonScale_[1];
      std::uint64_t reversed = 0, scale = 1;
      for (int k = 0; k < haltonDigits(base); ++k, a /= base, scale *= base)
        reversed = reversed * base + a % base;
      u[i] = std::min(float(double(reversed) / double(scale)), kOneMinusEpsilon);
    }
    return {u[0], u[1]};
  }
  if (setup_.kind_ == SamplerKind::Sobol) {
    dimension_ = 2;
    // Unscrambled, so that the point lies in this pixel: the bits below the pixel's m bits.
    const int m = setup_.log2Scale_;
    return {bitsToFloat(std::uint32_t(std::uint64_t(sobolBits(globalIndex_, 0)) << m)),
            bitsToFloat(std::uint32_t(std::uint64_t(sobolBits(globalIndex_, 1)) << m))};
  }
  return get2D();
}

float PixelSampler::get1D() {
  switch (setup_.kind_) {
    case SamplerKind::Independent: {
      const std::uint64_t h = dimensionHash(dimension_++);
      return bitsToFloat(std::uint32_t(mixBits(h ^ indexHash_)));
    }
    case SamplerKind::PaddedSobol: {
      const std::uint64_t h = dimensionHash(dimension_++);
      return sobolDimension(paddedIndex(h), 0, std::uint32_t(h >> 32));
    }
    case SamplerKind::ZSobol: {
      const std::uint64_t index = zSobolIndex(dimension_);
      ++dimension_;
      return sobolDimension(index, 0, std::uint32_t(setup_.zSobolValueBits(dimension_)));
    }
    case SamplerKind::Sobol: {
      const int d = wrappedDimension(1);
      return sobolDimension(globalIndex_, d,
                            std::uint32_t(hashValues(std::uint64_t(d), setup_.seed_, 0, 3)));
    }
    case SamplerKind::Halton:
      return haltonDimension(wrappedDimension(1));
    case SamplerKind::Stratified:
    case SamplerKind::PMJ02BN: {
      const std::uint64_t d = dimension_++;
      const float delta = setup_.kind_ == SamplerKind::PMJ02BN || setup_.jitter_ ? jitter(d) : 0.5f;
      return std::min((float(paddedIndex(dimensionHash(d))) + delta) / float(setup_.spp_),
                      kOneMinusEpsilon);
    }
  }
  return 0;
}

Vec2f PixelSampler::get2D() {
  switch (setup_.kind_) {
    case SamplerKind::Independent: {
      const std::uint64_t bits = mixBits(dimensionHash(dimension_) ^ indexHash_);
      dimension_ += 2;
      return {bitsToFloat(std::uint32_t(bits)), bitsToFloat(std::uint32_t(bits >> 32))};
    }
    case SamplerKind::PaddedSobol:
    case SamplerKind::PMJ02BN: {  // an Owen-scrambled (0,2)-sequence, shuffled per dimension
      const std::uint64_t h = dimensionHash(dimension_);
      dimension_ += 2;
      const std::uint32_t i = paddedIndex(h);
      const std::uint64_t h2 = mixBits(h);
      return {sobolDimension(i, 0, std::uint32_t(h2)),
              sobolDimension(i, 1, std::uint32_t(h2 >> 32))};
    }
    case SamplerKind::ZSobol: {
      const std::uint64_t index = zSobolIndex(dimension_);
      dimension_ += 2;
      const std::uint64_t bits = setup_.zSobolValueBits(dimension_);
      return {sobolDimension(index, 0, std::uint32_t(bits)),
              sobolDimension(index, 1, std::uint32_t(bits >> 32))};
    }
    case SamplerKind::Sobol: {
      const int d = wrappedDimension(2);
      return {sobolDimension(globalIndex_, d,
                             std::uint32_t(hashValues(std::uint64_t(d), setup_.seed_, 0, 3))),
              sobolDimension(globalIndex_, d + 1,
                             std::uint32_t(hashValues(std::uint64_t(d + 1), setup_.seed_, 0, 3)))};
    }
    case SamplerKind::Halton: {
      const int d = wrappedDimension(2);
      return {haltonDimension(d), haltonDimension(d + 1)};
    }
    case SamplerKind::Stratified: {
      const std::uint64_t d = dimension_;
      dimension_ += 2;
      const std::uint32_t stratum = paddedIndex(dimensionHash(d));
      const float dx = setup_.jitter_ ? jitter(d) : 0.5f,
                  dy = setup_.jitter_ ? jitter(d + 1) : 0.5f;
      return {std::min(
                  (float(stratum % std::uint32_t(setup_.xSamples_)) + dx) / float(setup_.xSamples_),
                  kOneMinusEpsilon),
              std::min(
                  (float(stratum / std::uint32_t(setup_.xSamples_)) + dy) / float(setup_.ySamples_),
                  kOneMinusEpsilon)};
    }
  }
  return {};
}

}  // namespace molten::render
