#pragma once
// Per-sample random numbers, derived only from (pixel, sample index, dimension, seed): the image
// does not depend on the thread count, the tile order or how the sample range is split.

#include <bit>
#include <cstdint>
#include <string>
#include <vector>

#include "geometry.h"

namespace molten::render {

inline std::uint64_t mixBits(std::uint64_t v) {
  v ^= v >> 31;
  v *= 0x7fb5d329728ea185ull;
  v ^= v >> 27;
  v *= 0x81dadef4bc2dd44dull;
  v ^= v >> 33;
  return v;
}

inline std::uint64_t hashValues(std::uint64_t a, std::uint64_t b, std::uint64_t c,
                                std::uint64_t d) {
  return mixBits(a ^ mixBits(b ^ mixBits(c ^ mixBits(d + 0x9e3779b97f4a7c15ull))));
}

// The bits of two floats as one word, to hash points and directions.
inline std::uint64_t floatPairBits(float a, float b) {
  return (std::uint64_t(std::bit_cast<std::uint32_t>(a)) << 32) | std::bit_cast<std::uint32_t>(b);
}

inline float bitsToFloat(std::uint32_t bits) {
  return std::min(float(bits) * 0x1p-32f, kOneMinusEpsilon);
}

// Kensler's hash-based permutation of [0, n): element i of the permutation selected by seed.
inline std::uint32_t permutationElement(std::uint32_t i, std::uint32_t n, std::uint32_t seed) {
  std::uint32_t w = n - 1;
  w |= w >> 1;
  w |= w >> 2;
  w |= w >> 4;
  w |= w >> 8;
  w |= w >> 16;
  do {
    i ^= seed;
    i *= 0xe170893d;
    i ^= seed >> 16;
    i ^= (i & w) >> 4;
    i ^= seed >> 8;
    i *= 0x0929eb3f;
    i ^= seed >> 23;
    i ^= (i & w) >> 1;
    i *= 1 | seed >> 27;
    i *= 0x6935fa69;
    i ^= (i & w) >> 11;
    i *= 0x74dcb303;
    i ^= (i & w) >> 2;
    i *= 0x9e501cc3;
    i ^= (i & w) >> 2;
    i *= 0xc860a3df;
    i &= w;
    i ^= i >> 5;
  } while (i >= n);
  return (n & (n - 1)) == 0 ? (i + seed) & (n - 1) : (i + seed) % n;
}

inline std::uint32_t reverseBits32(std::uint32_t v) {
  v = __builtin_bswap32(v);
  v = ((v & 0x0f0f0f0f) << 4) | ((v & 0xf0f0f0f0) >> 4);
  v = ((v & 0x33333333) << 2) | ((v & 0xcccccccc) >> 2);
  v = ((v & 0x55555555) << 1) | ((v & 0xaaaaaaaa) >> 1);
  return v;
}

// The Laine-Karras hash: a permutation of the bits in which each bit depends only on the lower
// ones, keyed by seed (on bit-reversed input it is a nested uniform scramble).
inline std::uint32_t laineKarrasPermutation(std::uint32_t v, std::uint32_t seed) {
  v ^= v * 0x3d20adea;
  v += seed;
  v *= (seed >> 16) | 1;
  v ^= v * 0x05526c56;
  v ^= v * 0x53a22864;
  return v;
}

// pbrt-v4's FastOwenScrambler.
inline std::uint32_t fastOwenScramble(std::uint32_t v, std::uint32_t seed) {
  return reverseBits32(laineKarrasPermutation(reverseBits32(v), seed));
}

// A nested uniform (Owen) scramble of the `bits`-bit number v, most significant bit first: every
// bit is flipped by a hash of the bits above it and the seed. A cheap random permutation of
// [0, 2^bits) under which numbers that share their top bits still share them.
inline std::uint64_t nestedUniformScramble(std::uint64_t v, int bits, std::uint32_t seed) {
  if (bits <= 0) return 0;
  if (bits <= 32) return fastOwenScramble(std::uint32_t(v << (32 - bits)), seed) >> (32 - bits);
  // The top 32 bits, then the rest keyed by them.
  const int low = bits - 32;
  const std::uint64_t high = v >> low;
  return (nestedUniformScramble(high, 32, seed) << low) |
         nestedUniformScramble(v & ((std::uint64_t(1) << low) - 1), low,
                               std::uint32_t(mixBits(high ^ (std::uint64_t(seed) << 32))));
}

// Sobol' dimension 1 with its 32 bits in reverse order. Its generator matrix is Pascal's
// triangle mod 2 (primitive polynomial x + 1): index bit k adds to bit i of the reversed value
// exactly when the binary digits of i are a subset of those of k (Lucas' theorem), so the
// reversed value is the GF(2) superset sum of the index bits, one masked shift per bit of k.
inline std::uint32_t sobol1Reversed(std::uint64_t index) {
  index ^= (index & 0xaaaaaaaaaaaaaaaaull) >> 1;
  index ^= (index & 0xccccccccccccccccull) >> 2;
  index ^= (index & 0xf0f0f0f0f0f0f0f0ull) >> 4;
  index ^= (index & 0xff00ff00ff00ff00ull) >> 8;
  index ^= (index & 0xffff0000ffff0000ull) >> 16;
  index ^= index >> 32;
  return std::uint32_t(index);
}

// Owen-scrambled (fastOwenScramble) first two Sobol' dimensions. Both are evaluated bit-reversed
// (dimension 0, the van der Corput sequence, is the reversed index itself), which saves the
// scramble's first bit reversal and the evaluation's last one.
inline std::uint32_t scrambledSobol01(std::uint64_t index, int dimension, std::uint32_t seed) {
  const std::uint32_t reversed = dimension == 0 ? std::uint32_t(index) : sobol1Reversed(index);
  return reverseBits32(laineKarrasPermutation(reversed, seed));
}

enum class SamplerKind { Independent, PaddedSobol, ZSobol, Halton, Sobol, Stratified, PMJ02BN };
// How a low-discrepancy sampler randomizes its points (pbrt-v4's "string randomization").
enum class Randomization { None, PermuteDigits, FastOwen, Owen };

struct SamplerSettings {
  SamplerKind kind = SamplerKind::ZSobol;  // pbrt-v4's default
  std::string name = "zsobol";
  int samplesPerPixel = 16;
  std::uint64_t seed = 0;
  Randomization randomization = Randomization::FastOwen;
  int xSamples = 4, ySamples = 4;  // stratified
  bool jitter = true;              // stratified
};

// What all pixel samples of one render share: the settings, the full sample count, the film
// resolution and the tables derived from them (Halton digit permutations). Built once a render.
class SamplerSetup {
 public:
  // `samplesPerPixel` is the full count of the render (not of a --spp-range piece), so a piece
  // reproduces the whole render's samples.
  SamplerSetup(const SamplerSettings& settings, std::uint32_t samplesPerPixel, std::uint64_t seed,
               int xResolution, int yResolution);

 private:
  friend class PixelSampler;
  SamplerKind kind_;
  Randomization randomization_;
  std::uint32_t spp_;
  std::uint64_t seed_;
  int xSamples_ = 1, ySamples_ = 1;  // stratified: xSamples_ * ySamples_ == spp_
  bool jitter_ = true;
  int log2Spp_ = 0;       // zsobol: the sample index's bits in the Morton index (rounded up)
  int mortonBits_ = 0;    // zsobol: the bits of the Morton index of (pixel, sample index)
  std::uint64_t seedHash_ = 0;  // zsobol: the seed, hashed once
  // zsobol: the hashes of the dimension that seed the scrambles of the Morton index and of the
  // Sobol' values, tabulated for the first dimensions (beyond them computed on each call).
  std::uint32_t zSobolIndexSeed(std::uint64_t dimension) const;
  std::uint64_t zSobolValueBits(std::uint64_t dimension) const;
  std::vector<std::uint32_t> zSobolIndexSeeds_;
  std::vector<std::uint64_t> zSobolValueBits_;
  int log2Scale_ = 0;     // sobol: the image is covered by 2^log2Scale_ pixels on a side
  // halton: pixel (x mod 128, y mod 128) owns the sequence's points whose first two
  // coordinates fall in it; the sequence index of its n-th point is computed by the Chinese
  // remainder theorem from these scales (2^e, 3^e) and inverses.
  std::uint64_t haltonScale_[2] = {1, 1};
  int haltonExponent_[2] = {0, 0};
  std::uint64_t haltonInverse_[2] = {0, 0};
  std::vector<std::uint16_t> digitPermutations_;  // halton "permutedigits": per dimension, digit
  std::vector<std::uint32_t> permutationOffset_;  // where each dimension's permutations start
};

// Generates the dimensions of one pixel sample in order. The first 2D sample of a pixel sample
// is its position in the pixel (getPixel2D), the rest come from get1D/get2D.
class PixelSampler {
 public:
  explicit PixelSampler(const SamplerSetup& setup) : setup_(setup) {}

  void startPixelSample(int x, int y, std::uint32_t sampleIndex);
  // The position in the pixel. For halton and sobol, whose pixels are strata of one sequence
  // over the whole image, it comes from that sequence's first two coordinates.
  Vec2f getPixel2D();
  float get1D();
  Vec2f get2D();
  // Advances past a 2D sample that is not needed (a pinhole camera's lens sample), so that the
  // dimensions after it stay the same.
  void skip2D() { dimension_ += 2; }

 private:
  std::uint64_t dimensionHash(std::uint64_t dimension) const {
    return mixBits(pixelHash_ ^ (dimension * 0x9e3779b97f4a7c15ull));
  }
  float jitter(std::uint64_t dimension) const;
  std::uint32_t paddedIndex(std::uint64_t hash) const;
  std::uint64_t zSobolIndex(std::uint64_t dimension) const;
  float sobolDimension(std::uint64_t index, int dimension, std::uint32_t seed) const;
  float haltonDimension(int dimension) const;
  int wrappedDimension(int count);

  const SamplerSetup& setup_;
  std::uint64_t pixelHash_ = 0, indexHash_ = 0;
  std::uint32_t index_ = 0;
  std::uint64_t globalIndex_ = 0;  // zsobol: Morton index; halton, sobol: index in the sequence
  std::uint32_t reversedIndex_ = 0;  // zsobol: the Morton index's bits reversed (<= 32 bits)
  std::uint64_t dimension_ = 0;
};

// The generator matrix of Sobol' dimension `dimension` (< kSobolDimensions): 64 columns, one per
// bit of the index, each the 32 most significant bits of its direction number (Joe and Kuo's
// new-joe-kuo-6.21201 numbers as Boost.Random ships them).
inline constexpr int kSobolDimensions = 1024;
const std::uint32_t* sobolMatrix(int dimension);

}  // namespace molten::render
