#include "csv_lattice.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

namespace molten::csv {

namespace {

struct AxisLattice {
  double origin = 0;
  double spacing = std::numeric_limits<double>::infinity();  // infinite: one distinct value
};

bool onLattice(double v, double anchor, double spacing, double tolerance) {
  const double u = (v - anchor) / spacing;
  return std::abs(u - std::nearbyint(u)) <= tolerance;
}

// `values` sorted and distinct. Gaps within `tolerance` (relative) of each other are one gap
// printed with rounding noise; the largest such group wins, the smaller gap on a tie.
AxisLattice inferAxis(const std::vector<double>& values, double tolerance) {
  AxisLattice axis{values.front()};
  const double range = values.back() - values.front();
  struct Gap {
    double size;
    std::size_t lower;  // index of the value below the gap
  };
  std::vector<Gap> gaps;
  for (std::size_t i = 1; i < values.size(); ++i) {
    const double d = values[i] - values[i - 1];
    if (d > 1e-9 * range) gaps.push_back({d, i - 1});  // closer: one coordinate printed twice
  }
  if (gaps.empty()) return axis;
  std::sort(gaps.begin(), gaps.end(), [](const Gap& a, const Gap& b) { return a.size < b.size; });
  std::size_t bestFirst = 0, bestCount = 0;
  for (std::size_t first = 0, last = 0; first < gaps.size(); ++first) {
    last = std::max(last, first);
    while (last < gaps.size() && gaps[last].size <= gaps[first].size * (1 + tolerance)) ++last;
    if (last - first > bestCount) bestFirst = first, bestCount = last - first;
  }
  double sum = 0;
  for (std::size_t g = bestFirst; g < bestFirst + bestCount; ++g) sum += gaps[g].size;
  const double gap = sum / double(bestCount);
  const double anchor = values[gaps[bestFirst].lower];
  const auto isOn = [&](double v) { return onLattice(v, anchor, gap, tolerance); };
  axis.origin = *std::find_if(values.begin(), values.end(), isOn);
  // The span between the outermost values on the lattice, divided by its steps, has the rounding
  // noise of two printed numbers rather than of every gap.
  const double last = *std::find_if(values.rbegin(), values.rend(), isOn);
  axis.spacing = (last - axis.origin) / std::nearbyint((last - axis.origin) / gap);
  return axis;
}

}  // namespace

InferredLattice inferLattice(const DistinctCoordinates& seen, const CsvImportOptions& opt) {
  InferredLattice out;
  Lattice& lattice = out.lattice;
  std::array<AxisLattice, 3> axes;
  std::array<double, 3> extent{};
  double finest = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    std::vector<double> values(seen.axis[a].begin(), seen.axis[a].end());
    std::sort(values.begin(), values.end());
    axes[a] = inferAxis(values, opt.latticeTolerance);
    extent[a] = values.back() - values.front();
    finest = std::min(finest, axes[a].spacing);
  }
  Vec3d spacing;
  for (int a = 0; a < 3; ++a) {  // an axis with one value takes the finest other spacing
    spacing[a] = std::isfinite(axes[a].spacing) ? axes[a].spacing
                 : std::isfinite(finest)         ? finest
                                                 : 1.0;
  }
  // Equal spacings printed with rounding noise make one uniform voxel size.
  const double mean = (spacing[0] + spacing[1] + spacing[2]) / 3;
  if (std::abs(spacing[0] - mean) < 1e-6 * mean && std::abs(spacing[1] - mean) < 1e-6 * mean &&
      std::abs(spacing[2] - mean) < 1e-6 * mean) {
    spacing = Vec3d(mean, mean, mean);
  }

  lattice.inferred = !opt.voxelSize;
  lattice.spacing = opt.voxelSize.value_or(spacing);
  for (int a = 0; a < 3; ++a) {
    // Given a voxel size, the origin is the smallest coordinate, as before inference was robust.
    lattice.origin[a] = opt.voxelSize ? *std::min_element(seen.axis[a].begin(), seen.axis[a].end())
                                      : axes[a].origin;
  }
  if (opt.origin) {
    lattice.origin = *opt.origin + (opt.cellCentered ? lattice.spacing * 0.5 : Vec3d(0, 0, 0));
  }
  for (int a = 0; a < 3; ++a) {
    const double cells = std::nearbyint(extent[a] / lattice.spacing[a]) + 1;
    out.boxDims[a] = cells < 1e15 ? std::int64_t(cells) : std::int64_t(1e15);
  }

  double lo = std::numeric_limits<double>::infinity(), hi = 0;
  for (const AxisLattice& axis : axes) {
    if (!std::isfinite(axis.spacing)) continue;
    lo = std::min(lo, axis.spacing);
    hi = std::max(hi, axis.spacing);
  }
  if (lattice.inferred && hi > 1.1 * lo) {
    char buf[320];
    std::snprintf(buf, sizeof buf,
                  "the inferred voxel spacings differ between axes by more than 10 %% (x %.6g, "
                  "y %.6g, z %.6g); give --voxel-size if the lattice is finer along some axis",
                  spacing[0], spacing[1], spacing[2]);
    out.spacingWarning = buf;
  }
  return out;
}

std::string sparseBoxWarning(const InferredLattice& inferred, std::uint64_t cellsNamed) {
  if (!inferred.lattice.inferred) return {};
  const auto& d = inferred.boxDims;
  const double box = double(d[0]) * double(d[1]) * double(d[2]);
  if (double(cellsNamed) >= 0.5 * box) return {};
  const Vec3d& h = inferred.lattice.spacing;
  char buf[320];
  std::snprintf(buf, sizeof buf,
                "the rows fill %.3g %% of the %lldx%lldx%lld box of the inferred lattice "
                "(spacing %.6g x %.6g x %.6g); give --voxel-size if the data's spacing is coarser",
                100.0 * double(cellsNamed) / box, (long long)d[0], (long long)d[1], (long long)d[2],
                h[0], h[1], h[2]);
  return buf;
}

}  // namespace molten::csv
