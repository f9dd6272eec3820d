#pragma once
// CSV voxel grids -> sparse OpenVDB grids (what molten-csv2vdb does).
//
// A header names the columns (a unit in brackets may follow a name: `x [m]`). Coordinates are index
// `i,j,k` or world `x,y,z`; one value column makes a float grid, three (`r,g,b`, or named with
// valueColumns) a Vec3f grid. Fields may be quoted as RFC 4180 says, on one line. Rows are either
// sparse (any order, any subset of cells) or a dense box in a stated order. The file is streamed
// in chunks that are parsed and built in parallel and merged in file order, so errors name the
// first bad row and results do not depend on the thread count.

#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "molten/core/vec.h"
#include "molten/grid/vdb_fwd.h"

namespace molten {

enum class CsvLayout { Auto, Sparse, Dense };  // Auto: dense when there are no coordinate columns
enum class DuplicatePolicy { Error, Last, Sum, Max };

struct CsvImportOptions {
  // Empty: the value column's name when the renderer knows it (temperature, heat, density,
  // emission, Le), else "emission".
  std::optional<std::string> gridName;
  std::vector<std::string> columns;       // the columns to use; empty: decide from the header
  std::vector<std::string> valueColumns;  // 1 or 3 value columns; empty: decide from the header
  char delimiter = 0;                     // 0: detect from the header (tab, comma, semicolon, space)
  bool decimalComma = false;              // numbers written 1,5 (needs a delimiter other than ',')
  CsvLayout layout = CsvLayout::Auto;
  std::optional<std::array<std::int64_t, 3>> dims;  // dense box size NX, NY, NZ
  std::string order;  // dense order, fastest axis first ("xyz": x fastest); empty: infer or "xyz"
  std::optional<Vec3d> voxelSize;  // empty: 1 for index coordinates, inferred for world ones
  std::optional<Vec3d> origin;     // world position of cell (0,0,0); empty: 0 or inferred
  bool cellCentered = false;  // origin names the lower corner of cell (0,0,0), not its centre
  double tolerance = 0;       // |value| <= tolerance stays inactive background
  DuplicatePolicy duplicates = DuplicatePolicy::Error;
  bool allowNegative = false;
  double latticeTolerance = 0.01;  // how far (in voxels) a world coordinate may sit off the lattice
  bool quiet = false;              // no progress bar
};

struct CsvImportResult {
  GridPtr grid;
  std::uint64_t rows = 0;
  std::string columnMapping;  // e.g. "x=x y=y z=z value=density"
  std::string layout;         // "sparse" or "dense zyx 25x25x25"
  std::string gridNaming;     // "'heat', named after the value column 'heat'"
  std::vector<std::string> warnings;  // one line each, "file: warning: ..." (an inferred lattice
                                      // whose spacings differ between axes, or a sparse box)
};

// Reads `csv` into a sparse, pruned grid (background 0, zeros inactive). Bad input throws
// InputError "file:line:column: what (got 'text')"; inconsistent options throw UsageError.
CsvImportResult importCsv(const std::filesystem::path& csv, const CsvImportOptions& options);

DuplicatePolicy parseDuplicatePolicy(const std::string& name);  // UsageError when unknown

}  // namespace molten
