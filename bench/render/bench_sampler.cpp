// The cost of the pixel samplers: one pixel sample drawn as a 5-bounce path draws it (the pixel
// position, a skipped lens sample, then per bounce light 1D + 2D, BSDF 1D + 2D and roulette 1D:
// 39 dimensions), on the Cornell box's 1080x1080 film at 16 spp. Reported per dimension.
//   molten-bench-sampler [--benchmark_filter=...]

#include <benchmark/benchmark.h>

#include "sampler.h"

using namespace molten::render;

namespace {

constexpr int kResolution = 1080, kSpp = 16, kBounces = 5;
constexpr int kDimensions = 4 + kBounces * 7;

void samplePaths(benchmark::State& state, SamplerKind kind, Randomization randomization) {
  SamplerSettings settings;
  settings.kind = kind;
  settings.randomization = randomization;
  const SamplerSetup setup(settings, kSpp, 0, kResolution, kResolution);
  PixelSampler sampler(setup);
  int x = 0, y = 0, index = 0;
  float sum = 0;
  for (auto _ : state) {
    sampler.startPixelSample(x, y, std::uint32_t(index));
    const Vec2f p = sampler.getPixel2D();
    sum += p.x + p.y;
    sampler.skip2D();
    for (int b = 0; b < kBounces; ++b) {
      const Vec2f light = sampler.get2D(), bsdf = sampler.get2D();
      sum +=
          sampler.get1D() + light.x + light.y + sampler.get1D() + bsdf.x + bsdf.y + sampler.get1D();
    }
    if (++index == kSpp) {
      index = 0;
      if (++x == kResolution) x = 0, y = (y + 1) % kResolution;
    }
  }
  benchmark::DoNotOptimize(sum);
  state.SetItemsProcessed(state.iterations() * kDimensions);
  state.counters["ns_per_dimension"] =
      benchmark::Counter(double(state.iterations()) * kDimensions,
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

BENCHMARK_CAPTURE(samplePaths, independent, SamplerKind::Independent, Randomization::None);
BENCHMARK_CAPTURE(samplePaths, paddedsobol, SamplerKind::PaddedSobol, Randomization::FastOwen);
BENCHMARK_CAPTURE(samplePaths, paddedsobol_owen, SamplerKind::PaddedSobol, Randomization::Owen);
BENCHMARK_CAPTURE(samplePaths, zsobol, SamplerKind::ZSobol, Randomization::FastOwen);
BENCHMARK_CAPTURE(samplePaths, sobol, SamplerKind::Sobol, Randomization::FastOwen);
BENCHMARK_CAPTURE(samplePaths, halton, SamplerKind::Halton, Randomization::PermuteDigits);
BENCHMARK_CAPTURE(samplePaths, stratified, SamplerKind::Stratified, Randomization::None);
BENCHMARK_CAPTURE(samplePaths, pmj02bn, SamplerKind::PMJ02BN, Randomization::None);

}  // namespace

BENCHMARK_MAIN();
