// Where the midpoint rule fails (issue 7, stability): the relative error of N-step midpoint line
// integrals against the exact integral, on emission fields of rising spatial frequency, from
// waves 64 voxels long down to 2 voxels (the finest a voxel grid holds) and white noise.
// scripts/stability_charts.py runs it and plots the CSV it prints on stdout:
//   field,period_voxels,steps,cells_per_segment,steps_per_cell,rel_error,max_rel_error
//   bench_midpoint_stability [--quick]

#include <openvdb/openvdb.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "molten/cli/run_tool.h"
#include "molten/grid/emission_field.h"
#include "molten/grid/vdb_io.h"

namespace molten {
namespace {

constexpr double kPi = 3.14159265358979323846;

// A box of nx × n × n voxels (voxel size 1/n) with e = 1 + 0.9·sin(2π(i + 1/4)/period) along
// x, or independent uniform values in [0.1, 1.9] when period is 0 (white noise).
openvdb::FloatGrid::Ptr waveGrid(double period, int nx, int n) {
  initializeVdb();
  auto grid = openvdb::FloatGrid::create(0.f);
  grid->setTransform(openvdb::math::Transform::createLinearTransform(1.0 / n));
  auto acc = grid->getAccessor();
  std::mt19937 rng(42);
  std::uniform_real_distribution<float> noise(0.1f, 1.9f);
  for (int i = 0; i < nx; ++i) {
    const float wave = period > 0 ? float(1 + 0.9 * std::sin(2 * kPi * (i + 0.25) / period)) : 0.f;
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) acc.setValue({i, j, k}, period > 0 ? wave : noise(rng));
  }
  return grid;
}

// Chords between two uniform points inside the box, at least a quarter of its length long.
std::vector<Segment> chords(int count, double lengthX) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> ux(0.05, lengthX - 0.05), uyz(0.05, 0.95);
  std::vector<Segment> out;
  while (int(out.size()) < count) {
    const Vec3d a(ux(rng), uyz(rng), uyz(rng)), b(ux(rng), uyz(rng), uyz(rng));
    const Vec3d d = b - a;
    if (length(d) < lengthX / 4) continue;
    out.push_back({a, normalize(d), length(d)});
  }
  return out;
}

}  // namespace
}  // namespace molten

int main(int argc, char** argv) {
  using namespace molten;
  CLI::App app{"Prints, as CSV, the relative error of midpoint line integrals against exact ones "
               "on fields of rising spatial frequency (waves of 64 down to 2 voxels, white noise).",
               "bench_midpoint_stability"};
  bool quick = false;
  app.add_flag("--quick", quick, "toy settings: a coarse grid and few chords (a smoke run)");
  return runTool(app, argc, argv, [&] {
    const int n = quick ? 8 : 32, nx = 4 * n, chordCount = quick ? 16 : 256;
    const std::vector<double> periods = {64, 16, 8, 4, 3, 2, 0};
    const int maxSteps = quick ? 256 : 4096;
    const std::vector<Segment> segments = chords(chordCount, 4.0);
    std::printf("field,period_voxels,steps,cells_per_segment,steps_per_cell,rel_error,max_rel_error\n");
    for (double period : periods) {
      const EmissionField field(waveGrid(period, nx, n));
      std::vector<double> exact;
      long long cells = 0;
      for (const Segment& s : segments) {
        LineStats stats;
        exact.push_back(field.integrate(s, {LineMethod::Exact, 1}, 0.5f, &stats).r);
        cells += stats.cells;
      }
      const double cellsPerSegment = double(cells) / double(segments.size());
      for (int steps = 1; steps <= maxSteps; steps *= 2) {
        double sum = 0, worst = 0;
        for (std::size_t i = 0; i < segments.size(); ++i) {
          const double e =
              std::fabs(field.integrate(segments[i], {LineMethod::Midpoint, steps}).r - exact[i]) /
              exact[i];
          sum += e;
          worst = std::max(worst, e);
        }
        std::printf("%s,%g,%d,%.2f,%.4f,%.6e,%.6e\n", period > 0 ? "wave" : "noise", period, steps,
                    cellsPerSegment, steps / cellsPerSegment, sum / double(segments.size()), worst);
      }
    }
  });
}
