#pragma once
// Per-sample random numbers, derived only from (pixel, sample index, dimension, seed): the image
// does not depend on the thread count, the tile order or how the sample range is split.

#include <cstdint>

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

// Owen-scrambled first two Sobol' dimensions. Dimension 0 is the van der Corput sequence (the
// bit-reversed index), so its scramble skips the two bit reversals of fastOwenScramble.
inline std::uint32_t scrambledSobol0(std::uint32_t index, std::uint32_t seed) {
  return reverseBits32(laineKarrasPermutation(index, seed));
}

// Direction numbers of dimension 1 (primitive polynomial x + 1).
struct Sobol1Directions {
  std::uint32_t v[32];
  constexpr Sobol1Directions() : v() {
    std::uint32_t d = 1u << 31;
    for (int k = 0; k < 32; ++k) {
      v[k] = d;
      d ^= d >> 1;
    }
  }
};
inline constexpr Sobol1Directions kSobol1;

inline std::uint32_t scrambledSobol1(std::uint32_t index, std::uint32_t seed) {
  std::uint32_t v = 0;
  for (int k = 0; index; index >>= 1, ++k)
    if (index & 1) v ^= kSobol1.v[k];
  return fastOwenScramble(v, seed);
}

enum class SamplerKind { Independent, PaddedSobol };

// Generates the dimensions of one pixel sample in order. `samplesPerPixel` is the full count of
// the render (not of a --spp-range piece), so a piece reproduces the whole render's samples.
class PixelSampler {
 public:
  PixelSampler(SamplerKind kind, std::uint32_t samplesPerPixel, std::uint64_t seed)
      : kind_(kind), spp_(samplesPerPixel), seed_(seed) {}

  void startPixelSample(int x, int y, std::uint32_t sampleIndex) {
    pixelHash_ = hashValues(std::uint32_t(x), std::uint32_t(y), seed_, 0);
    indexHash_ = mixBits(sampleIndex + 0x632be59bd9b4e019ull);
    index_ = sampleIndex;
    dimension_ = 0;
  }

  float get1D() {
    const std::uint64_t h = dimensionHash(dimension_++);
    if (kind_ == SamplerKind::Independent)
      return bitsToFloat(std::uint32_t(mixBits(h ^ indexHash_)));
    const std::uint32_t i = permutationElement(index_, spp_, std::uint32_t(h));
    return bitsToFloat(scrambledSobol0(i, std::uint32_t(h >> 32)));
  }

  // Advances past a 2D sample that is not needed (a pinhole camera's lens sample), so that the
  // dimensions after it stay the same.
  void skip2D() { dimension_ += 2; }

  Vec2f get2D() {
    const std::uint64_t h = dimensionHash(dimension_);
    dimension_ += 2;
    if (kind_ == SamplerKind::Independent) {
      const std::uint64_t bits = mixBits(h ^ indexHash_);
      return {bitsToFloat(std::uint32_t(bits)), bitsToFloat(std::uint32_t(bits >> 32))};
    }
    const std::uint32_t i = permutationElement(index_, spp_, std::uint32_t(h));
    const std::uint64_t h2 = mixBits(h);
    return {bitsToFloat(scrambledSobol0(i, std::uint32_t(h2))),
            bitsToFloat(scrambledSobol1(i, std::uint32_t(h2 >> 32)))};
  }

 private:
  SamplerKind kind_;
  std::uint32_t spp_;
  std::uint64_t seed_;
  std::uint64_t dimensionHash(std::uint64_t dimension) const {
    return mixBits(pixelHash_ ^ (dimension * 0x9e3779b97f4a7c15ull));
  }
  std::uint64_t pixelHash_ = 0, indexHash_ = 0;
  std::uint32_t index_ = 0;
  std::uint64_t dimension_ = 0;
};

}  // namespace molten::render
