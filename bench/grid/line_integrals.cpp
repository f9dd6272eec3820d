// Line integrals through a unit sphere of emission: ns per segment, dual cells per segment, and
// the error against the exact integral, for midpoint and stratified with N steps and for exact.
// scripts/line_integrals_chart.py runs it and plots error versus time (docs/BENCHMARKS.md).
//
// Own flags (besides Google Benchmark's): --quick (coarse voxels, few chords: a smoke run),
// --chords=K, --seeds=S (stratified repetitions per chord for bias and standard deviation).

#include <benchmark/benchmark.h>
#include <openvdb/openvdb.h>
#include <openvdb/tools/Interpolation.h>

#include <array>
#include <cmath>
#include <cstring>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "molten/grid/emission_field.h"
#include "molten/grid/vdb_io.h"

namespace molten {
namespace {

struct Options {
  bool quick = false;
  int chords = 256;
  int seeds = 64;
  std::vector<int> voxelsPerUnit{64, 128};
  std::vector<int> steps{1, 2, 4, 8, 16, 32, 64, 128, 256};
};

// Emission inside the unit sphere: "smooth" (a few low-frequency waves) or "noise" (independent
// uniform values per voxel, the worst case for point sampling).
openvdb::FloatGrid::Ptr sphereGrid(const std::string& kind, int voxelsPerUnit) {
  initializeVdb();
  const double h = 1.0 / voxelsPerUnit;
  auto grid = openvdb::FloatGrid::create(0.f);
  grid->setTransform(openvdb::math::Transform::createLinearTransform(h));
  auto acc = grid->getAccessor();
  std::mt19937 rng(42);
  std::uniform_real_distribution<float> uniform(0.f, 1.f);
  const int n = voxelsPerUnit;
  for (int i = -n; i <= n; ++i)
    for (int j = -n; j <= n; ++j)
      for (int k = -n; k <= n; ++k) {
        const double x = i * h, y = j * h, z = k * h;
        if (x * x + y * y + z * z > 1) continue;
        const float v = kind == "noise"
                            ? uniform(rng)
                            : float(1 + 0.5 * std::sin(3 * x + 1) * std::cos(2 * y) + 0.3 * z * z);
        acc.setValue({i, j, k}, v);
      }
  return grid;
}

// Chords between two uniform points on the sphere (radius 0.999, inside the stored voxels).
std::vector<Segment> chords(int count) {
  std::mt19937 rng(7);
  std::normal_distribution<double> normal;
  auto onSphere = [&] {
    const Vec3d p(normal(rng), normal(rng), normal(rng));
    return normalize(p) * 0.999;
  };
  std::vector<Segment> out;
  while (int(out.size()) < count) {
    const Vec3d a = onSphere(), b = onSphere();
    const Vec3d d = b - a;
    if (length(d) < 0.05) continue;
    out.push_back({a, normalize(d), length(d)});
  }
  return out;
}

struct Scene {
  std::unique_ptr<EmissionField> field;
  openvdb::FloatGrid::Ptr grid;
  std::vector<Segment> segments;
  std::vector<double> exact;  // per segment
  double cellsPerSegment = 0;
  double exactVsFineMidpoint = 0;  // mean relative difference to 65536-step midpoint
};

Scene& scene(const std::string& kind, int voxelsPerUnit, const Options& opt) {
  static std::map<std::string, Scene> scenes;
  Scene& s = scenes[kind + std::to_string(voxelsPerUnit)];
  if (s.field) return s;
  s.grid = sphereGrid(kind, voxelsPerUnit);
  s.field = std::make_unique<EmissionField>(s.grid);
  s.segments = chords(opt.chords);
  const LineIntegrator exact{LineMethod::Exact, 1}, fine{LineMethod::Midpoint, 65536};
  long long cells = 0;
  for (const Segment& seg : s.segments) {
    LineStats stats;
    s.exact.push_back(s.field->integrate(seg, exact, 0.5f, &stats).r);
    cells += stats.cells;
    s.exactVsFineMidpoint += std::fabs(s.field->integrate(seg, fine).r - s.exact.back()) / s.exact.back();
  }
  s.cellsPerSegment = double(cells) / s.segments.size();
  s.exactVsFineMidpoint /= s.segments.size();
  return s;
}

std::array<double, 4> errors(Scene& s, const LineIntegrator& li, const Options& opt);

void runIntegral(benchmark::State& state, const std::string& kind, int voxelsPerUnit,
                 LineIntegrator li, const Options& opt) {
  Scene& s = scene(kind, voxelsPerUnit, opt);
  const size_t n = s.segments.size();
  static std::map<std::string, std::array<double, 4>> measured;  // benchmarks rerun; measure once
  const std::string key = kind + std::to_string(voxelsPerUnit) + std::string(lineMethodName(li.method)) +
                          std::to_string(li.steps);
  auto found = measured.find(key);
  if (found == measured.end()) found = measured.emplace(key, errors(s, li, opt)).first;
  const std::array<double, 4>& m = found->second;
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> uniform(0.f, 1.f);
  std::vector<float> jitter(n);
  for (float& u : jitter) u = uniform(rng);
  size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(s.field->integrate(s.segments[i], li, jitter[i]));
    if (++i == n) i = 0;
  }
  state.counters["cells_per_segment"] = s.cellsPerSegment;
  state.counters["rel_error"] = m[0];
  state.counters["stratified_bias"] = m[1];
  state.counters["stratified_bias_stderr"] = m[2];
  state.counters["stratified_std"] = m[3];
}

// Errors, measured outside the timed loop (relative to the exact value, averaged over chords):
//   [0] mean |E − exact|/exact (exact itself: against a 65536-step midpoint);
//   [1] stratified's pooled bias Σ(mean − exact)/Σ exact over all chords × seeds (signed),
//   [2] its standard error (so [1]/[2] is a z-score: unbiased means |z| ≲ 3),
//   [3] stratified's standard deviation per segment, mean over chords of sd/exact.
std::array<double, 4> errors(Scene& s, const LineIntegrator& li, const Options& opt) {
  const size_t n = s.segments.size();
  double error = 0, biasSum = 0, truthSum = 0, varianceOfMean = 0, deviation = 0;
  std::mt19937 rng(1000 * li.steps + int(li.method));  // independent numbers for every N
  std::uniform_real_distribution<float> uniform(0.f, 1.f);
  for (size_t i = 0; i < n; ++i) {
    const double truth = s.exact[i];
    truthSum += truth;
    if (li.method != LineMethod::Stratified) {
      error += std::fabs(s.field->integrate(s.segments[i], li).r - truth) / truth;
      continue;
    }
    double sum = 0, sum2 = 0;
    for (int k = 0; k < opt.seeds; ++k) {
      const double e = s.field->integrate(s.segments[i], li, uniform(rng)).r;
      sum += e, sum2 += e * e;
    }
    const double mean = sum / opt.seeds;
    const double variance = std::max(0.0, (sum2 - sum * mean) / (opt.seeds - 1));
    biasSum += mean - truth;
    varianceOfMean += variance / opt.seeds;
    deviation += std::sqrt(variance) / truth;
  }
  if (li.method == LineMethod::Exact) error = s.exactVsFineMidpoint * n;
  return {error / n, biasSum / truthSum, std::sqrt(varianceOfMean) / truthSum, deviation / n};
}

// Exact on one chord again and again: its leaves stay in cache, which separates the walk's own
// cost from the memory latency of the random chords above.
void runExactOneChord(benchmark::State& state, const std::string& kind, int voxelsPerUnit,
                      const Options& opt) {
  Scene& s = scene(kind, voxelsPerUnit, opt);
  const Segment chord{{-0.6, -0.5, -0.4}, normalize(Vec3d(1, 0.8, 0.7)), 1.5};
  LineStats stats;
  s.field->integrate(chord, {LineMethod::Exact, 1}, 0.5f, &stats);
  for (auto _ : state) benchmark::DoNotOptimize(s.field->integrate(chord, {LineMethod::Exact, 1}));
  state.counters["cells_per_segment"] = double(stats.cells);
}

// OpenVDB's own trilinear BoxSampler per midpoint sample, the cost the issue measured first.
void runBoxSamplerMidpoint(benchmark::State& state, const std::string& kind, int voxelsPerUnit,
                           int steps, const Options& opt) {
  Scene& s = scene(kind, voxelsPerUnit, opt);
  openvdb::tools::GridSampler<openvdb::FloatGrid::ConstAccessor, openvdb::tools::BoxSampler> sampler(
      s.grid->getConstAccessor(), s.grid->transform());
  size_t i = 0;
  for (auto _ : state) {
    const Segment& seg = s.segments[i];
    const double dt = seg.length / steps;
    double sum = 0;
    for (int k = 0; k < steps; ++k) {
      const Vec3d p = seg.origin + seg.direction * ((k + 0.5) * dt);
      sum += sampler.wsSample(openvdb::Vec3d(p.x, p.y, p.z));
    }
    benchmark::DoNotOptimize(sum * dt);
    if (++i == s.segments.size()) i = 0;
  }
  state.counters["cells_per_segment"] = s.cellsPerSegment;
}

}  // namespace
}  // namespace molten

int main(int argc, char** argv) {
  using namespace molten;
  static Options opt;
  std::vector<char*> rest;
  for (int i = 0; i < argc; ++i) {
    if (std::strcmp(argv[i], "--quick") == 0) {
      opt.quick = true;
      opt.chords = 32;
      opt.seeds = 16;
      opt.voxelsPerUnit = {16, 32};
      opt.steps = {1, 4, 16, 64};
    } else if (std::strncmp(argv[i], "--chords=", 9) == 0) {
      opt.chords = std::max(1, std::atoi(argv[i] + 9));
    } else if (std::strncmp(argv[i], "--seeds=", 8) == 0) {
      opt.seeds = std::max(2, std::atoi(argv[i] + 8));
    } else {
      rest.push_back(argv[i]);
    }
  }
  for (const char* kind : {"smooth", "noise"}) {
    for (int v : opt.voxelsPerUnit) {
      const std::string prefix = std::string("line/") + kind + "/" + std::to_string(v) + "/";
      benchmark::RegisterBenchmark((prefix + "exact").c_str(), runIntegral, std::string(kind), v,
                                   LineIntegrator{LineMethod::Exact, 1}, opt);
      for (int n : opt.steps) {
        for (LineMethod m : {LineMethod::Midpoint, LineMethod::Stratified}) {
          benchmark::RegisterBenchmark((prefix + std::string(lineMethodName(m)) + "/" + std::to_string(n)).c_str(),
                                       runIntegral, std::string(kind), v, LineIntegrator{m, n}, opt);
        }
      }
      benchmark::RegisterBenchmark((prefix + "exact_one_chord").c_str(), runExactOneChord,
                                   std::string(kind), v, opt);
      benchmark::RegisterBenchmark((prefix + "boxsampler_midpoint/64").c_str(), runBoxSamplerMidpoint,
                                   std::string(kind), v, 64, opt);
    }
  }
  int count = int(rest.size());
  benchmark::Initialize(&count, rest.data());
  if (benchmark::ReportUnrecognizedArguments(count, rest.data())) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
