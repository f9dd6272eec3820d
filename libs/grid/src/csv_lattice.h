#pragma once
// The lattice of world coordinates, when --voxel-size or --origin leave it to the data: per axis
// the spacing is the most common gap between neighbouring distinct coordinates (so one row off
// the lattice is reported as such instead of making the lattice finer), and the origin the
// smallest coordinate on that lattice.

#include <array>
#include <cstdint>
#include <string>
#include <unordered_set>

#include "csv_rows.h"

namespace molten::csv {

struct DistinctCoordinates {
  std::array<std::unordered_set<double>, 3> axis;

  void add(const std::array<double, 3>& world) {
    for (int a = 0; a < 3; ++a) axis[a].insert(world[a]);
  }
  bool empty() const { return axis[0].empty(); }
};

struct InferredLattice {
  Lattice lattice;
  std::array<std::int64_t, 3> boxDims{1, 1, 1};  // cells spanned by the coordinates per axis
  std::string spacingWarning;  // non-empty when inferred spacings differ by > 10 % between axes
};

// `seen` must not be empty. What the options give (voxel size, origin) is kept as given.
InferredLattice inferLattice(const DistinctCoordinates& seen, const CsvImportOptions& opt);

// A warning when the rows fill less than half the box of an inferred lattice, else "".
std::string sparseBoxWarning(const InferredLattice& inferred, std::uint64_t cellsNamed);

}  // namespace molten::csv
