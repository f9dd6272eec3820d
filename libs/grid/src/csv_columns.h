#pragma once
// The CSV header: reading it, deciding which column is what, and naming the grid after it.

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "molten/core/error.h"
#include "molten/grid/csv_import.h"

namespace molten::csv {

// What one header column is to the importer.
struct ColumnRole {
  enum class Kind : std::uint8_t { Unused, Coordinate, Value };
  Kind kind = Kind::Unused;
  std::uint8_t index = 0;  // a coordinate's axis (0..2) or a value's component (0..2)

  static ColumnRole coordinate(int axis) { return {Kind::Coordinate, std::uint8_t(axis)}; }
  static ColumnRole value(int component) { return {Kind::Value, std::uint8_t(component)}; }
};

enum class CoordKind { None, Index, World };

struct ColumnPlan {
  std::vector<std::string> names;  // header names, as written (unquoted, trimmed)
  CoordKind coords = CoordKind::None;
  std::array<int, 3> coordColumn{-1, -1, -1};
  std::vector<int> valueColumns;  // 1 or 3
  std::vector<ColumnRole> roles;  // one per header column
  std::string mapping;            // e.g. "x=x [m] y=y [m] z=z [m] value=T [K]"
};

struct Header {
  std::vector<std::string> names;
  char delimiter = ',';
  std::uint64_t dataOffset = 0;  // byte offset of the first line after the header
  std::int64_t line = 0;         // 1-based
};

Header readHeader(const std::filesystem::path& path, const CsvImportOptions& opt);

ColumnPlan planColumns(const std::vector<std::string>& names, const CsvImportOptions& opt,
                       const FileLocation& headerLoc);

struct GridNaming {
  std::string name;
  std::string why;  // for --summary: "named after the value column 'temperature'"
};

// --grid-name, else the value column's name when it is a grid name the renderer knows, else
// "emission".
GridNaming chooseGridName(const ColumnPlan& plan, const CsvImportOptions& opt);

std::string joinQuoted(const std::vector<std::string>& names);

}  // namespace molten::csv
