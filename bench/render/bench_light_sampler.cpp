// Light sampler costs on a 120K-face emitting sphere mesh (one light per face, as a VolumeLight
// has): building the bvh sampler, and one sample() plus one pmf() of the sampled light (what a
// path vertex with MIS spends) for bvh, power and uniform. Reference points lie around the
// sphere on a floor-like surface with normals. BM_LightSample: one whole light sample of
// next-event estimation (selection, pmf, point on the face, shadow ray, the light's radiance)
// for the same mesh as a diffuse area light and as a VolumeLight (smooth glass, uniform emission).
//   molten-bench-light-sampler [--benchmark_filter=...]

#include <benchmark/benchmark.h>
#include <openvdb/openvdb.h>

#include <filesystem>
#include <random>

#include "accel.h"
#include "light_bvh.h"
#include "molten/grid/vdb_io.h"
#include "scene_data.h"
#include "test_scenes.h"

using namespace molten::render;
using molten::Rgb;
using molten::Vec3f;

namespace {

// Without the progress bar of the power estimate.
SceneLoadOptions quietLoad() {
  SceneLoadOptions options;
  options.quiet = true;
  return options;
}

const SceneData& scene() {
  // 2 · 244 · 245 = 119,560 faces.
  static const auto data = loadScene(
      "Camera \"perspective\"\nWorldBegin\nAreaLightSource \"diffuse\" \"rgb L\" [1 0.5 0.2]\n" +
          test::sphereMesh(0, 1, 0, 1, 246, 244),
      "bench.pbrt", ".", quietLoad());
  return *data;
}

// The sphere as a VolumeLight: a uniform emission grid over its bounds, written beside the
// benchmark's working directory.
const SceneData& volumeScene() {
  static const auto data = [] {
    const std::filesystem::path dir = std::filesystem::temp_directory_path() / "molten-bench-ls";
    std::filesystem::create_directories(dir);
    openvdb::initialize();
    auto grid = openvdb::FloatGrid::create(0.f);
    grid->setName("emission");
    grid->setTransform(openvdb::math::Transform::createLinearTransform(0.05));
    grid->fill(openvdb::CoordBBox(openvdb::Coord(-21, -1, -21), openvdb::Coord(21, 41, 21)), 1.f);
    molten::writeGrids(dir / "glow.vdb", {grid});
    return loadScene("Camera \"perspective\"\nWorldBegin\nMaterial \"dielectric\"\n"
                     "AreaLightSource \"volume\" \"string filename\" \"glow.vdb\" \"rgb L\" [1 0.5 0.2]\n" +
                         test::sphereMesh(0, 1, 0, 1, 246, 244),
                     "bench.pbrt", dir, quietLoad());
  }();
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
  std::size_t bytes = 0, nodes = 0;
  for (auto _ : state) {
    BvhLightSampler sampler(all);
    bytes = sampler.memoryBytes();
    nodes = sampler.nodeCount();
    benchmark::DoNotOptimize(bytes);
  }
  state.counters["lights"] = double(all.size());
  state.counters["nodes"] = double(nodes);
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

// What PathIntegrator::sampleLd spends on the light side at a floor point (its BSDF aside).
void BM_LightSample(benchmark::State& state, const SceneData& (*make)()) {
  const SceneData& data = make();
  const std::vector<LightSampleContext> points = referencePoints();
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> unit(0, 1);
  std::size_t i = 0, unoccluded = 0;
  for (auto _ : state) {
    const LightSampleContext& ctx = points[i++ % points.size()];
    const auto sampled = data.lightSampler->sample(ctx, unit(rng));
    if (!sampled) continue;
    const float pmf = data.lightSampler->pmf(ctx, *sampled->light);
    const auto ls = sampled->light->sampleLi(ctx, {unit(rng), unit(rng)});
    if (!ls || ls->pdf == 0) continue;
    const Vec3f origin = ctx.p + ctx.n * 1e-4f;
    if (data.accel->occluded(origin, ls->pLight - origin, 1 - 1e-4f)) continue;
    ++unoccluded;
    const Rgb L = sampled->light->Li(*ls, unit(rng));
    benchmark::DoNotOptimize(L.r * pmf);
  }
  state.SetItemsProcessed(std::int64_t(state.iterations()));
  state.counters["unoccluded"] = double(unoccluded) / double(state.iterations());
}
BENCHMARK_CAPTURE(BM_LightSample, diffuse, &scene);
BENCHMARK_CAPTURE(BM_LightSample, volume, &volumeScene);

}  // namespace

BENCHMARK_MAIN();
