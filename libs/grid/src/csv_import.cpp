#include "molten/grid/csv_import.h"

#include <openvdb/openvdb.h>
#include <openvdb/tools/Prune.h>
#include <tbb/parallel_pipeline.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <mutex>

#include "csv_columns.h"
#include "csv_dense_order.h"
#include "csv_fields.h"
#include "csv_lattice.h"
#include "csv_rows.h"
#include "molten/core/error.h"
#include "molten/core/progress.h"
#include "molten/grid/vdb_io.h"

// The importer driver: the header's plan, the lattice of world coordinates, and the grid built
// in file order from chunks parsed in parallel.

namespace molten {

namespace {

using namespace csv;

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
    } else {
      ++cellsNamed_;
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

  std::uint64_t cellsNamed() const { return cellsNamed_; }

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
  std::uint64_t cellsNamed_ = 0;  // distinct cells the rows named
  typename GridT::Accessor acc_;
  openvdb::MaskGrid::Accessor inactiveSeenAcc_;
};

// ---------------------------------------------------------------------------------------------
// Streaming: chunks read in order, parsed in parallel, consumed in file order.

// Streams the data rows of `path` through parse (parallel) and consume (serial, file order).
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
            if (!reader.next(chunk->text)) {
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
                                               consumed += chunk->text.size;
                                               progress.set(consumed);
                                               std::lock_guard lock(idleMutex);
                                               idle.push_back(chunk);
                                             }));
}

// ---------------------------------------------------------------------------------------------
// The importer.

struct Layout {
  bool hasCoords = false;
  bool dense = false;
  std::array<int, 3> axes{-1, -1, -1};  // dense order, fastest first; -1 while unknown
};

Layout chooseLayout(const ColumnPlan& plan, const CsvImportOptions& opt) {
  Layout layout;
  layout.hasCoords = plan.coords != CoordKind::None;
  layout.dense = opt.layout == CsvLayout::Dense || (opt.layout == CsvLayout::Auto && !layout.hasCoords);
  if (!layout.hasCoords && !layout.dense) {
    throw UsageError("sparse rows need coordinate columns i,j,k or x,y,z; columns seen: " +
                     joinQuoted(plan.names));
  }
  if (!layout.hasCoords && !opt.dims) {
    throw UsageError("a dense grid without coordinate columns needs its size: --dims NX NY NZ");
  }
  if (opt.dims) {
    for (std::int64_t d : *opt.dims) {
      if (d <= 0 || d > kIndexMax) throw UsageError("--dims must be positive 32-bit sizes");
    }
  }
  layout.axes = parseOrder(opt.order);
  if (!layout.hasCoords && layout.axes[0] < 0) layout.axes = {0, 1, 2};
  return layout;
}

struct Source {
  std::filesystem::path path;
  std::string file;
  std::uint64_t size = 0;
  Header header;

  FileLocation at(std::int64_t line, std::size_t column) const {
    return FileLocation{file, line, std::int64_t(column)};
  }
};

template <int NV>
[[noreturn]] void throwChunkError(const Source& src, const Chunk<NV>& chunk, std::int64_t lineBase) {
  const PendingError& e = *chunk.error;
  throw InputError(src.at(lineBase + e.line, e.column), e.what, e.got);
}

// The lattice world coordinates snap to: as the options give it, or inferred in a first pass.
template <int NV>
InferredLattice fixLattice(const Source& src, const ParseSettings& settings,
                           const CsvImportOptions& opt) {
  if (opt.voxelSize && opt.origin) {
    InferredLattice given;
    given.lattice.spacing = *opt.voxelSize;
    given.lattice.origin = *opt.origin + (opt.cellCentered ? *opt.voxelSize * 0.5 : Vec3d(0, 0, 0));
    return given;
  }
  Progress progress("csv2vdb: lattice", src.size, "MB", 1e6, opt.quiet);
  DistinctCoordinates distinct;
  std::int64_t lineBase = src.header.line + 1;
  streamRows<NV>(src.path, src.header.dataOffset, settings, /*keepWorld=*/true, progress,
                 [&](Chunk<NV>& chunk) {
                   for (const auto& w : chunk.world) distinct.add(w);
                   if (chunk.error) throwChunkError(src, chunk, lineBase);
                   lineBase += chunk.lineCount;
                 });
  if (distinct.empty()) throw InputError(src.at(src.header.line, 0), "no data rows after the header");
  return inferLattice(distinct, opt);
}

struct BuiltRows {
  std::uint64_t rows = 0;
  std::int64_t lastLine = 0;
  std::optional<DenseOrder> order;  // dense rows with coordinates: the order they walked
};

// Inserts every row into `builder` in file order; errors name the row.
template <int NV>
BuiltRows buildRows(const Source& src, const ParseSettings& settings, const Layout& layout,
                    const CsvImportOptions& opt, GridBuilder<NV>& builder) {
  BuiltRows built;
  built.lastLine = src.header.line;
  std::array<std::int64_t, 3> levelDims{0, 0, 0};
  if (opt.dims && layout.axes[0] >= 0) {
    for (int l = 0; l < 3; ++l) levelDims[l] = (*opt.dims)[layout.axes[l]];
  }
  if (layout.dense && layout.hasCoords) built.order.emplace(layout.axes, levelDims);
  const std::uint64_t denseCells =
      opt.dims ? std::uint64_t((*opt.dims)[0]) * std::uint64_t((*opt.dims)[1]) * std::uint64_t((*opt.dims)[2]) : 0;

  std::int64_t lineBase = src.header.line + 1;
  Progress progress("csv2vdb", src.size, "MB", 1e6, opt.quiet);
  streamRows<NV>(src.path, src.header.dataOffset, settings, /*keepWorld=*/false, progress,
                 [&](Chunk<NV>& chunk) {
                   for (Row<NV>& row : chunk.rows) {
                     const std::int64_t line = lineBase + row.line;
                     if (!layout.hasCoords) {
                       if (built.rows >= denseCells) {
                         throw InputError(src.at(line, 1), "more rows than the " + std::to_string(denseCells) +
                                                               " cells of the --dims box");
                       }
                       row.cell = denseCell(built.rows, layout.axes, *opt.dims);
                     } else if (built.order) {
                       const std::array<std::int64_t, 3> cell{row.cell[0], row.cell[1], row.cell[2]};
                       if (std::string e = built.order->accept(cell); !e.empty()) {
                         throw InputError(src.at(line, 1), e);
                       }
                     }
                     if (std::string e = builder.add(row.cell, row.value); !e.empty()) {
                       throw InputError(src.at(line, 1), e);
                     }
                     ++built.rows;
                     built.lastLine = line;
                   }
                   if (chunk.error) throwChunkError(src, chunk, lineBase);
                   lineBase += chunk.lineCount;
                 });
  progress.finish();
  if (built.rows == 0) throw InputError(src.at(src.header.line, 0), "no data rows after the header");
  return built;
}

std::string boxName(const std::array<std::int64_t, 3>& d) {
  return std::to_string(d[0]) + "x" + std::to_string(d[1]) + "x" + std::to_string(d[2]);
}

// "sparse" or "dense ORDER NXxNYxNZ", after checking that a dense box is complete.
std::string checkLayout(const Source& src, const Layout& layout, const CsvImportOptions& opt,
                        BuiltRows& built) {
  if (!layout.dense) return "sparse";
  const auto& axes = layout.axes;
  if (!layout.hasCoords) {
    const std::array<std::int64_t, 3>& dims = *opt.dims;
    const std::uint64_t cells = std::uint64_t(dims[0]) * std::uint64_t(dims[1]) * std::uint64_t(dims[2]);
    if (built.rows < cells) {
      const auto c = denseCell(built.rows, axes, dims);
      throw InputError(src.at(built.lastLine, 0),
                       "dense grid is incomplete: first missing cell [" + std::to_string(c[0]) +
                           ", " + std::to_string(c[1]) + ", " + std::to_string(c[2]) + "] (" +
                           std::to_string(cells) + " cells, " + std::to_string(built.rows) + " rows)");
    }
    return std::string("dense ") + "xyz"[axes[0]] + "xyz"[axes[1]] + "xyz"[axes[2]] + " " + boxName(dims);
  }
  std::array<std::int64_t, 3> dims{};
  if (std::string e = built.order->finish(dims); !e.empty()) throw InputError(src.at(built.lastLine, 0), e);
  if (opt.dims && dims != *opt.dims) {
    throw InputError(src.at(built.lastLine, 0), "the rows form a " + boxName(dims) + " box, not the --dims box");
  }
  return "dense " + built.order->orderName() + " " + boxName(dims);
}

template <int NV>
CsvImportResult importWith(const Source& src, const CsvImportOptions& opt, const ColumnPlan& plan) {
  const Layout layout = chooseLayout(plan, opt);
  ParseSettings settings{&plan, src.header.delimiter, opt.decimalComma, opt.allowNegative,
                         opt.latticeTolerance, {}};
  CsvImportResult result;
  InferredLattice lattice;
  lattice.lattice.spacing = opt.voxelSize.value_or(Vec3d(1, 1, 1));
  lattice.lattice.origin = opt.origin.value_or(Vec3d(0, 0, 0));
  if (opt.cellCentered) lattice.lattice.origin += lattice.lattice.spacing * 0.5;
  if (plan.coords == CoordKind::World) {
    lattice = fixLattice<NV>(src, settings, opt);
    settings.lattice = lattice.lattice;
    if (!lattice.spacingWarning.empty()) result.warnings.push_back(src.file + ": warning: " + lattice.spacingWarning);
  }
  const Vec3d& spacing = lattice.lattice.spacing;
  for (int a = 0; a < 3; ++a) {
    if (!(spacing[a] > 0) || !std::isfinite(spacing[a])) {
      throw UsageError("voxel size must be positive (got " + std::to_string(spacing[a]) + ")");
    }
  }

  GridBuilder<NV> builder(opt);
  BuiltRows built = buildRows<NV>(src, settings, layout, opt, builder);
  result.layout = checkLayout(src, layout, opt, built);
  if (plan.coords == CoordKind::World) {
    if (std::string w = sparseBoxWarning(lattice, builder.cellsNamed()); !w.empty()) {
      result.warnings.push_back(src.file + ": warning: " + w);
    }
  }

  auto grid = builder.finish();
  const GridNaming naming = chooseGridName(plan, opt);
  grid->setName(naming.name);
  auto transform = openvdb::math::Transform::createLinearTransform(1.0);
  transform->preScale(openvdb::Vec3d(spacing.x, spacing.y, spacing.z));
  const Vec3d& origin = lattice.lattice.origin;
  transform->postTranslate(openvdb::Vec3d(origin.x, origin.y, origin.z));
  grid->setTransform(transform);

  result.grid = grid;
  result.rows = built.rows;
  result.columnMapping = plan.mapping;
  result.gridNaming = "'" + naming.name + "', " + naming.why;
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
  Source src{path, path.string(), std::uint64_t(std::filesystem::file_size(path)), readHeader(path, opt)};
  if (opt.decimalComma && src.header.delimiter == ',') {
    throw UsageError("--decimal-comma needs a delimiter other than ',' (" + src.file +
                     " is comma-separated; semicolons usually go with decimal commas)");
  }
  const ColumnPlan plan = planColumns(src.header.names, opt, src.at(src.header.line, 1));
  return plan.valueColumns.size() == 1 ? importWith<1>(src, opt, plan) : importWith<3>(src, opt, plan);
}

}  // namespace molten
