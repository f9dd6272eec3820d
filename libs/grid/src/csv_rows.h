#pragma once
// CSV rows -> cells and values: a fast path for plain numeric rows and a careful parser that
// accepts the same rows and explains the others, applied to one chunk of lines at a time.

#include <array>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "csv_columns.h"
#include "csv_fields.h"
#include "molten/core/vec.h"

namespace molten::csv {

constexpr std::int64_t kIndexMin = std::numeric_limits<std::int32_t>::min();
constexpr std::int64_t kIndexMax = std::numeric_limits<std::int32_t>::max();

// Where world coordinates sit: cell i of axis a has its centre at origin[a] + i * spacing[a].
struct Lattice {
  Vec3d origin{0, 0, 0};  // centre of cell (0,0,0)
  Vec3d spacing{1, 1, 1};
  bool inferred = false;  // from the data, not from --voxel-size (error messages say so)
};

struct ParseSettings {
  const ColumnPlan* plan;
  char delimiter;
  bool decimalComma;
  bool allowNegative;
  double latticeTolerance;
  std::optional<Lattice> lattice;  // world coordinates: snap with it; empty: keep raw (inference)
};

struct PendingError {
  std::uint32_t line = 0;  // relative to the chunk
  std::size_t column = 0;
  std::string what, got;
};

template <int NV>
struct Row {
  std::array<std::int32_t, 3> cell;  // index coordinates, range-checked while parsing
  std::array<float, NV> value;
  std::uint32_t line;  // relative to the chunk
};

// A run of whole lines and what parsing made of it; pooled and reused.
template <int NV>
struct Chunk {
  TextBuffer text;
  std::uint32_t lineCount = 0;  // newlines in the text
  std::vector<Row<NV>> rows;
  std::vector<std::array<double, 3>> world;  // raw world coordinates (lattice inference pass)
  std::optional<PendingError> error;         // the first bad row; parsing stops there
};

// Parses every data line of `chunk`; keepWorld also keeps each row's raw world coordinates.
template <int NV>
void parseChunk(Chunk<NV>& chunk, const ParseSettings& settings, bool keepWorld);

extern template void parseChunk<1>(Chunk<1>&, const ParseSettings&, bool);
extern template void parseChunk<3>(Chunk<3>&, const ParseSettings&, bool);

}  // namespace molten::csv
