#include "csv_rows.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>

namespace molten::csv {

namespace {

const char* const kWorldAxis[3] = {"x", "y", "z"};

// Snaps world coordinate x on axis a to its cell; `offBy` is how far off the lattice it is.
enum class Snap { Ok, OutOfRange, OffLattice };
Snap snapToLattice(double x, int a, const Lattice& lattice, double tolerance, std::int32_t& cell,
                   double& offBy) {
  const double u = (x - lattice.origin[a]) / lattice.spacing[a];
  const double n = std::nearbyint(u);
  if (!(n >= double(kIndexMin) && n <= double(kIndexMax))) return Snap::OutOfRange;
  offBy = std::abs(u - n);
  if (offBy > tolerance) return Snap::OffLattice;
  cell = std::int32_t(n);
  return Snap::Ok;
}

std::string notANumber(const std::string& name, std::string_view text, const ParseSettings& s) {
  std::string what = "not a number in column '" + name + "'";
  if (s.decimalComma && text.find('.') != std::string_view::npos) {
    what += " (with --decimal-comma the decimal separator is ',')";
  }
  return what;
}

// Each returns an empty string or what is wrong with the field.
std::string parseIndex(const Field& field, const std::string& name, const ParseSettings& s,
                       std::int32_t& cell) {
  const std::string_view t = withoutSingleQuotes(field.text);
  std::int64_t v = 0;
  const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
  const std::string beyond =
      "index coordinate in column '" + name + "' is beyond the 32-bit index range";
  if (ec != std::errc() || end != t.data() + t.size() || t.empty()) {
    double d;
    if (!parseDouble(t, s.decimalComma, d)) return notANumber(name, t, s);
    if (!std::isfinite(d) || d != std::floor(d)) {
      return "index coordinate in column '" + name + "' is not an integer";
    }
    if (d < double(kIndexMin) || d > double(kIndexMax)) return beyond;
    v = std::int64_t(d);
  }
  if (v < kIndexMin || v > kIndexMax) return beyond;
  cell = std::int32_t(v);
  return {};
}

std::string parseWorld(const Field& field, const std::string& name, int axis,
                       const ParseSettings& s, std::int32_t& cell, double& world) {
  if (!parseDouble(field.text, s.decimalComma, world)) return notANumber(name, field.text, s);
  if (!std::isfinite(world)) return "coordinate in column '" + name + "' is not finite";
  if (!s.lattice) return {};
  const Lattice& lattice = *s.lattice;
  double offBy = 0;
  switch (snapToLattice(world, axis, lattice, s.latticeTolerance, cell, offBy)) {
    case Snap::Ok: return {};
    case Snap::OutOfRange:
      return "coordinate in column '" + name + "' is beyond the 32-bit index range of the lattice "
             "(spacing " + std::to_string(lattice.spacing[axis]) + ")";
    case Snap::OffLattice: break;
  }
  char buf[320];
  std::snprintf(buf, sizeof buf,
                "not a lattice: %s = %.9g lies %.3g voxels off the lattice with origin %.9g and "
                "spacing %.9g%s",
                kWorldAxis[axis], world, offBy, lattice.origin[axis], lattice.spacing[axis],
                lattice.inferred ? " (inferred from the most common gap between the rows' "
                                   "coordinates; --voxel-size and --origin set them)"
                                 : "");
  return buf;
}

std::string parseValue(const Field& field, const std::string& name, const ParseSettings& s,
                       float& value) {
  if (!parseFloat(field.text, s.decimalComma, value)) return notANumber(name, field.text, s);
  if (!std::isfinite(value)) return "value in column '" + name + "' is not finite";
  if (value < 0 && !s.allowNegative) {
    return "negative value in column '" + name + "' (use --allow-negative to keep it)";
  }
  return {};
}

// Tells a row with the wrong number of fields what it has and where its first extra one is.
PendingError wrongFieldCount(std::string_view line, const ParseSettings& s) {
  const std::size_t expected = s.plan->roles.size();
  FieldSplitter fields(line, s.delimiter);
  std::size_t count = 0;
  std::size_t extraColumn = line.size() + 1;
  for (Field f; fields.next(f); ++count) {
    if (count == expected) extraColumn = f.column;
  }
  PendingError err;
  err.column = count > expected ? extraColumn : line.size() + 1;
  err.what = "row has " + std::to_string(count) + " columns, the header names " +
             std::to_string(expected);
  err.got = std::string(line);
  return err;
}

// Parses one data line into `row` (and raw world coordinates). Returns false with `err` filled.
template <int NV>
bool parseRow(std::string_view line, const ParseSettings& s, Row<NV>& row,
              std::array<double, 3>& world, PendingError& err) {
  const ColumnPlan& plan = *s.plan;
  FieldSplitter fields(line, s.delimiter);
  std::size_t count = 0;
  for (Field field; count < plan.roles.size() && fields.next(field); ++count) {
    const ColumnRole role = plan.roles[count];
    const std::string& name = plan.names[count];
    std::string what;
    switch (role.kind) {
      case ColumnRole::Kind::Unused: break;
      case ColumnRole::Kind::Coordinate:
        what = plan.coords == CoordKind::Index
                   ? parseIndex(field, name, s, row.cell[role.index])
                   : parseWorld(field, name, role.index, s, row.cell[role.index], world[role.index]);
        break;
      case ColumnRole::Kind::Value: what = parseValue(field, name, s, row.value[role.index]); break;
    }
    if (!what.empty()) {
      err = PendingError{0, field.column, std::move(what), std::string(field.text)};
      return false;
    }
  }
  Field extra;
  if (count == plan.roles.size() && !fields.next(extra) && !fields.error()) return true;
  if (const auto& e = fields.error()) {
    err = PendingError{0, e->column, e->what, std::string(line)};
  } else {
    err = wrongFieldCount(line, s);
  }
  return false;
}

// The common case at full speed: plain numbers between single-character delimiters. Anything
// else (quotes, blank-separated fields, decimal commas, comments, bad values) returns false, and
// parseRow, which accepts the same rows and explains the rest, takes over.
template <int NV>
bool parseRowFast(std::string_view line, const ParseSettings& s, Row<NV>& row,
                  std::array<double, 3>& world) {
  if (s.delimiter == ' ' || s.decimalComma) return false;
  const char* p = line.data();
  const char* end = p + line.size();
  if (end > p && end[-1] == '\r') --end;
  const std::vector<ColumnRole>& roles = s.plan->roles;
  const std::size_t n = roles.size();
  const bool index = s.plan->coords == CoordKind::Index;
  for (std::size_t f = 0; f < n; ++f) {
    while (p < end && *p == ' ') ++p;
    const ColumnRole role = roles[f];
    if (role.kind == ColumnRole::Kind::Unused) {
      const void* d = std::memchr(p, s.delimiter, std::size_t(end - p));
      p = d ? static_cast<const char*>(d) : end;
    } else if (role.kind == ColumnRole::Kind::Coordinate && index) {
      std::int64_t v;
      const auto [q, ec] = std::from_chars(p, end, v);
      if (ec != std::errc() || v < kIndexMin || v > kIndexMax) return false;
      row.cell[role.index] = std::int32_t(v);
      p = q;
    } else if (role.kind == ColumnRole::Kind::Coordinate) {
      double x, offBy;
      const auto [q, ec] = std::from_chars(p, end, x);
      if (ec != std::errc() || !std::isfinite(x)) return false;
      if (s.lattice && snapToLattice(x, role.index, *s.lattice, s.latticeTolerance,
                                     row.cell[role.index], offBy) != Snap::Ok) {
        return false;
      }
      world[role.index] = x;
      p = q;
    } else {
      float v;
      const auto [q, ec] = std::from_chars(p, end, v);
      if (ec != std::errc() || !std::isfinite(v) || (v < 0 && !s.allowNegative)) return false;
      row.value[role.index] = v;
      p = q;
    }
    while (p < end && *p == ' ') ++p;
    if (f + 1 < n) {
      if (p >= end || *p != s.delimiter) return false;
      ++p;
    }
  }
  return p == end;
}

}  // namespace

template <int NV>
void parseChunk(Chunk<NV>& chunk, const ParseSettings& s, bool keepWorld) {
  const std::string_view text = chunk.text.text();
  std::size_t pos = 0;
  std::uint32_t line = 0;
  chunk.rows.clear();
  chunk.world.clear();
  chunk.error.reset();
  Row<NV> row{};
  std::array<double, 3> world{};
  while (pos < text.size() && !chunk.error) {
    const std::size_t newline = text.find('\n', pos);
    const std::size_t end = newline == std::string_view::npos ? text.size() : newline;
    const std::string_view whole = text.substr(pos, end - pos);
    bool parsed = parseRowFast<NV>(whole, s, row, world);
    if (!parsed && !isBlankLine(stripLine(whole))) {
      PendingError err;
      parsed = parseRow<NV>(stripLine(whole), s, row, world, err);
      if (!parsed) {
        err.line = line;
        chunk.error = std::move(err);
      }
    }
    if (parsed) {
      row.line = line;
      chunk.rows.push_back(row);
      if (keepWorld) chunk.world.push_back(world);
    }
    line += newline == std::string_view::npos ? 0 : 1;
    pos = end + 1;
  }
  if (pos < text.size()) line += std::uint32_t(std::count(text.begin() + pos, text.end(), '\n'));
  chunk.lineCount = line;
}

template void parseChunk<1>(Chunk<1>&, const ParseSettings&, bool);
template void parseChunk<3>(Chunk<3>&, const ParseSettings&, bool);

}  // namespace molten::csv
