// Light sampler costs on a 120K-face emitting sphere mesh (one light per face, as a VolumeLight
// has): building the bvh sampler, and one sample() plus one pmf() of the sampled light (what a
// path vertex with MIS spends) for bvh, power and uniform. Reference points lie around the
// sphere on a floor-like surface with normals.
//   molten-bench-light-sampler [--benchmark_filter=...]

#include <benchmark/benchmark.h>

#include <random>

#include "light_bvh.h"
#include "scene_data.h"
#include "test_scenes.h"

using namespace molten::render;
using molten::Vec3f;

namespace {

const SceneData& scene() {
  // 2 · 244 · 245 = 119,560 faces.
  static const auto data = parseScene(
      "Camera \"perspective\"\nWorldBegin\nAreaLightSource \"diffuse\" \"rgb L\" [1 0.5 0.2]\n" +
          test::sphereMesh(0, 1, 0, 1, 246, 244),
      "bench.pbrt", ".", false, [](const std::string&) {}, true);
  return *data;
}

std::vector<const Light*> lights() {
  std::vector<const Light*> out;
  for (const auto& light : scene().lights) out.push_back(light.get());
  return out;
}

std::vector<LightSampleContext> referencePoints() {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> x(-4, 4), unit(0, 1);
  std::vector<LightSampleContext> points;
  for (int i = 0; i < 4096; ++i) points.push_back({{x(rng), 0, x(rng)}, {0, 1, 0}});
  return points;
}

void BM_BuildBvh(benchmark::State& state) {
  const std::vector<const Light*> all = lights();
  std::size_t bytes = 0;
  for (auto _ : state) {
    BvhLightSampler sampler(all);
    bytes = sampler.memoryBytes();
    benchmark::DoNotOptimize(bytes);
  }
  state.counters["lights"] = double(all.size());
  state.counters["MiB"] = double(bytes) / (1 << 20);
}
BENCHMARK(BM_BuildBvh)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime()->UseRealTime();

void BM_SampleAndPmf(benchmark::State& state, const std::string& name) {
  const std::vector<const Light*> all = lights();
  const auto sampler = createLightSampler(name, all, {});
  const std::vector<LightSampleContext> points = referencePoints();
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> unit(0, 1);
  std::size_t i = 0;
  for (auto _ : state) {
    const LightSampleContext& ctx = points[i++ % points.size()];
    const auto s = sampler->sample(ctx, unit(rng));
    float p = s ? sampler->pmf(ctx, *s->light) : 0;
    benchmark::DoNotOptimize(p);
  }
  state.SetItemsProcessed(std::int64_t(state.iterations()));
}
BENCHMARK_CAPTURE(BM_SampleAndPmf, bvh, std::string("bvh"));
BENCHMARK_CAPTURE(BM_SampleAndPmf, power, std::string("power"));
BENCHMARK_CAPTURE(BM_SampleAndPmf, uniform, std::string("uniform"));

}  // namespace

BENCHMARK_MAIN();
