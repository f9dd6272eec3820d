#include "molten/grid/csv_import.h"

#include <openvdb/openvdb.h>
#include <openvdb/tools/Prune.h>
#include <tbb/parallel_pipeline.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <memory>
#include <mutex>
#include <set>
#include <unordered_set>

#include "molten/core/error.h"
#include "molten/core/progress.h"
#include "molten/grid/vdb_io.h"

namespace molten {

namespace {

constexpr std::size_t kChunkBytes = 2u << 20;  // parse unit: small enough to keep memory flat

// ---------------------------------------------------------------------------------------------
// Splitting a line into fields.

struct Field {
  std::string_view text;
  std::size_t column;  // 1-based byte column of the field in its line
};

bool isBlank(char c) { return c == ' ' || c == '\t'; }

std::string_view trimBlanks(std::string_view s) {
  while (!s.empty() && isBlank(s.front())) s.remove_prefix(1);
  while (!s.empty() && isBlank(s.back())) s.remove_suffix(1);
  return s;
}

// Strips a trailing CR and a '#' comment; what is left may be blank.
std::string_view stripLine(std::string_view line) {
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  if (const auto hash = line.find('#'); hash != std::string_view::npos) line = line.substr(0, hash);
  return line;
}

bool isBlankLine(std::string_view line) { return trimBlanks(line).empty(); }

// Calls visit(Field) for each field; delimiter ' ' means runs of blanks. Returns the field count.
template <typename Visit>
std::size_t splitFields(std::string_view line, char delimiter, Visit&& visit) {
  std::size_t count = 0;
  std::size_t pos = 0;
  if (delimiter == ' ') {
    while (true) {
      while (pos < line.size() && isBlank(line[pos])) ++pos;
      if (pos >= line.size()) return count;
      const std::size_t start = pos;
      while (pos < line.size() && !isBlank(line[pos])) ++pos;
      if (!visit(count++, Field{line.substr(start, pos - start), start + 1})) return count;
    }
  }
  while (true) {
    const std::size_t end = std::min(line.find(delimiter, pos), line.size());
    std::string_view raw = line.substr(pos, end - pos);
    std::size_t start = pos;
    while (!raw.empty() && isBlank(raw.front())) raw.remove_prefix(1), ++start;
    raw = trimBlanks(raw);
    if (!visit(count++, Field{raw, start + 1})) return count;
    if (end >= line.size()) return count;
    pos = end + 1;
  }
}

std::string_view unquote(std::string_view s) {
  if (s.size() >= 2 && (s.front() == '"' || s.front() == '\'') && s.back() == s.front()) {
    s = s.substr(1, s.size() - 2);
  }
  return s;
}

std::string lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = char(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

char detectDelimiter(std::string_view header) {
  for (char c : {'\t', ',', ';'}) {
    if (header.find(c) != std::string_view::npos) return c;
  }
  return ' ';
}

std::string joinQuoted(const std::vector<std::string>& names) {
  std::string s;
  for (const std::string& n : names) s += (s.empty() ? "'" : ", '") + n + "'";
  return s;
}

// ---------------------------------------------------------------------------------------------
// Which column is what.

enum class CoordKind { None, Index, World };

struct ColumnPlan {
  std::vector<std::string> names;  // header names, as written (unquoted, trimmed)
  CoordKind coords = CoordKind::None;
  std::array<int, 3> coordColumn{-1, -1, -1};
  std::vector<int> valueColumns;  // 1 or 3
  std::vector<int> role;          // per header column: -1 unused, 0..2 coordinate, 3.. value
  std::string mapping;
};

ColumnPlan planColumns(const std::vector<std::string>& names, const CsvImportOptions& opt,
                       const FileLocation& headerLoc) {
  ColumnPlan plan;
  plan.names = names;
  const std::string seen = "columns seen: " + joinQuoted(names);
  auto find = [&](const std::string& wanted) -> int {
    for (std::size_t c = 0; c < names.size(); ++c) {
      if (lower(names[c]) == lower(wanted)) return int(c);
    }
    return -1;
  };
  auto require = [&](const std::string& wanted) {
    const int c = find(wanted);
    if (c < 0) throw UsageError("no column named '" + wanted + "' in " + headerLoc.file + "; " + seen);
    return c;
  };

  std::vector<bool> usable(names.size(), true);
  if (!opt.columns.empty()) {
    std::fill(usable.begin(), usable.end(), false);
    for (const std::string& name : opt.columns) usable[require(name)] = true;
  }
  auto usableColumn = [&](const char* name) {
    const int c = find(name);
    return c >= 0 && usable[c] ? c : -1;
  };

  const std::array<int, 3> ijk{usableColumn("i"), usableColumn("j"), usableColumn("k")};
  const std::array<int, 3> xyz{usableColumn("x"), usableColumn("y"), usableColumn("z")};
  auto complete = [](const std::array<int, 3>& a) { return a[0] >= 0 && a[1] >= 0 && a[2] >= 0; };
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
    std::vector<int> candidates;
    for (std::size_t c = 0; c < names.size(); ++c) {
      // An unnamed column is an index written by pandas and the like, never a value.
      if (usable[c] && !names[c].empty()) candidates.push_back(int(c));
    }
    const std::array<int, 3> rgb{usableColumn("r"), usableColumn("g"), usableColumn("b")};
    if (candidates.size() == 1) {
      plan.valueColumns = candidates;
    } else if (candidates.size() == 3 && complete(rgb)) {
      plan.valueColumns = {rgb[0], rgb[1], rgb[2]};
    } else if (candidates.empty()) {
      throw InputError(headerLoc,
                       "the header names no usable value column (expected coordinates i,j,k or "
                       "x,y,z and one value column, or r,g,b); " + seen);
    } else {
      std::vector<std::string> names2;
      for (int c : candidates) names2.push_back(names[c]);
      throw UsageError("more value columns than needed in " + headerLoc.file + " (" +
                       joinQuoted(names2) + "); choose with --value-columns or --columns; " + seen);
    }
  }

  plan.role.assign(names.size(), -1);
  for (int a = 0; a < 3; ++a) {
    if (plan.coordColumn[a] >= 0) {
      plan.role[plan.coordColumn[a]] = a;
      plan.mapping += std::string(plan.coords == CoordKind::Index ? "ijk" : "xyz").substr(a, 1) +
                      "=" + names[plan.coordColumn[a]] + " ";
    }
  }
  for (std::size_t v = 0; v < plan.valueColumns.size(); ++v) {
    const int c = plan.valueColumns[v];
    if (plan.role[c] >= 0) throw UsageError("column '" + names[c] + "' cannot be both a coordinate and a value");
    plan.role[c] = 3 + int(v);
    plan.mapping += (plan.valueColumns.size() == 1 ? std::string("value")
                                                   : std::string(1, "rgb"[v])) +
                    "=" + names[c] + " ";
  }
  plan.mapping.pop_back();
  return plan;
}

// ---------------------------------------------------------------------------------------------
// Chunks of whole lines, read in order and parsed in parallel.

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

// A run of whole lines and what parsing made of it. Chunks are pooled and reused, so the
// buffers are allocated (and their pages faulted in) once, not once per chunk.
template <int NV>
struct Chunk {
  std::unique_ptr<char[]> buffer;
  std::size_t capacity = 0, size = 0;
  std::uint32_t lineCount = 0;  // newlines in the text
  std::vector<Row<NV>> rows;
  std::vector<std::array<double, 3>> world;  // raw world coordinates (lattice inference pass)
  std::optional<PendingError> error;

  std::string_view text() const { return {buffer.get(), size}; }
  void reserve(std::size_t n) {
    if (n <= capacity) return;
    auto bigger = std::make_unique_for_overwrite<char[]>(n);
    if (size > 0) std::memcpy(bigger.get(), buffer.get(), size);
    buffer = std::move(bigger);
    capacity = n;
  }
};

class ChunkReader {
 public:
  ChunkReader(const std::filesystem::path& path, std::uint64_t dataOffset)
      : file_(std::fopen(path.c_str(), "rb")) {
    if (!file_) throw InputError(path.string() + ": cannot open: " + std::strerror(errno));
    std::fseek(file_, long(dataOffset), SEEK_SET);
  }
  ~ChunkReader() { std::fclose(file_); }
  ChunkReader(const ChunkReader&) = delete;
  ChunkReader& operator=(const ChunkReader&) = delete;

  // Fills `chunk` with whole lines (the last may lack its newline at end of file).
  template <int NV>
  bool next(Chunk<NV>& chunk) {
    chunk.size = 0;
    chunk.reserve(kChunkBytes + carry_.size());
    std::memcpy(chunk.buffer.get(), carry_.data(), carry_.size());
    chunk.size = carry_.size();
    carry_.clear();
    while (!eof_) {
      chunk.reserve(chunk.size + kChunkBytes);
      const std::size_t got = std::fread(chunk.buffer.get() + chunk.size, 1, kChunkBytes, file_);
      chunk.size += got;
      if (got < kChunkBytes) eof_ = true;
      const std::string_view text = chunk.text();
      const auto nl = text.rfind('\n');
      if (eof_ || nl == std::string_view::npos) continue;  // a line longer than a chunk: read on
      carry_.assign(text.substr(nl + 1));
      chunk.size = nl + 1;
      break;
    }
    return chunk.size > 0;
  }

 private:
  std::FILE* file_;
  std::string carry_;
  bool eof_ = false;
};

// ---------------------------------------------------------------------------------------------
// Number parsing with messages.

bool parseDouble(std::string_view s, double& out) {
  s = unquote(s);
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  return ec == std::errc() && end == s.data() + s.size() && !s.empty();
}

bool parseFloat(std::string_view s, float& out) {
  s = unquote(s);
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  if (ec == std::errc::result_out_of_range) {  // subnormal or huge: let the finiteness check speak
    double d;
    if (!parseDouble(s, d)) return false;
    out = float(d);
    return true;
  }
  return ec == std::errc() && end == s.data() + s.size() && !s.empty();
}

constexpr std::int64_t kIndexMin = std::numeric_limits<std::int32_t>::min();
constexpr std::int64_t kIndexMax = std::numeric_limits<std::int32_t>::max();

// Where world coordinates sit: cell i of axis a has its centre at origin[a] + i * spacing[a].
struct Lattice {
  Vec3d origin{0, 0, 0};  // centre of cell (0,0,0)
  Vec3d spacing{1, 1, 1};
};

struct ParseSettings {
  const ColumnPlan* plan;
  char delimiter;
  bool allowNegative;
  double latticeTolerance;
  std::optional<Lattice> lattice;  // world coordinates: snap with it; empty: keep raw (inference)
};

const char* kAxisName[2][3] = {{"i", "j", "k"}, {"x", "y", "z"}};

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

// Parses one data line into `row` (and raw world coordinates). Returns false with `err` filled.
template <int NV>
bool parseRow(std::string_view line, const ParseSettings& s, Row<NV>& row,
              std::array<double, 3>& world, PendingError& err) {
  const ColumnPlan& plan = *s.plan;
  bool ok = true;
  const std::size_t count = splitFields(line, s.delimiter, [&](std::size_t f, const Field& field) {
    if (f >= plan.role.size()) return false;
    const int role = plan.role[f];
    if (role < 0) return true;
    auto fail = [&](std::string what) {
      err.column = field.column;
      err.what = std::move(what);
      err.got = std::string(field.text);
      ok = false;
      return false;
    };
    const std::string& name = plan.names[f];
    if (role < 3) {
      if (plan.coords == CoordKind::Index) {
        std::int64_t v = 0;
        const std::string_view t = unquote(field.text);
        const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
        if (ec != std::errc() || end != t.data() + t.size() || t.empty()) {
          double d;
          if (!parseDouble(t, d)) return fail("not a number in column '" + name + "'");
          if (!std::isfinite(d) || d != std::floor(d)) {
            return fail("index coordinate in column '" + name + "' is not an integer");
          }
          if (d < double(kIndexMin) || d > double(kIndexMax)) {
            return fail("index coordinate in column '" + name + "' is beyond the 32-bit index range");
          }
          v = std::int64_t(d);
        }
        if (v < kIndexMin || v > kIndexMax) {
          return fail("index coordinate in column '" + name + "' is beyond the 32-bit index range");
        }
        row.cell[role] = std::int32_t(v);
      } else {
        double x;
        if (!parseDouble(field.text, x)) return fail("not a number in column '" + name + "'");
        if (!std::isfinite(x)) return fail("coordinate in column '" + name + "' is not finite");
        world[role] = x;
        double offBy = 0;
        if (s.lattice) {
          switch (snapToLattice(x, role, *s.lattice, s.latticeTolerance, row.cell[role], offBy)) {
            case Snap::Ok: break;
            case Snap::OutOfRange:
              return fail("coordinate in column '" + name + "' is beyond the 32-bit index range "
                          "of the lattice (spacing " + std::to_string(s.lattice->spacing[role]) + ")");
            case Snap::OffLattice: {
              char buf[200];
              std::snprintf(buf, sizeof buf,
                            "not a lattice: %s = %.9g lies %.3g voxels off the lattice with "
                            "origin %.9g and spacing %.9g",
                            kAxisName[1][role], x, offBy, s.lattice->origin[role],
                            s.lattice->spacing[role]);
              return fail(buf);
            }
          }
        }
      }
    } else {
      float v;
      if (!parseFloat(field.text, v)) return fail("not a number in column '" + name + "'");
      if (!std::isfinite(v)) return fail("value in column '" + name + "' is not finite");
      if (v < 0 && !s.allowNegative) {
        return fail("negative value in column '" + name + "' (use --allow-negative to keep it)");
      }
      row.value[role - 3] = v;
    }
    return true;
  });
  if (!ok) return false;
  if (count != plan.role.size()) {
    const std::size_t all = splitFields(line, s.delimiter, [](std::size_t, const Field&) { return true; });
    std::size_t extraColumn = line.size() + 1;
    splitFields(line, s.delimiter, [&](std::size_t f, const Field& field) {
      if (f == plan.role.size()) extraColumn = field.column;
      return f < plan.role.size();
    });
    err.column = all > plan.role.size() ? extraColumn : line.size() + 1;
    err.what = "row has " + std::to_string(all) + " columns, the header names " +
               std::to_string(plan.role.size());
    err.got = std::string(line);
    return false;
  }
  return true;
}

// The common case at full speed: plain numbers between single-character delimiters. Anything
// else (quotes, blank-separated fields, comments, bad values) returns false, and parseRow, which
// accepts the same rows and explains the rest, takes over.
template <int NV>
bool parseRowFast(std::string_view line, const ParseSettings& s, Row<NV>& row,
                  std::array<double, 3>& world) {
  if (s.delimiter == ' ') return false;
  const char* p = line.data();
  const char* end = p + line.size();
  if (end > p && end[-1] == '\r') --end;
  const std::vector<int>& roles = s.plan->role;
  const std::size_t n = roles.size();
  const bool index = s.plan->coords == CoordKind::Index;
  for (std::size_t f = 0; f < n; ++f) {
    while (p < end && *p == ' ') ++p;
    const int role = roles[f];
    if (role < 0) {
      const void* d = std::memchr(p, s.delimiter, std::size_t(end - p));
      p = d ? static_cast<const char*>(d) : end;
    } else if (role < 3 && index) {
      std::int64_t v;
      const auto [q, ec] = std::from_chars(p, end, v);
      if (ec != std::errc() || v < kIndexMin || v > kIndexMax) return false;
      row.cell[role] = std::int32_t(v);
      p = q;
    } else if (role < 3) {
      double x, offBy;
      const auto [q, ec] = std::from_chars(p, end, x);
      if (ec != std::errc() || !std::isfinite(x)) return false;
      if (s.lattice && snapToLattice(x, role, *s.lattice, s.latticeTolerance, row.cell[role],
                                     offBy) != Snap::Ok) {
        return false;
      }
      world[role] = x;
      p = q;
    } else {
      float v;
      const auto [q, ec] = std::from_chars(p, end, v);
      if (ec != std::errc() || !std::isfinite(v) || (v < 0 && !s.allowNegative)) return false;
      row.value[role - 3] = v;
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

template <int NV>
void parseChunk(Chunk<NV>& chunk, const ParseSettings& s, bool keepWorld) {
  const std::string_view text = chunk.text();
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

// Streams the data rows of `path` through parse (parallel) and consume (serial, file order).
// consume(chunk, firstLine) gets each chunk with the absolute number of its first line.
template <int NV, typename Consume>
void streamRows(const std::filesystem::path& path, std::uint64_t dataOffset,
                const ParseSettings& settings, bool keepWorld, Progress& progress,
                Consume&& consume) {
  ChunkReader reader(path, dataOffset);
  std::uint64_t consumed = 0;
  const std::size_t tokens = 2 * std::size_t(tbb::this_task_arena::max_concurrency());
  std::vector<std::unique_ptr<Chunk<NV>>> pool;  // owns every chunk
  std::vector<Chunk<NV>*> idle;                  // touched by the two serial stages only
  std::mutex idleMutex;
  tbb::parallel_pipeline(
      tokens,
      tbb::make_filter<void, Chunk<NV>*>(
          tbb::filter_mode::serial_in_order,
          [&](tbb::flow_control& fc) -> Chunk<NV>* {
            Chunk<NV>* chunk = nullptr;
            {
              std::lock_guard lock(idleMutex);
              if (idle.empty()) {
                pool.push_back(std::make_unique<Chunk<NV>>());
                idle.push_back(pool.back().get());
              }
              chunk = idle.back();
              idle.pop_back();
            }
            if (!reader.next(*chunk)) {
              fc.stop();
              return nullptr;
            }
            return chunk;
          }) &
          tbb::make_filter<Chunk<NV>*, Chunk<NV>*>(tbb::filter_mode::parallel,
                                                   [&](Chunk<NV>* chunk) {
                                                     parseChunk<NV>(*chunk, settings, keepWorld);
                                                     return chunk;
                                                   }) &
          tbb::make_filter<Chunk<NV>*, void>(tbb::filter_mode::serial_in_order,
                                             [&](Chunk<NV>* chunk) {
                                               consume(*chunk);
                                               consumed += chunk->size;
                                               progress.set(consumed);
                                               std::lock_guard lock(idleMutex);
                                               idle.push_back(chunk);
                                             }));
}

// ---------------------------------------------------------------------------------------------
// Dense boxes: which cell each row must be, inferring order and size from the rows when needed.

class DenseOrder {
 public:
  DenseOrder(std::array<int, 3> axes, std::array<std::int64_t, 3> dims)
      : axes_(axes), dims_(dims) {}

  // Checks the next row's cell; returns an empty string or what is wrong.
  std::string accept(const std::array<std::int64_t, 3>& cell) {
    if (rows_++ == 0) {
      first_ = prev_ = cell;
      return {};
    }
    for (int level = 0; level < 3; ++level) {
      if (tryStep(level, cell)) {
        prev_ = cell;
        return {};
      }
    }
    return "row breaks the dense " + orderName() + " lattice: after cell " + cellName(prev_) +
           " expected " + cellName(expectedNext()) + ", got " + cellName(cell);
  }

  // After the last row: the box dims (inferring what the rows did not show) or what is missing.
  std::string finish(std::array<std::int64_t, 3>& dims) {
    if (rows_ == 0) return "no data rows";
    fillUnknownAxes();
    for (int l = 0; l < 3; ++l) {
      const int a = axes_[l];
      dims[a] = dims_[l] ? dims_[l] : prev_[a] - first_[a] + 1;
    }
    std::uint64_t expected = 1;
    for (int a = 0; a < 3; ++a) expected *= std::uint64_t(dims[a]);
    bool atLastCorner = true;
    for (int a = 0; a < 3; ++a) atLastCorner &= prev_[a] == first_[a] + dims[a] - 1;
    if (expected != rows_ || !atLastCorner) {
      for (int l = 0; l < 3; ++l) dims_[l] = dims[axes_[l]];
      return "dense grid is incomplete: first missing cell " + cellName(expectedNext()) +
             " (a " + std::to_string(dims[0]) + "x" + std::to_string(dims[1]) + "x" +
             std::to_string(dims[2]) + " box needs " + std::to_string(expected) + " rows, found " +
             std::to_string(rows_) + ")";
    }
    return {};
  }

  std::string orderName() const {
    std::string s;
    for (int a : axes_) s += a < 0 ? '?' : "xyz"[a];
    return s;
  }

  std::array<std::int64_t, 3> firstCell() const { return first_; }

 private:
  static std::string cellName(const std::array<std::int64_t, 3>& c) {
    return "[" + std::to_string(c[0]) + ", " + std::to_string(c[1]) + ", " + std::to_string(c[2]) + "]";
  }

  // Does `cell` follow prev_ by wrapping every level below `level` and stepping `level`?
  bool tryStep(int level, const std::array<std::int64_t, 3>& cell) {
    for (int l = 0; l < level; ++l) {
      const int a = axes_[l];
      if (a < 0) return false;
      const std::int64_t end = first_[a] + dims_[l] - 1;
      if (dims_[l] ? prev_[a] != end : cell[a] != first_[a]) return false;
      if (cell[a] != first_[a]) return false;
    }
    std::array<std::int64_t, 3> base = prev_;
    for (int l = 0; l < level; ++l) base[axes_[l]] = first_[axes_[l]];
    int axis = axes_[level];
    if (axis < 0) {  // the first step on this level names its axis
      for (int a = 0; a < 3; ++a) {
        if (cell[a] == base[a] + 1 && std::find(axes_.begin(), axes_.end(), a) == axes_.end()) {
          axis = a;
        }
      }
      if (axis < 0) return false;
    } else if (dims_[level] && prev_[axis] - first_[axis] + 1 >= dims_[level]) {
      return false;
    }
    base[axis] += 1;
    if (base != cell) return false;
    if (axes_[level] < 0) axes_[level] = axis;
    for (int l = 0; l < level; ++l) {
      if (!dims_[l]) dims_[l] = prev_[axes_[l]] - first_[axes_[l]] + 1;
    }
    return true;
  }

  void fillUnknownAxes() {
    for (int l = 0; l < 3; ++l) {
      if (axes_[l] >= 0) continue;
      for (int a = 0; a < 3; ++a) {
        if (std::find(axes_.begin(), axes_.end(), a) == axes_.end()) {
          axes_[l] = a;
          break;
        }
      }
    }
  }

  std::array<std::int64_t, 3> expectedNext() {
    fillUnknownAxes();
    std::array<std::int64_t, 3> next = prev_;
    for (int l = 0; l < 3; ++l) {
      const int a = axes_[l];
      if (!dims_[l] || next[a] - first_[a] + 1 < dims_[l]) {
        next[a] += 1;
        return next;
      }
      next[a] = first_[a];
    }
    next[axes_[2]] = prev_[axes_[2]] + 1;  // beyond the box: the rows ran past its end
    return next;
  }

  std::array<int, 3> axes_;            // fastest first; -1 while unknown
  std::array<std::int64_t, 3> dims_;   // per level (same order as axes_); 0 while unknown
  std::array<std::int64_t, 3> first_{}, prev_{};
  std::uint64_t rows_ = 0;
};

std::array<int, 3> parseOrder(const std::string& order) {
  std::array<int, 3> axes{-1, -1, -1};
  if (order.empty()) return axes;
  const std::string o = lower(order);
  if (o.size() != 3 || std::set<char>(o.begin(), o.end()) != std::set<char>{'x', 'y', 'z'}) {
    throw UsageError("--order takes a permutation of xyz, fastest axis first (got '" + order + "')");
  }
  for (int l = 0; l < 3; ++l) axes[l] = o[l] - 'x';
  return axes;
}

// Cell of row `r` of a dense box without coordinates.
std::array<std::int32_t, 3> denseCell(std::uint64_t r, const std::array<int, 3>& axes,
                                      const std::array<std::int64_t, 3>& dims) {
  std::array<std::int32_t, 3> cell{};
  for (int l = 0; l < 3; ++l) {
    const std::int64_t n = dims[axes[l]];
    cell[axes[l]] = std::int32_t(r % std::uint64_t(n));
    r /= std::uint64_t(n);
  }
  return cell;
}

// ---------------------------------------------------------------------------------------------
// Building the grid in file order.

template <int NV>
using GridOf = std::conditional_t<NV == 1, openvdb::FloatGrid, openvdb::Vec3SGrid>;

template <int NV>
class GridBuilder {
 public:
  using GridT = GridOf<NV>;
  using ValueT = typename GridT::ValueType;

  explicit GridBuilder(const CsvImportOptions& opt)
      : opt_(opt),
        grid_(GridT::create(zero())),
        inactiveSeen_(openvdb::MaskGrid::create(false)),
        acc_(grid_->getAccessor()),
        inactiveSeenAcc_(inactiveSeen_->getAccessor()) {}

  // Returns an empty string or what is wrong with this cell.
  std::string add(const std::array<std::int32_t, 3>& cell, const std::array<float, NV>& v) {
    const openvdb::Coord ijk(cell[0], cell[1], cell[2]);
    ValueT value = toValue(v);
    if (acc_.isValueOn(ijk) || (anyInactiveSeen_ && inactiveSeenAcc_.isValueOn(ijk))) {
      const ValueT old = acc_.getValue(ijk);
      switch (opt_.duplicates) {
        case DuplicatePolicy::Error:
          return "duplicate cell [" + std::to_string(cell[0]) + ", " + std::to_string(cell[1]) +
                 ", " + std::to_string(cell[2]) +
                 "]: an earlier row set it already (combine with --duplicates last|sum|max)";
        case DuplicatePolicy::Last: break;
        case DuplicatePolicy::Sum: value = old + value; break;
        case DuplicatePolicy::Max: value = maxOf(old, value); break;
      }
    }
    if (isBackground(value)) {
      acc_.setValueOff(ijk, zero());
      inactiveSeenAcc_.setValueOn(ijk);
      anyInactiveSeen_ = true;
    } else {
      acc_.setValueOn(ijk, value);
    }
    return {};
  }

  typename GridT::Ptr finish() {
    openvdb::tools::prune(grid_->tree());  // constant leaves become tiles; inactive ones go
    return grid_;
  }

 private:
  static ValueT zero() { return openvdb::zeroVal<ValueT>(); }
  static ValueT toValue(const std::array<float, NV>& v) {
    if constexpr (NV == 1) return v[0];
    else return ValueT(v[0], v[1], v[2]);
  }
  static ValueT maxOf(const ValueT& a, const ValueT& b) {
    if constexpr (NV == 1) return std::max(a, b);
    else return openvdb::math::maxComponent(a, b);
  }
  bool isBackground(const ValueT& v) const {
    if constexpr (NV == 1) return std::abs(v) <= opt_.tolerance;
    else return std::abs(v[0]) <= opt_.tolerance && std::abs(v[1]) <= opt_.tolerance &&
                std::abs(v[2]) <= opt_.tolerance;
  }

  const CsvImportOptions& opt_;
  typename GridT::Ptr grid_;
  // A cell is taken when it is active, or when a row gave it a background value: then it is in
  // this mask, so duplicates are found whatever the values.
  openvdb::MaskGrid::Ptr inactiveSeen_;
  bool anyInactiveSeen_ = false;
  typename GridT::Accessor acc_;
  openvdb::MaskGrid::Accessor inactiveSeenAcc_;
};

// ---------------------------------------------------------------------------------------------
// Lattice inference for world coordinates: spacing = the smallest gap between distinct values.

double inferSpacing(std::vector<double>& values) {
  std::sort(values.begin(), values.end());
  const double range = values.back() - values.front();
  double gap = std::numeric_limits<double>::infinity();
  for (std::size_t i = 1; i < values.size(); ++i) {
    const double d = values[i] - values[i - 1];
    if (d > 1e-9 * range && d < gap) gap = d;  // closer values are one coordinate printed twice
  }
  return gap;
}

struct Header {
  std::vector<std::string> names;
  char delimiter = ',';
  std::uint64_t dataOffset = 0;   // byte offset of the first line after the header
  std::int64_t headerLine = 0;    // 1-based
};

Header readHeader(const std::filesystem::path& path, const CsvImportOptions& opt) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string() + ": cannot open: " + std::strerror(errno));
  Header h;
  std::string line;
  std::int64_t lineNo = 0;
  while (std::getline(in, line)) {
    ++lineNo;
    std::string_view view = line;
    if (lineNo == 1 && view.substr(0, 3) == "\xEF\xBB\xBF") view.remove_prefix(3);
    view = stripLine(view);
    if (isBlankLine(view)) continue;
    h.headerLine = lineNo;
    h.delimiter = opt.delimiter ? opt.delimiter : detectDelimiter(view);
    splitFields(view, h.delimiter, [&](std::size_t, const Field& f) {
      h.names.emplace_back(trimBlanks(unquote(f.text)));
      return true;
    });
    double number;
    if (!h.names.empty() && parseDouble(h.names.front(), number) &&
        std::all_of(h.names.begin(), h.names.end(), [](const std::string& n) {
          double d;
          return n.empty() || parseDouble(n, d);
        })) {
      throw InputError(FileLocation{path.string(), lineNo, 1},
                       "expected a header naming the columns, found numbers", view);
    }
    h.dataOffset = in.eof() ? std::uint64_t(std::filesystem::file_size(path))
                            : std::uint64_t(in.tellg());
    return h;
  }
  throw InputError(FileLocation{path.string(), std::max<std::int64_t>(lineNo, 1), 0},
                   lineNo == 0 ? "empty file" : "no header and no rows (only comments or blank lines)");
}

template <int NV>
CsvImportResult importWith(const std::filesystem::path& path, const CsvImportOptions& opt,
                           const Header& header, const ColumnPlan& plan) {
  const std::string file = path.string();
  const std::uint64_t fileSize = std::filesystem::file_size(path);
  const bool hasCoords = plan.coords != CoordKind::None;
  const bool dense = opt.layout == CsvLayout::Dense || (opt.layout == CsvLayout::Auto && !hasCoords);
  if (!hasCoords && !dense) {
    throw UsageError("sparse rows need coordinate columns i,j,k or x,y,z; columns seen: " +
                     joinQuoted(plan.names));
  }
  if (!hasCoords && !opt.dims) {
    throw UsageError("a dense grid without coordinate columns needs its size: --dims NX NY NZ");
  }
  if (opt.dims) {
    for (std::int64_t d : *opt.dims) {
      if (d <= 0 || d > kIndexMax) throw UsageError("--dims must be positive 32-bit sizes");
    }
  }
  std::array<int, 3> axes = parseOrder(opt.order);
  if (!hasCoords && axes[0] < 0) axes = {0, 1, 2};

  ParseSettings settings{&plan, header.delimiter, opt.allowNegative, opt.latticeTolerance, {}};
  auto locate = [&](std::int64_t line, std::size_t column) {
    return FileLocation{file, line, std::int64_t(column)};
  };

  // World coordinates: fix the lattice first, from the options or from the data.
  Vec3d spacing = opt.voxelSize.value_or(Vec3d(1, 1, 1));
  Vec3d origin = opt.origin.value_or(Vec3d(0, 0, 0));
  if (opt.cellCentered) origin += spacing * 0.5;
  if (plan.coords == CoordKind::World) {
    Lattice lattice{origin, spacing};
    if (!opt.voxelSize || !opt.origin) {
      Progress progress("csv2vdb: lattice", fileSize, "MB", 1e6, opt.quiet);
      std::array<std::unordered_set<double>, 3> distinct;
      std::int64_t lineBase = header.headerLine + 1;
      streamRows<NV>(path, header.dataOffset, settings, /*keepWorld=*/true, progress,
                     [&](Chunk<NV>& chunk) {
                       for (const auto& w : chunk.world) {
                         for (int a = 0; a < 3; ++a) distinct[a].insert(w[a]);
                       }
                       if (chunk.error) {
                         const PendingError& e = *chunk.error;
                         throw InputError(locate(lineBase + e.line, e.column), e.what, e.got);
                       }
                       lineBase += chunk.lineCount;
                     });
      if (distinct[0].empty()) {
        throw InputError(locate(header.headerLine, 0), "no data rows after the header");
      }
      Vec3d inferred(1, 1, 1);
      double finest = std::numeric_limits<double>::infinity();
      for (int a = 0; a < 3; ++a) {
        std::vector<double> values(distinct[a].begin(), distinct[a].end());
        inferred[a] = inferSpacing(values);
        finest = std::min(finest, inferred[a]);
      }
      for (int a = 0; a < 3; ++a) {  // an axis with one value takes the finest other spacing
        if (!std::isfinite(inferred[a])) inferred[a] = std::isfinite(finest) ? finest : 1.0;
      }
      // Equal spacings printed with rounding noise make one uniform voxel size.
      const double mean = (inferred[0] + inferred[1] + inferred[2]) / 3;
      if (std::abs(inferred[0] - mean) < 1e-6 * mean && std::abs(inferred[1] - mean) < 1e-6 * mean &&
          std::abs(inferred[2] - mean) < 1e-6 * mean) {
        inferred = Vec3d(mean, mean, mean);
      }
      if (!opt.voxelSize) lattice.spacing = inferred;
      if (!opt.origin) {
        for (int a = 0; a < 3; ++a) {
          lattice.origin[a] = *std::min_element(distinct[a].begin(), distinct[a].end());
        }
      } else if (opt.cellCentered) {
        lattice.origin = *opt.origin + lattice.spacing * 0.5;
      }
    }
    settings.lattice = lattice;
    spacing = lattice.spacing;
    origin = lattice.origin;
  }
  for (int a = 0; a < 3; ++a) {
    if (!(spacing[a] > 0) || !std::isfinite(spacing[a])) {
      throw UsageError("voxel size must be positive (got " + std::to_string(spacing[a]) + ")");
    }
  }

  GridBuilder<NV> builder(opt);
  std::optional<DenseOrder> order;
  std::array<std::int64_t, 3> levelDims{0, 0, 0};
  if (opt.dims && axes[0] >= 0) {
    for (int l = 0; l < 3; ++l) levelDims[l] = (*opt.dims)[axes[l]];
  }
  if (dense && hasCoords) order.emplace(axes, levelDims);

  std::uint64_t rows = 0;
  std::int64_t lineBase = header.headerLine + 1;
  std::int64_t lastLine = header.headerLine;
  const std::uint64_t denseCells =
      opt.dims ? std::uint64_t((*opt.dims)[0]) * std::uint64_t((*opt.dims)[1]) * std::uint64_t((*opt.dims)[2]) : 0;
  Progress progress("csv2vdb", fileSize, "MB", 1e6, opt.quiet);
  streamRows<NV>(path, header.dataOffset, settings, /*keepWorld=*/false, progress,
                 [&](Chunk<NV>& chunk) {
                   for (Row<NV>& row : chunk.rows) {
                     const std::int64_t line = lineBase + row.line;
                     if (!hasCoords) {
                       if (rows >= denseCells) {
                         throw InputError(locate(line, 1),
                                          "more rows than the " + std::to_string(denseCells) +
                                              " cells of the --dims box");
                       }
                       row.cell = denseCell(rows, axes, *opt.dims);
                     } else if (order) {
                       const std::array<std::int64_t, 3> cell{row.cell[0], row.cell[1], row.cell[2]};
                       if (std::string e = order->accept(cell); !e.empty()) {
                         throw InputError(locate(line, 1), e);
                       }
                     }
                     if (std::string e = builder.add(row.cell, row.value); !e.empty()) {
                       throw InputError(locate(line, 1), e);
                     }
                     ++rows;
                     lastLine = line;
                   }
                   if (chunk.error) {
                     const PendingError& e = *chunk.error;
                     throw InputError(locate(lineBase + e.line, e.column), e.what, e.got);
                   }
                   lineBase += chunk.lineCount;
                 });
  progress.finish();
  if (rows == 0) throw InputError(locate(header.headerLine, 0), "no data rows after the header");

  std::string layout = "sparse";
  if (!hasCoords) {
    if (rows < denseCells) {
      const auto c = denseCell(rows, axes, *opt.dims);
      throw InputError(locate(lastLine, 0),
                       "dense grid is incomplete: first missing cell [" + std::to_string(c[0]) +
                           ", " + std::to_string(c[1]) + ", " + std::to_string(c[2]) + "] (" +
                           std::to_string(denseCells) + " cells, " + std::to_string(rows) + " rows)");
    }
  }
  if (dense) {
    std::array<std::int64_t, 3> dims = opt.dims.value_or(std::array<std::int64_t, 3>{});
    if (order) {
      if (std::string e = order->finish(dims); !e.empty()) throw InputError(locate(lastLine, 0), e);
      if (opt.dims && dims != *opt.dims) {
        throw InputError(locate(lastLine, 0), "the rows form a " + std::to_string(dims[0]) + "x" +
                                                  std::to_string(dims[1]) + "x" +
                                                  std::to_string(dims[2]) + " box, not the --dims box");
      }
      layout = "dense " + order->orderName();
    } else {
      layout = std::string("dense ") + "xyz"[axes[0]] + "xyz"[axes[1]] + "xyz"[axes[2]];
    }
    layout += " " + std::to_string(dims[0]) + "x" + std::to_string(dims[1]) + "x" + std::to_string(dims[2]);
  }

  auto grid = builder.finish();
  grid->setName(opt.gridName);
  auto transform = openvdb::math::Transform::createLinearTransform(1.0);
  transform->preScale(openvdb::Vec3d(spacing.x, spacing.y, spacing.z));
  transform->postTranslate(openvdb::Vec3d(origin.x, origin.y, origin.z));
  grid->setTransform(transform);

  CsvImportResult result;
  result.grid = grid;
  result.rows = rows;
  result.columnMapping = plan.mapping;
  result.layout = layout;
  return result;
}

}  // namespace

DuplicatePolicy parseDuplicatePolicy(const std::string& name) {
  if (name == "error") return DuplicatePolicy::Error;
  if (name == "last") return DuplicatePolicy::Last;
  if (name == "sum") return DuplicatePolicy::Sum;
  if (name == "max") return DuplicatePolicy::Max;
  throw UsageError("--duplicates takes error, last, sum or max (got '" + name + "')");
}

CsvImportResult importCsv(const std::filesystem::path& path, const CsvImportOptions& opt) {
  initializeVdb();
  if (!std::filesystem::is_regular_file(path)) {
    throw InputError(path.string() + ": no such file");
  }
  const Header header = readHeader(path, opt);
  const ColumnPlan plan =
      planColumns(header.names, opt, FileLocation{path.string(), header.headerLine, 1});
  return plan.valueColumns.size() == 1 ? importWith<1>(path, opt, header, plan)
                                       : importWith<3>(path, opt, header, plan);
}

}  // namespace molten
