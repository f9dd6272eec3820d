#include "molten/grid/csv_import.h"

#include <openvdb/openvdb.h>
#include <openvdb/tools/Prune.h>
#include <tbb/parallel_pipeline.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <mutex>
#include <optional>
#include <set>

#include "csv_columns.h"
#include "csv_dense_order.h"
#include "csv_fields.h"
#include "csv_lattice.h"
#include "csv_rows.h"
#include "molten/core/error.h"
#include "molten/core/progress.h"
#include "molten/grid/vdb_io.h"

// The importer driver: the header's plan, the lattice of world coordinates, and the grid: each
// chunk of the file parsed and built in parallel, the chunks' grids merged in file order.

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

  // Moves the cells of `part`, built from `rows` (the next run of the file), into this grid.
  // Leaves where both name a cell are rebuilt here from those rows in file order instead, so
  // duplicates combine, and are reported, exactly as in one serial pass. Returns the index of
  // the row at fault, with `error` saying what is wrong.
  std::optional<std::size_t> absorb(GridBuilder& part, const std::vector<Row<NV>>& rows,
                                    std::string& error) {
    std::set<openvdb::Coord> shared;  // origins of leaves where both grids name a cell
    for (const openvdb::Coord& origin : part.leafOrigins()) {
      LeafT* theirs = part.grid_->tree().probeLeaf(origin);
      MaskLeafT* theirSeen = part.inactiveSeen_->tree().probeLeaf(origin);
      LeafT* ours = acc_.probeLeaf(origin);
      MaskLeafT* ourSeen = inactiveSeenAcc_.probeLeaf(origin);
      const MaskT named = namedIn(theirs, theirSeen);
      if (!(named & namedIn(ours, ourSeen)).isOff()) {
        shared.insert(origin);
        continue;
      }
      cellsNamed_ += named.countOn();
      if (theirs && !ours) {
        grid_->tree().addLeaf(part.grid_->tree().template stealNode<LeafT>(origin, zero(), false));
      } else if (theirs) {
        for (auto v = theirs->cbeginValueOn(); v; ++v) ours->setValueOn(v.pos(), *v);
      }
      if (theirSeen && !ourSeen) {
        inactiveSeen_->tree().addLeaf(
            part.inactiveSeen_->tree().template stealNode<MaskLeafT>(origin, false, false));
      } else if (theirSeen) {
        ourSeen->getValueMask() |= theirSeen->getValueMask();
      }
      anyInactiveSeen_ |= theirSeen != nullptr;
    }
    if (shared.empty()) return std::nullopt;
    for (std::size_t r = 0; r < rows.size(); ++r) {
      const openvdb::Coord ijk(rows[r].cell[0], rows[r].cell[1], rows[r].cell[2]);
      if (!shared.count(ijk & ~int(LeafT::DIM - 1))) continue;
      error = add(rows[r].cell, rows[r].value);
      if (!error.empty()) return r;
    }
    return std::nullopt;
  }

  typename GridT::Ptr finish() {
    openvdb::tools::prune(grid_->tree());  // constant leaves become tiles; inactive ones go
    return grid_;
  }

 private:
  using LeafT = typename GridT::TreeType::LeafNodeType;
  using MaskLeafT = openvdb::MaskTree::LeafNodeType;
  using MaskT = typename LeafT::NodeMaskType;

  static MaskT namedIn(const LeafT* values, const MaskLeafT* seen) {
    MaskT named;
    if (values) named = values->getValueMask();
    if (seen) named |= seen->getValueMask();
    return named;
  }

  std::vector<openvdb::Coord> leafOrigins() const {
    std::vector<openvdb::Coord> origins;
    for (auto leaf = grid_->tree().cbeginLeaf(); leaf; ++leaf) origins.push_back(leaf->origin());
    for (auto leaf = inactiveSeen_->tree().cbeginLeaf(); leaf; ++leaf) {
      if (!grid_->tree().probeConstLeaf(leaf->origin())) origins.push_back(leaf->origin());
    }
    return origins;
  }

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
// Streaming: chunks read in order, parsed (and their grids built) in parallel, combined in file
// order. At most tokens() chunks are in flight, so memory stays flat whatever the file size.

template <int NV>
struct Piece {
  ChunkReader::Range range;
  Chunk<NV> chunk;
  std::int64_t firstLine = 0;             // absolute line number of the chunk's first line
  std::unique_ptr<GridBuilder<NV>> part;  // the chunk's rows as a grid of their own
};

// Pooled pieces, so buffers are allocated (and their pages faulted in) once, not per chunk.
template <int NV>
class PiecePool {
 public:
  Piece<NV>* acquire() {
    std::lock_guard lock(mutex_);
    if (idle_.empty()) {
      all_.push_back(std::make_unique<Piece<NV>>());
      idle_.push_back(all_.back().get());
    }
    Piece<NV>* piece = idle_.back();
    idle_.pop_back();
    return piece;
  }
  void release(Piece<NV>* piece) {
    std::lock_guard lock(mutex_);
    idle_.push_back(piece);
  }

 private:
  std::mutex mutex_;
  std::vector<std::unique_ptr<Piece<NV>>> all_;
  std::vector<Piece<NV>*> idle_;
};

std::size_t tokens() { return 2 * std::size_t(tbb::this_task_arena::max_concurrency()); }

// First stage: the next byte range, in file order.
template <int NV>
auto rangeStage(ChunkReader& reader, PiecePool<NV>& pool) {
  return tbb::make_filter<void, Piece<NV>*>(
      tbb::filter_mode::serial_in_order, [&](tbb::flow_control& fc) -> Piece<NV>* {
        Piece<NV>* piece = pool.acquire();
        if (!reader.next(piece->range)) {
          pool.release(piece);
          fc.stop();
          return nullptr;
        }
        return piece;
      });
}

// Reads the lines of the piece's range and parses them.
template <int NV>
auto parseStage(const ChunkReader& reader, const ParseSettings& settings, bool keepWorld) {
  return tbb::make_filter<Piece<NV>*, Piece<NV>*>(
      tbb::filter_mode::parallel, [&reader, &settings, keepWorld](Piece<NV>* piece) {
        reader.read(piece->range, piece->chunk.text);
        parseChunk<NV>(piece->chunk, settings, keepWorld);
        return piece;
      });
}

// Ends a chunk's rows at row `r`, which is at fault: errors are reported in file order, after
// everything before them has been checked.
template <int NV>
void cutAt(Chunk<NV>& chunk, std::size_t r, std::string what) {
  chunk.error = PendingError{chunk.rows[r].line, 1, std::move(what), {}};
  chunk.rows.resize(r);
}

// ---------------------------------------------------------------------------------------------
// The importer.

constexpr const char* kNoRows = "no data rows after the header";

std::uint64_t cellsOf(const std::array<std::int64_t, 3>& dims) {
  return std::uint64_t(dims[0]) * std::uint64_t(dims[1]) * std::uint64_t(dims[2]);
}

struct Layout {
  bool hasCoords = false;
  bool dense = false;
  std::array<int, 3> axes{-1, -1, -1};  // dense order, fastest first; -1 while unknown
};

Layout chooseLayout(const ColumnPlan& plan, const CsvImportOptions& opt) {
  Layout layout;
  layout.hasCoords = plan.coords != CoordKind::None;
  layout.dense =
      opt.layout == CsvLayout::Dense || (opt.layout == CsvLayout::Auto && !layout.hasCoords);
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
[[noreturn]] void throwChunkError(const Source& src, const Chunk<NV>& chunk,
                                  std::int64_t firstLine) {
  const PendingError& e = *chunk.error;
  throw InputError(src.at(firstLine + e.line, e.column), e.what, e.got);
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
  std::int64_t firstLine = src.header.line + 1;
  std::uint64_t consumed = 0;
  ChunkReader reader(src.path, src.header.dataOffset);
  PiecePool<NV> pool;
  tbb::parallel_pipeline(
      tokens(), rangeStage(reader, pool) & parseStage<NV>(reader, settings, /*keepWorld=*/true) &
                    tbb::make_filter<Piece<NV>*, void>(
                        tbb::filter_mode::serial_in_order, [&](Piece<NV>* piece) {
                          const Chunk<NV>& chunk = piece->chunk;
                          for (const auto& w : chunk.world) distinct.add(w);
                          if (chunk.error) throwChunkError(src, chunk, firstLine);
                          firstLine += chunk.lineCount;
                          progress.set(consumed += piece->range.end - piece->range.begin);
                          pool.release(piece);
                        }));
  if (distinct.empty()) throw InputError(src.at(src.header.line, 0), kNoRows);
  return inferLattice(distinct, opt);
}

// Gives each row its cell and checks the order of dense rows, in file order; counts the rows.
template <int NV>
class RowPlacer {
 public:
  std::uint64_t rows = 0;
  std::int64_t lastLine;
  std::optional<DenseOrder> order;  // dense rows with coordinates: the order they walked

  RowPlacer(const Layout& layout, const CsvImportOptions& opt, std::int64_t headerLine)
      : lastLine(headerLine), layout_(layout), opt_(opt), firstLine_(headerLine + 1) {
    std::array<std::int64_t, 3> levelDims{0, 0, 0};
    if (opt.dims && layout.axes[0] >= 0) {
      for (int l = 0; l < 3; ++l) levelDims[l] = (*opt.dims)[layout.axes[l]];
    }
    if (layout.dense && layout.hasCoords) order.emplace(layout.axes, levelDims);
    if (opt.dims) denseCells_ = cellsOf(*opt.dims);
  }

  void place(Piece<NV>& piece) {
    piece.firstLine = firstLine_;
    Chunk<NV>& chunk = piece.chunk;
    for (std::size_t r = 0; r < chunk.rows.size(); ++r) {
      Row<NV>& row = chunk.rows[r];
      if (!layout_.hasCoords) {
        if (rows >= denseCells_) {
          return cutAt(chunk, r, "more rows than the " + std::to_string(denseCells_) +
                                     " cells of the --dims box");
        }
        row.cell = denseCell(rows, layout_.axes, *opt_.dims);
      } else if (order) {
        const std::array<std::int64_t, 3> cell{row.cell[0], row.cell[1], row.cell[2]};
        if (std::string e = order->accept(cell); !e.empty()) return cutAt(chunk, r, std::move(e));
      }
      ++rows;
      lastLine = firstLine_ + row.line;
    }
    firstLine_ += chunk.lineCount;
  }

 private:
  const Layout& layout_;
  const CsvImportOptions& opt_;
  std::uint64_t denseCells_ = 0;
  std::int64_t firstLine_;
};

// Builds `chunk`'s rows into a grid of their own, ending them at a duplicate cell.
template <int NV>
void buildPart(Piece<NV>& piece, const CsvImportOptions& opt) {
  piece.part = std::make_unique<GridBuilder<NV>>(opt);
  Chunk<NV>& chunk = piece.chunk;
  for (std::size_t r = 0; r < chunk.rows.size(); ++r) {
    if (std::string e = piece.part->add(chunk.rows[r].cell, chunk.rows[r].value); !e.empty()) {
      return cutAt(chunk, r, std::move(e));
    }
  }
}

// Builds every row into `builder` in file order; errors name the first row at fault.
template <int NV>
RowPlacer<NV> buildRows(const Source& src, const ParseSettings& settings, const Layout& layout,
                        const CsvImportOptions& opt, GridBuilder<NV>& builder) {
  RowPlacer<NV> placer(layout, opt, src.header.line);
  Progress progress("csv2vdb", src.size, "MB", 1e6, opt.quiet);
  std::uint64_t consumed = 0;
  ChunkReader reader(src.path, src.header.dataOffset);
  PiecePool<NV> pool;
  const auto stage = [](tbb::filter_mode mode, auto&& work) {
    return tbb::make_filter<Piece<NV>*, Piece<NV>*>(mode, [work](Piece<NV>* piece) {
      work(*piece);
      return piece;
    });
  };
  tbb::parallel_pipeline(
      tokens(),
      rangeStage(reader, pool) & parseStage<NV>(reader, settings, /*keepWorld=*/false) &
          stage(tbb::filter_mode::serial_in_order, [&](Piece<NV>& piece) { placer.place(piece); }) &
          stage(tbb::filter_mode::parallel, [&](Piece<NV>& piece) { buildPart(piece, opt); }) &
          tbb::make_filter<Piece<NV>*, void>(tbb::filter_mode::serial_in_order, [&](Piece<NV>* piece) {
            const Chunk<NV>& chunk = piece->chunk;
            std::string e;
            if (const auto r = builder.absorb(*piece->part, chunk.rows, e)) {
              throw InputError(src.at(piece->firstLine + chunk.rows[*r].line, 1), e);
            }
            piece->part.reset();
            if (chunk.error) throwChunkError(src, chunk, piece->firstLine);
            progress.set(consumed += piece->range.end - piece->range.begin);
            pool.release(piece);
          }));
  progress.finish();
  if (placer.rows == 0) throw InputError(src.at(src.header.line, 0), kNoRows);
  return placer;
}

std::string boxName(const std::array<std::int64_t, 3>& d) {
  return std::to_string(d[0]) + "x" + std::to_string(d[1]) + "x" + std::to_string(d[2]);
}

// "sparse" or "dense ORDER NXxNYxNZ", after checking that a dense box is complete.
template <int NV>
std::string checkLayout(const Source& src, const Layout& layout, const CsvImportOptions& opt,
                        RowPlacer<NV>& built) {
  if (!layout.dense) return "sparse";
  const auto& axes = layout.axes;
  if (!layout.hasCoords) {
    const std::array<std::int64_t, 3>& dims = *opt.dims;
    const std::uint64_t cells = cellsOf(dims);
    if (built.rows < cells) {
      const auto c = denseCell(built.rows, axes, dims);
      throw InputError(src.at(built.lastLine, 0),
                       "dense grid is incomplete: first missing cell [" + std::to_string(c[0]) +
                           ", " + std::to_string(c[1]) + ", " + std::to_string(c[2]) + "] (" +
                           std::to_string(cells) + " cells, " + std::to_string(built.rows) + " rows)");
    }
    return std::string("dense ") + "xyz"[axes[0]] + "xyz"[axes[1]] + "xyz"[axes[2]] + " " +
           boxName(dims);
  }
  std::array<std::int64_t, 3> dims{};
  if (std::string e = built.order->finish(dims); !e.empty()) {
    throw InputError(src.at(built.lastLine, 0), e);
  }
  if (opt.dims && dims != *opt.dims) {
    throw InputError(src.at(built.lastLine, 0),
                     "the rows form a " + boxName(dims) + " box, not the --dims box");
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
    if (!lattice.spacingWarning.empty()) {
      result.warnings.push_back(src.file + ": warning: " + lattice.spacingWarning);
    }
  }
  const Vec3d& spacing = lattice.lattice.spacing;
  for (int a = 0; a < 3; ++a) {
    if (!(spacing[a] > 0) || !std::isfinite(spacing[a])) {
      throw UsageError("voxel size must be positive (got " + std::to_string(spacing[a]) + ")");
    }
  }

  GridBuilder<NV> builder(opt);
  RowPlacer<NV> built = buildRows<NV>(src, settings, layout, opt, builder);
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
  Source src{path, path.string(), std::uint64_t(std::filesystem::file_size(path)),
             readHeader(path, opt)};
  if (opt.decimalComma && src.header.delimiter == ',') {
    throw UsageError("--decimal-comma needs a delimiter other than ',' (" + src.file +
                     " is comma-separated; semicolons usually go with decimal commas)");
  }
  const ColumnPlan plan = planColumns(src.header.names, opt, src.at(src.header.line, 1));
  return plan.valueColumns.size() == 1 ? importWith<1>(src, opt, plan)
                                       : importWith<3>(src, opt, plan);
}

}  // namespace molten
