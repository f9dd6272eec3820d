#include "csv_columns.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <fstream>

#include "csv_fields.h"

namespace molten::csv {

namespace {

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = char(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

// A header name without a trailing unit: "x [m]" -> "x", "T (K)" -> "T".
std::string_view withoutUnit(std::string_view name) {
  if (name.size() < 3 || (name.back() != ']' && name.back() != ')')) return name;
  const char open = name.back() == ']' ? '[' : '(';
  const std::size_t at = name.rfind(open);
  if (at == std::string_view::npos || at == 0) return name;
  return trimBlanks(name.substr(0, at));
}

// The column called `wanted`: the header name matched whole (ignoring case), else the one name
// that matches without its unit. -1 when there is none.
int findColumn(const std::vector<std::string>& names, std::string_view wanted) {
  const std::string w = lower(wanted);
  for (std::size_t c = 0; c < names.size(); ++c) {
    if (lower(names[c]) == w) return int(c);
  }
  int found = -1;
  for (std::size_t c = 0; c < names.size(); ++c) {
    if (lower(withoutUnit(names[c])) != w) continue;
    if (found >= 0) return -1;  // "x [m]" and "x [cm]": the name does not say which
    found = int(c);
  }
  return found;
}

}  // namespace

std::string joinQuoted(const std::vector<std::string>& names) {
  std::string s;
  for (const std::string& n : names) s += (s.empty() ? "'" : ", '") + n + "'";
  return s;
}

Header readHeader(const std::filesystem::path& path, const CsvImportOptions& opt) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string() + ": cannot open: " + std::strerror(errno));
  Header h;
  std::string text;
  std::int64_t lineNo = 0;
  while (std::getline(in, text)) {
    ++lineNo;
    std::string_view line = text;
    if (lineNo == 1 && line.substr(0, 3) == "\xEF\xBB\xBF") line.remove_prefix(3);
    line = stripLine(line);
    if (isBlankLine(line)) continue;
    h.line = lineNo;
    h.delimiter = opt.delimiter ? opt.delimiter : detectDelimiter(line);
    FieldSplitter fields(line, h.delimiter);
    for (Field f; fields.next(f);) h.names.push_back(std::string(trimBlanks(fieldValue(f))));
    if (const auto& e = fields.error()) {
      throw InputError(FileLocation{path.string(), lineNo, std::int64_t(e->column)}, e->what, line);
    }
    auto isNumber = [](const std::string& n) {
      double d;
      return parseDouble(n, false, d);
    };
    if (!h.names.empty() && isNumber(h.names.front()) &&
        std::all_of(h.names.begin(), h.names.end(),
                    [&](const std::string& n) { return n.empty() || isNumber(n); })) {
      throw InputError(FileLocation{path.string(), lineNo, 1},
                       "expected a header naming the columns, found numbers", line);
    }
    h.dataOffset = in.eof() ? std::uint64_t(std::filesystem::file_size(path))
                            : std::uint64_t(in.tellg());
    return h;
  }
  throw InputError(FileLocation{path.string(), std::max<std::int64_t>(lineNo, 1), 0},
                   lineNo == 0 ? "empty file" : "no header and no rows (only comments or blank lines)");
}

namespace {

// The column called `name` when --columns leaves it usable, else -1.
int usableColumn(const std::vector<std::string>& names, const std::vector<bool>& usable,
                 const char* name) {
  const int c = findColumn(names, name);
  return c >= 0 && usable[c] ? c : -1;
}

bool complete(const std::array<int, 3>& columns) {
  return columns[0] >= 0 && columns[1] >= 0 && columns[2] >= 0;
}

// Without --value-columns: the one usable named column left, or r,g,b when those are the three.
std::vector<int> inferValueColumns(const std::vector<std::string>& names,
                                   const std::vector<bool>& usable, const FileLocation& headerLoc,
                                   const std::string& seen) {
  std::vector<int> candidates;
  for (std::size_t c = 0; c < names.size(); ++c) {
    // An unnamed column is an index written by pandas and the like, never a value.
    if (usable[c] && !names[c].empty()) candidates.push_back(int(c));
  }
  const std::array<int, 3> rgb{usableColumn(names, usable, "r"), usableColumn(names, usable, "g"),
                               usableColumn(names, usable, "b")};
  if (candidates.size() == 1) return candidates;
  if (candidates.size() == 3 && complete(rgb)) return {rgb[0], rgb[1], rgb[2]};
  if (candidates.empty()) {
    throw InputError(headerLoc,
                     "the header names no usable value column (expected coordinates i,j,k or "
                     "x,y,z and one value column, or r,g,b); " + seen);
  }
  std::vector<std::string> candidateNames;
  for (int c : candidates) candidateNames.push_back(names[c]);
  throw UsageError("more value columns than needed in " + headerLoc.file + " (" +
                   joinQuoted(candidateNames) + "); choose with --value-columns or --columns; " +
                   seen);
}

// Each column's role from the chosen coordinate and value columns, and the mapping that
// describes them ("xyz=x xyz=y ... value=T").
void assignRoles(ColumnPlan& plan) {
  const std::vector<std::string>& names = plan.names;
  plan.roles.assign(names.size(), ColumnRole{});
  for (int a = 0; a < 3; ++a) {
    if (plan.coordColumn[a] >= 0) {
      plan.roles[plan.coordColumn[a]] = ColumnRole::coordinate(a);
      plan.mapping += std::string(plan.coords == CoordKind::Index ? "ijk" : "xyz").substr(a, 1) +
                      "=" + names[plan.coordColumn[a]] + " ";
    }
  }
  for (std::size_t v = 0; v < plan.valueColumns.size(); ++v) {
    const int c = plan.valueColumns[v];
    if (plan.roles[c].kind != ColumnRole::Kind::Unused) {
      throw UsageError("column '" + names[c] + "' cannot be both a coordinate and a value");
    }
    plan.roles[c] = ColumnRole::value(int(v));
    plan.mapping += (plan.valueColumns.size() == 1 ? std::string("value")
                                                   : std::string(1, "rgb"[v])) +
                    "=" + names[c] + " ";
  }
  plan.mapping.pop_back();
}

}  // namespace

ColumnPlan planColumns(const std::vector<std::string>& names, const CsvImportOptions& opt,
                       const FileLocation& headerLoc) {
  ColumnPlan plan;
  plan.names = names;
  const std::string seen = "columns seen: " + joinQuoted(names);
  auto require = [&](const std::string& wanted) {
    const int c = findColumn(names, wanted);
    if (c < 0) throw UsageError("no column named '" + wanted + "' in " + headerLoc.file + "; " + seen);
    return c;
  };

  std::vector<bool> usable(names.size(), true);
  if (!opt.columns.empty()) {
    std::fill(usable.begin(), usable.end(), false);
    for (const std::string& name : opt.columns) usable[require(name)] = true;
  }

  const std::array<int, 3> ijk{usableColumn(names, usable, "i"), usableColumn(names, usable, "j"),
                               usableColumn(names, usable, "k")};
  const std::array<int, 3> xyz{usableColumn(names, usable, "x"), usableColumn(names, usable, "y"),
                               usableColumn(names, usable, "z")};
  if (complete(ijk) && complete(xyz)) {
    throw UsageError("both index (i,j,k) and world (x,y,z) coordinates in " + headerLoc.file +
                     "; choose one set with --columns; " + seen);
  }
  if (complete(ijk)) {
    plan.coords = CoordKind::Index;
    plan.coordColumn = ijk;
  } else if (complete(xyz)) {
    plan.coords = CoordKind::World;
    plan.coordColumn = xyz;
  }
  for (int c : plan.coordColumn) {
    if (c >= 0) usable[c] = false;
  }

  if (!opt.valueColumns.empty()) {
    if (opt.valueColumns.size() != 1 && opt.valueColumns.size() != 3) {
      throw UsageError("--value-columns takes one column (float grid) or three (Vec3f grid)");
    }
    for (const std::string& name : opt.valueColumns) plan.valueColumns.push_back(require(name));
  } else {
    plan.valueColumns = inferValueColumns(names, usable, headerLoc, seen);
  }
  assignRoles(plan);
  return plan;
}

GridNaming chooseGridName(const ColumnPlan& plan, const CsvImportOptions& opt) {
  if (opt.gridName) return {*opt.gridName, "set by --grid-name"};
  if (plan.valueColumns.size() != 1) return {"emission", "the default for three value columns"};
  const std::string& column = plan.names[plan.valueColumns[0]];
  static const char* const kKnown[] = {"temperature", "heat", "density", "emission", "Le"};
  for (const char* known : kKnown) {
    if (findColumn({column}, known) == 0) {
      return {known, "named after the value column '" + column + "'"};
    }
  }
  return {"emission", "the default: the value column '" + column +
                          "' is not a known grid name (temperature, heat, density, emission, Le); "
                          "--grid-name sets one"};
}

}  // namespace molten::csv
