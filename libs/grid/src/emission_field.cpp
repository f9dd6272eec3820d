#include "molten/grid/emission_field.h"

#include <openvdb/math/DDA.h>
#include <openvdb/math/Ray.h>
#include <openvdb/openvdb.h>
#include <tbb/enumerable_thread_specific.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "molten/core/error.h"

namespace molten {

LineIntegrator parseLineIntegrator(std::string_view name, int steps) {
  if (steps < 1) {
    throw UsageError("line integrator steps must be at least 1 (got " + std::to_string(steps) + ")");
  }
  for (LineMethod m : {LineMethod::Midpoint, LineMethod::Exact, LineMethod::Stratified}) {
    if (name == lineMethodName(m)) return {m, steps};
  }
  throw UsageError("unknown line integrator '" + std::string(name) +
                   "'; choose midpoint, exact or stratified");
}

std::string_view lineMethodName(LineMethod method) {
  switch (method) {
    case LineMethod::Midpoint: return "midpoint";
    case LineMethod::Exact: return "exact";
    case LineMethod::Stratified: return "stratified";
  }
  return "?";
}

namespace {

using openvdb::Coord;
using openvdb::CoordBBox;
using RayT = openvdb::math::Ray<double>;
using MaskTree = openvdb::MaskTree;
using MaskAccessor = openvdb::tree::ValueAccessor<const MaskTree, false>;
// Hierarchical DDA from the root's children down to leaves: it reports the stretches of a ray
// that lie in existing leaves (or active tiles) and steps over empty nodes at their own size.
using Hdda = openvdb::math::VolumeHDDA<MaskTree, RayT, MaskTree::RootNodeType::ChildNodeType::LEVEL>;

constexpr double kInfinity = std::numeric_limits<double>::infinity();
// Cells that the exact walk locates and prefetches ahead of integrating them: enough to cover a
// memory latency of ~0.5 µs (measured on a loaded 2-core machine) at ~25 ns per cell.
constexpr unsigned kLead = 32;

// Affine map world -> index space: x = A·p + b (rows of A).
struct AffineToIndex {
  std::array<Vec3d, 3> row;
  Vec3d offset;
  Vec3d point(const Vec3d& p) const {
    return {dot(row[0], p) + offset.x, dot(row[1], p) + offset.y, dot(row[2], p) + offset.z};
  }
  Vec3d vector(const Vec3d& v) const { return {dot(row[0], v), dot(row[1], v), dot(row[2], v)}; }
};

template <typename V> struct Channels;
template <> struct Channels<float> {
  static constexpr int count = 1;
  static double get(float v, int) { return v; }
};
template <> struct Channels<openvdb::Vec3f> {
  static constexpr int count = 3;
  static double get(const openvdb::Vec3f& v, int c) { return v[c]; }
};

// Where the values of each 8³ leaf are, in a dense array over the box of leaves that the walk
// can read: one load per leaf that the DDA enters, where a lookup in the tree chains three
// loads (an internal node's child mask, its child table, the leaf's buffer pointer) that all
// miss the cache on a random chord. A tile or the background stands in as its one value in the
// tree, flagged in the pointer's low bit (values are at least 4-byte aligned). A box of more
// than kMaxEntries leaves keeps the tree lookup.
template <typename TreeT>
class LeafTable {
 public:
  using ValueT = typename TreeT::ValueType;
  static constexpr std::size_t kMaxEntries = std::size_t(1) << 22;  // 32 MiB of entries

  LeafTable() = default;
  // Leaves with origins in [lo, hi] (multiples of 8).
  LeafTable(const TreeT& tree, const Coord& lo, const Coord& hi) : lo_(lo) {
    for (int a = 0; a < 3; ++a) dims_[a] = std::size_t((hi[a] - lo[a]) / 8 + 1);
    const std::size_t entries = dims_[0] * dims_[1] * dims_[2];
    if (entries > kMaxEntries) return;
    entries_.resize(entries);
    openvdb::tree::ValueAccessor<const TreeT, false> accessor(tree);
    std::size_t i = 0;
    for (std::size_t x = 0; x < dims_[0]; ++x) {
      for (std::size_t y = 0; y < dims_[1]; ++y) {
        for (std::size_t z = 0; z < dims_[2]; ++z) {
          const Coord o = lo.offsetBy(int(8 * x), int(8 * y), int(8 * z));
          if (const auto* leaf = accessor.probeConstLeaf(o)) {
            entries_[i++] = reinterpret_cast<std::uintptr_t>(leaf->buffer().data());
          } else {
            entries_[i++] = reinterpret_cast<std::uintptr_t>(&accessor.getValue(o)) | 1;
          }
        }
      }
    }
  }

  // The leaf at `origin`: its values and the index mask (511 for a leaf's buffer, 0 for a
  // single value); false outside the table.
  bool find(const Coord& origin, const ValueT*& data, int& mask) const {
    std::size_t index = 0;
    for (int a = 0; a < 3; ++a) {
      const std::size_t cell = std::size_t(std::int64_t(origin[a] - lo_[a]) >> 3);
      if (cell >= dims_[a] || entries_.empty()) return false;  // also below lo: wraps to huge
      index = index * dims_[a] + cell;
    }
    const std::uintptr_t entry = entries_[index];
    data = reinterpret_cast<const ValueT*>(entry & ~std::uintptr_t(1));
    mask = entry & 1 ? 0 : 511;
    return true;
  }

 private:
  Coord lo_;
  std::size_t dims_[3] = {0, 0, 0};
  std::vector<std::uintptr_t> entries_;
};

// The 8 values of the dual cells of one 8³ block, read straight from the leaf buffers. Dual cell
// c reads voxels c..c+1, so a block with origin o reads the leaves ("slots") o + {0, 8}³: slot
// 4·sx + 2·sy + sz. Slots are looked up when a cell first needs them; a tile or the background
// stands in as its one value in the tree, read with index mask 0.
template <typename TreeT>
class BlockReader {
 public:
  using ValueT = typename TreeT::ValueType;
  static constexpr int C = Channels<ValueT>::count;

  BlockReader(const TreeT& tree, const LeafTable<TreeT>& table) : accessor_(tree), table_(&table) {}
  BlockReader(const BlockReader& o) : accessor_(o.accessor_.tree()), table_(o.table_) {}

  // Makes the block at `origin` (a multiple of 8) the current one.
  void enter(const Coord& origin) {
    block_ = origin;
    resolved_ = 0;
  }
  const Coord& block() const { return block_; }

  // corner[k]: where corner k = 4·dx + 2·dy + dz of the dual cell (lx, ly, lz) of the current
  // block is stored. No branches per corner: which slot and offset a corner takes depends only
  // on whether its cell sits in the last layer of an axis.
  [[gnu::always_inline]] void locate(int lx, int ly, int lz, const ValueT* corner[8]) {
    const int last = (lx == 7) << 2 | (ly == 7) << 1 | (lz == 7);  // the high slot per axis
    const unsigned needed = kSlotsWithin[last];
    if (needed & ~resolved_) [[unlikely]] resolve(needed & ~resolved_);
    const int offX[2] = {lx << 6, ((lx + 1) & 7) << 6}, offY[2] = {ly << 3, ((ly + 1) & 7) << 3};
    const int offZ[2] = {lz, (lz + 1) & 7};
#pragma GCC unroll 8
    for (int k = 0; k < 8; ++k) {
      const int dx = k >> 2, dy = (k >> 1) & 1, dz = k & 1;
      const int s = last & ((dx << 2) | (dy << 1) | dz);
      corner[k] = data_[s] + ((offX[dx] + offY[dy] + offZ[dz]) & mask_[s]);
    }
  }

  // out[c][k]: channel c at corner k (as located above).
  [[gnu::always_inline]] static void load(const ValueT* const corner[8], double out[C][8]) {
#pragma GCC unroll 8
    for (int k = 0; k < 8; ++k) {
      for (int c = 0; c < C; ++c) out[c][k] = Channels<ValueT>::get(*corner[k], c);
    }
  }

  void read(int lx, int ly, int lz, double out[C][8]) {
    const ValueT* corner[8];
    locate(lx, ly, lz, corner);
    load(corner, out);
  }

 private:
  // kSlotsWithin[last]: the slots s with s ⊆ last, as a bit set.
  static constexpr unsigned kSlotsWithin[8] = {0x01, 0x03, 0x05, 0x0F, 0x11, 0x33, 0x55, 0xFF};

  [[gnu::noinline]] void resolve(unsigned slots) {
    for (int s = 0; s < 8; ++s) {
      if (!(slots & (1u << s))) continue;
      const Coord o = block_.offsetBy(s & 4 ? 8 : 0, s & 2 ? 8 : 0, s & 1 ? 8 : 0);
      if (table_->find(o, data_[s], mask_[s])) continue;
      if (const auto* node = accessor_.probeConstLeaf(o)) {
        data_[s] = node->buffer().data();
        mask_[s] = 511;
      } else {  // a tile or the background, stored in the tree: one value for the whole leaf
        data_[s] = &accessor_.getValue(o);
        mask_[s] = 0;
      }
    }
    resolved_ |= slots;
  }

  openvdb::tree::ValueAccessor<const TreeT, false> accessor_;
  const LeafTable<TreeT>* table_;
  Coord block_;
  unsigned resolved_ = 0;
  const ValueT* data_[8] = {};
  int mask_[8] = {};
};

// A 3D DDA over the dual cells that x(t) = p0 + t·v crosses from t = ta on (the cell of p0 + ta·v
// clamped to [lo, hi)), as a state that the exact walk can run ahead of its integration.
struct CellDda {
  int cell[3], step[3];
  int entryLayer[3];  // the layer of an 8³ block in which a step along each axis enters it
  double next[3];     // time at which x leaves the cell through a face across each axis
  double delta[3];    // time between two such faces

  CellDda(const Vec3d& p0, const Vec3d& v, double ta, const Vec3d& lo, const Vec3d& hi) {
    const Vec3d start = p0 + v * ta;
    for (int a = 0; a < 3; ++a) {
      cell[a] = int(std::floor(std::clamp(start[a], lo[a], hi[a] - 0.5)));
      if (v[a] > 0) {
        step[a] = 1, delta[a] = 1 / v[a], next[a] = ta + (cell[a] + 1 - start[a]) * delta[a];
      } else if (v[a] < 0) {
        step[a] = -1, delta[a] = -1 / v[a], next[a] = ta + (start[a] - cell[a]) * delta[a];
      } else {
        step[a] = 0, delta[a] = kInfinity, next[a] = kInfinity;
      }
      entryLayer[a] = step[a] > 0 ? 0 : 7;
    }
  }

  // Axis of the nearest cell face, without branches (they mispredict on oblique rays).
  int exitAxis() const {
    const int a01 = next[1] < next[0];
    return next[2] < next[a01] ? 2 : a01;
  }

  // Steps to the neighbouring cell across `axis`; true when that enters another 8³ block.
  bool advance(int axis) {
    cell[axis] += step[axis];
    next[axis] += delta[axis];
    return (cell[axis] & 7) == entryLayer[axis];
  }

  Coord block() const { return Coord(cell[0] & ~7, cell[1] & ~7, cell[2] & ~7); }
};

// Coefficients of the cubic a0 + a1·s + a2·s² + a3·s³ that the trilinear interpolant of one
// dual cell takes along x(s) = local + s·w (local: position in the cell, in [0, 1]³).
struct Cubic {
  double a[4];
  double operator()(double s) const { return a[0] + s * (a[1] + s * (a[2] + s * a[3])); }
};

[[gnu::always_inline]] inline Cubic cubicAlong(const double v[8], const Vec3d& p, const Vec3d& w) {
  const double c0 = v[0], cx = v[4] - v[0], cy = v[2] - v[0], cz = v[1] - v[0];
  const double cxy = v[6] - v[4] - v[2] + v[0], cxz = v[5] - v[4] - v[1] + v[0];
  const double cyz = v[3] - v[2] - v[1] + v[0];
  const double cxyz = v[7] - v[6] - v[5] - v[3] + v[4] + v[2] + v[1] - v[0];
  Cubic q;
  q.a[0] = c0 + cx * p.x + cy * p.y + cz * p.z + cxy * p.x * p.y + cxz * p.x * p.z +
           cyz * p.y * p.z + cxyz * p.x * p.y * p.z;
  q.a[1] = cx * w.x + cy * w.y + cz * w.z + cxy * (p.x * w.y + p.y * w.x) +
           cxz * (p.x * w.z + p.z * w.x) + cyz * (p.y * w.z + p.z * w.y) +
           cxyz * (p.x * p.y * w.z + p.x * p.z * w.y + p.y * p.z * w.x);
  q.a[2] = cxy * w.x * w.y + cxz * w.x * w.z + cyz * w.y * w.z +
           cxyz * (p.x * w.y * w.z + p.y * w.x * w.z + p.z * w.x * w.y);
  q.a[3] = cxyz * w.x * w.y * w.z;
  return q;
}

[[gnu::always_inline]] inline double trilinear(const double v[8], const Vec3d& f) {
  const double x00 = v[0] + f.x * (v[4] - v[0]), x01 = v[1] + f.x * (v[5] - v[1]);
  const double x10 = v[2] + f.x * (v[6] - v[2]), x11 = v[3] + f.x * (v[7] - v[3]);
  const double y0 = x00 + f.y * (x10 - x00), y1 = x01 + f.y * (x11 - x01);
  return y0 + f.z * (y1 - y0);
}

// Moments I_k = ∫_0^h s^k e^{-σs} ds, k = 0..3: a series for small σh (the recurrence cancels
// there), the recurrence otherwise.
void attenuatedMoments(double sigma, double h, double decay, double moment[4]) {
  const double x = sigma * h;
  if (x < 0.5) {
    double hk = h;
    for (int k = 0; k < 4; ++k, hk *= h) {
      double term = 1, sum = 0;
      for (int m = 0; m < 12; ++m) {
        sum += term / (k + m + 1);
        term *= -x / (m + 1);
      }
      moment[k] = hk * sum;
    }
    return;
  }
  moment[0] = (1 - decay) / sigma;
  double hk = 1;
  for (int k = 1; k < 4; ++k) {
    hk *= h;
    moment[k] = (k * moment[k - 1] - hk * decay) / sigma;
  }
}

// Colour of T' (after offset and scale) above the cutoff, linear in log T between 4096 samples
// (relative spacing 0.1 % for 100 K..5000 K, so the interpolation error is ~1e-7).
class BlackbodyTable {
 public:
  static constexpr int kSize = 4096;
  BlackbodyTable() = default;
  BlackbodyTable(double tMin, double tMax, BlackbodyMode mode) {
    logMin_ = std::log(tMin);
    step_ = (std::log(tMax) - logMin_) / (kSize - 1);
    colour_.resize(kSize);
    for (int i = 0; i < kSize; ++i) {
      colour_[i] = blackbodyRgb(std::exp(logMin_ + i * step_), BlackbodyMode::Normalized);
    }
    // Physical = Normalized · k·T⁴ (see blackbody.h); k taken from the library, not re-derived.
    if (mode == BlackbodyMode::Physical) {
      physicalPerT4_ = blackbodyRgb(1000, BlackbodyMode::Physical).luminance() / 1e12;
    }
  }
  void lookup(double t, double out[3]) const {
    const double x = std::clamp((std::log(t) - logMin_) / step_, 0.0, double(kSize - 1));
    const int i = std::min(int(x), kSize - 2);
    const double f = x - i;
    const Rgb& a = colour_[i];
    const Rgb& b = colour_[i + 1];
    const double gain = physicalPerT4_ > 0 ? physicalPerT4_ * (t * t) * (t * t) : 1.0;
    out[0] = (a.r + f * (b.r - a.r)) * gain;
    out[1] = (a.g + f * (b.g - a.g)) * gain;
    out[2] = (a.b + f * (b.b - a.b)) * gain;
  }

 private:
  std::vector<Rgb> colour_;
  double logMin_ = 0, step_ = 1, physicalPerT4_ = 0;
};

constexpr double kGaussNode[4] = {-0.8611363115940526, -0.3399810435848563, 0.3399810435848563,
                                  0.8611363115940526};
constexpr double kGaussWeight[4] = {0.3478548451374538, 0.6521451548625461, 0.6521451548625461,
                                    0.3478548451374538};

}  // namespace

struct EmissionField::Impl {
  virtual ~Impl() = default;
  virtual Rgb emission(const Vec3d& p) const = 0;
  virtual Rgb integrate(const Segment& s, const LineIntegrator& li, float u,
                        LineStats* stats) const = 0;
  FieldKind kind = FieldKind::Scalar;
  Vec3d worldMin{kInfinity, kInfinity, kInfinity}, worldMax{-kInfinity, -kInfinity, -kInfinity};
};

namespace {

// The field for one grid type; `kTemperature` selects the nonlinear blackbody mapping.
template <typename GridT, bool kTemperature>
class Field final : public EmissionField::Impl {
  using TreeT = typename GridT::TreeType;
  using ValueT = typename TreeT::ValueType;
  static constexpr int C = Channels<ValueT>::count;

 public:
  Field(std::shared_ptr<const GridT> grid, const EmissionParams& params, FieldKind fieldKind)
      : grid_(std::move(grid)), params_(params), threadState_([this] { return State(*this); }) {
    kind = fieldKind;
    const TreeT& tree = grid_->tree();
    if constexpr (kTemperature) {
      if (params.temperatureScale == 0) throw InputError("temperaturescale must not be 0");
    }
    if (emits(tree.background())) {
      throw InputError("grid '" + grid_->getName() +
                       "': its background value emits, so the field would fill all space; a "
                       "sparse emission grid needs a background that emits nothing");
    }
    for (int c = 0; c < 3; ++c) {
      const double s = c == 0 ? params.sigmaA.r : (c == 1 ? params.sigmaA.g : params.sigmaA.b);
      if (!(s >= 0) || !std::isfinite(s)) throw InputError("sigma_a must be finite and >= 0");
      sigma_[c] = s;
      attenuated_ = attenuated_ || s > 0;
    }
    const Rgb gain = kind == FieldKind::Scalar ? params.L * params.scale : Rgb(params.scale);
    gain_[0] = gain.r, gain_[1] = gain.g, gain_[2] = gain.b;
    buildIndexMap();
    buildMask(tree);
    if constexpr (kTemperature) buildTable(tree);
  }

  Rgb emission(const Vec3d& worldPoint) const override {
    State& state = threadState_.local();
    double e[3];
    pointEmission(state, toIndex_.point(worldPoint), e);
    if constexpr (C == 1 && !kTemperature) e[1] = e[2] = e[0];
    return {float(e[0] * gain_[0]), float(e[1] * gain_[1]), float(e[2] * gain_[2])};
  }

  Rgb integrate(const Segment& seg, const LineIntegrator& li, float u,
                LineStats* stats) const override {
    double sum[3] = {0, 0, 0};
    if (!(seg.length > 0) || !std::isfinite(seg.length)) return {};
    const Vec3d p0 = toIndex_.point(seg.origin), v = toIndex_.vector(seg.direction);
    for (int a = 0; a < 3; ++a) {
      if (!std::isfinite(p0[a]) || !std::isfinite(v[a])) return {};
    }
    double ta = 0, tb = seg.length;
    if (!clip(p0, v, ta, tb)) return {};
    State& state = threadState_.local();
    state.stats = stats;
    switch (li.method) {
      case LineMethod::Exact: exact(state, p0, v, ta, tb, sum); break;
      case LineMethod::Midpoint: sampled(state, p0, v, seg.length, li.steps, ta, tb, nullptr, sum); break;
      case LineMethod::Stratified: sampled(state, p0, v, seg.length, li.steps, ta, tb, &u, sum); break;
    }
    return result(sum);
  }

 private:
  struct State {
    explicit State(const Field& f) : corners(f.grid_->tree(), f.leaves_), mask(f.mask_) {}
    BlockReader<TreeT> corners;
    MaskAccessor mask;
    LineStats* stats = nullptr;
  };

  bool emits(const ValueT& v) const {
    if constexpr (kTemperature) {
      return (double(v) - params_.temperatureOffset) * params_.temperatureScale > params_.temperatureCutoff;
    } else {
      return !(v == openvdb::zeroVal<ValueT>());
    }
  }

  Rgb result(const double sum[3]) const {
    if constexpr (C == 1 && !kTemperature) {
      if (!attenuated_) return {float(sum[0] * gain_[0]), float(sum[0] * gain_[1]), float(sum[0] * gain_[2])};
    }
    return {float(sum[0] * gain_[0]), float(sum[1] * gain_[1]), float(sum[2] * gain_[2])};
  }

  void buildIndexMap() {
    const openvdb::math::Transform& xf = grid_->transform();
    if (!xf.isLinear()) {
      throw InputError("grid '" + grid_->getName() + "' has a non-linear (" + xf.mapType() +
                       ") transform; only affine index-to-world maps are supported");
    }
    const openvdb::Vec3d b = xf.worldToIndex(openvdb::Vec3d(0, 0, 0));
    toIndex_.offset = {b.x(), b.y(), b.z()};
    for (int j = 0; j < 3; ++j) {
      openvdb::Vec3d e(0, 0, 0);
      e[j] = 1;
      const openvdb::Vec3d col = xf.worldToIndex(e) - b;
      for (int i = 0; i < 3; ++i) toIndex_.row[i][j] = col[i];
    }
  }

  // Marks, one leaf per 8³ block of dual cells, where something can emit: dual cell c reads
  // voxels c..c+1, so a stored leaf at o matters to the blocks o − {0, 8}³. Emitting tiles are
  // filled likewise. Also records the box of dual cells that can emit.
  void buildMask(const TreeT& tree) {
    CoordBBox cells;
    for (auto leaf = tree.cbeginLeaf(); leaf; ++leaf) {
      const Coord o = leaf->origin();
      for (int k = 0; k < 8; ++k) {
        mask_.touchLeaf(o.offsetBy(k & 4 ? -8 : 0, k & 2 ? -8 : 0, k & 1 ? -8 : 0));
      }
      cells.expand(CoordBBox(o.offsetBy(-1), o.offsetBy(7)));
    }
    typename TreeT::ValueAllCIter tile = tree.cbeginValueAll();
    tile.setMaxDepth(TreeT::ValueAllCIter::LEAF_DEPTH - 1);
    for (; tile; ++tile) {
      if (!emits(*tile)) continue;
      CoordBBox box;
      tile.getBoundingBox(box);
      box.min().offset(-1);
      mask_.sparseFill(box, true, true);
      cells.expand(box);
    }
    if (cells.empty()) return;
    lo_ = Vec3d(cells.min().x(), cells.min().y(), cells.min().z());
    hi_ = Vec3d(cells.max().x() + 1, cells.max().y() + 1, cells.max().z() + 1);
    const openvdb::math::Transform& xf = grid_->transform();
    for (int k = 0; k < 8; ++k) {
      const openvdb::Vec3d w = xf.indexToWorld(openvdb::Vec3d(k & 4 ? hi_.x : lo_.x, k & 2 ? hi_.y : lo_.y, k & 1 ? hi_.z : lo_.z));
      worldMin = min(worldMin, Vec3d(w.x(), w.y(), w.z()));
      worldMax = max(worldMax, Vec3d(w.x(), w.y(), w.z()));
    }
    hasCells_ = true;
    // Blocks of dual cells in [lo_, hi_) read the leaves at their origins + {0, 8}³.
    const Coord loLeaf(cells.min().x() & ~7, cells.min().y() & ~7, cells.min().z() & ~7);
    const Coord hiLeaf((cells.max().x() & ~7) + 8, (cells.max().y() & ~7) + 8, (cells.max().z() & ~7) + 8);
    leaves_ = LeafTable<TreeT>(tree, loLeaf, hiLeaf);
  }

  void buildTable(const TreeT& tree) {
    double tMax = -kInfinity;
    for (auto it = tree.cbeginValueAll(); it; ++it) {
      tMax = std::max(tMax, (double(*it) - params_.temperatureOffset) * params_.temperatureScale);
    }
    const double tMin = std::max(double(params_.temperatureCutoff), 1.0);
    if (tMax > tMin) table_ = BlackbodyTable(tMin, tMax, params_.blackbodyMode);
    else hasCells_ = false;  // nothing is hot enough to emit
  }

  // Clips [ta, tb] to the box of dual cells that can emit; false when nothing is left.
  bool clip(const Vec3d& p, const Vec3d& v, double& ta, double& tb) const {
    if (!hasCells_) return false;
    for (int a = 0; a < 3; ++a) {
      if (v[a] == 0) {
        if (p[a] < lo_[a] || p[a] > hi_[a]) return false;
        continue;
      }
      double t0 = (lo_[a] - p[a]) / v[a], t1 = (hi_[a] - p[a]) / v[a];
      if (t0 > t1) std::swap(t0, t1);
      ta = std::max(ta, t0);
      tb = std::min(tb, t1);
    }
    return ta < tb;
  }

  // Emission before the gain, at an index-space point.
  void pointEmission(State& state, const Vec3d& x, double e[3]) const {
    e[0] = e[1] = e[2] = 0;
    // Outside the box nothing emits; the test also keeps far points from overflowing int.
    if (!hasCells_ || !(x.x >= lo_.x && x.x < hi_.x && x.y >= lo_.y && x.y < hi_.y &&
                        x.z >= lo_.z && x.z < hi_.z)) {
      return;
    }
    const Vec3d cellLow(std::floor(x.x), std::floor(x.y), std::floor(x.z));
    const Coord cell(int(cellLow.x), int(cellLow.y), int(cellLow.z));
    const Coord block(cell.x() & ~7, cell.y() & ~7, cell.z() & ~7);
    if (block != state.corners.block()) state.corners.enter(block);
    double v[C][8];
    state.corners.read(cell.x() & 7, cell.y() & 7, cell.z() & 7, v);
    const Vec3d f = x - cellLow;
    if constexpr (kTemperature) {
      const double t = (trilinear(v[0], f) - params_.temperatureOffset) * params_.temperatureScale;
      if (t > params_.temperatureCutoff) table_.lookup(t, e);
    } else {
      for (int c = 0; c < C; ++c) e[c] = trilinear(v[c], f);
    }
  }

  // Adds e · exp(−σ·t) · weight to sum.
  void addAttenuated(const double e[3], double t, double weight, double sum[3]) const {
    constexpr int kOut = (C == 1 && !kTemperature) ? 1 : 3;
    if (!attenuated_) {
      for (int c = 0; c < kOut; ++c) sum[c] += e[c] * weight;
      return;
    }
    for (int c = 0; c < 3; ++c) sum[c] += e[kOut == 1 ? 0 : c] * weight * std::exp(-sigma_[c] * t);
  }

  // Midpoint (jitter == nullptr) or stratified: N samples over [0, length], of which only those
  // in the clipped [ta, tb] can be non-zero.
  void sampled(State& state, const Vec3d& p0, const Vec3d& v, double length, int n, double ta,
               double tb, const float* jitter, double sum[3]) const {
    const double dt = length / n;
    const int first = std::max(0, int(std::floor(ta / dt)) - 1);
    const int last = std::min(n - 1, int(std::ceil(tb / dt)));
    constexpr double kGolden = 0.6180339887498949;  // decorrelates the jitter of neighbours
    const double u0 = jitter ? std::clamp(double(*jitter), 0.0, 1.0) : 0.5;
    for (int i = first; i <= last; ++i) {
      double offset = 0.5;
      if (jitter) {
        offset = u0 + kGolden * i;
        offset -= std::floor(offset);
      }
      const double t = (i + offset) * dt;
      if (state.stats) ++state.stats->points;
      double e[3];
      pointEmission(state, p0 + v * t, e);
      addAttenuated(e, t, dt, sum);
    }
  }

  void exact(State& state, const Vec3d& p0, const Vec3d& v, double ta, double tb,
             double sum[3]) const {
    // The mask lives in dual-cell coordinates: the DDA's cell floor(x) is the dual cell.
    // OpenVDB's Ray wants times > 0, so its origin is moved back by `shift` (= tb > 0).
    const double shift = tb;
    const Vec3d origin = p0 - v * shift;
    RayT ray(openvdb::Vec3d(origin.x, origin.y, origin.z), openvdb::Vec3d(v.x, v.y, v.z),
             ta + shift, tb + shift);
    struct SpanSink {
      const Field* field;
      State* state;
      const Vec3d* p0;
      const Vec3d* v;
      double shift;
      double* sum;
      void clear() {}
      void push_back(const RayT::TimeSpan& span) {
        field->walkCells(*state, *p0, *v, span.t0 - shift, span.t1 - shift, sum);
      }
    } sink{this, &state, &p0, &v, shift, sum};
    Hdda hdda;
    hdda.hits(ray, state.mask, sink);
  }

  // 3D DDA over the dual cells between ta and tb, integrating each piece in closed form.
  void walkCells(State& state, const Vec3d& p0, const Vec3d& v, double ta, double tb,
                 double total[3]) const {
    if (!(ta < tb)) return;
    double sum[3] = {0, 0, 0};  // local, so that it stays in registers
    // Linear fields chain exp(−σt) from piece to piece; temperature pieces evaluate it per point.
    const bool chain = attenuated_ && !kTemperature;
    double att[3] = {1, 1, 1}, decay[3] = {1, 1, 1};
    if (chain) {
      for (int c = 0; c < 3; ++c) att[c] = std::exp(-sigma_[c] * ta);
    }
    CellDda dda(p0, v, ta, lo_, hi_);
    BlockReader<TreeT>& reader = state.corners;
    reader.enter(dda.block());
    // The DDA runs kLead cells ahead of the integration: it locates each cell's corners and
    // prefetches them, so that their memory latencies overlap instead of stalling cell by cell.
    struct Planned {
      const ValueT* corner[8];
      int cell[3];
      double tExit;
    };
    Planned ring[kLead];
    bool more = true;
    auto plan = [&](Planned& p) {
      reader.locate(dda.cell[0] & 7, dda.cell[1] & 7, dda.cell[2] & 7, p.corner);
      // Corners k and k + 1 (z and z + 1) share a row of the leaf unless the cell is in the
      // block's last z layer, where k + 1 lies in the next leaf.
      for (int k = 0; k < 8; k += 2) __builtin_prefetch(p.corner[k]);
      if ((dda.cell[2] & 7) == 7) {
        for (int k = 1; k < 8; k += 2) __builtin_prefetch(p.corner[k]);
      }
      for (int b = 0; b < 3; ++b) p.cell[b] = dda.cell[b];
      const int a = dda.exitAxis();
      p.tExit = std::min(dda.next[a], tb);
      if (dda.next[a] >= tb) more = false;
      else if (dda.advance(a)) reader.enter(dda.block());
    };
    unsigned planned = 0, done = 0;
    while (more && planned < kLead) plan(ring[planned++ % kLead]);
    double values[C][8];
    double t = ta;
    while (done < planned) {
      const Planned& p = ring[done++ % kLead];
      const double h = p.tExit - t;
      if (h > 0) {
        BlockReader<TreeT>::load(p.corner, values);
        if (state.stats) ++state.stats->cells;
        const Vec3d local = p0 + v * t - Vec3d(p.cell[0], p.cell[1], p.cell[2]);
        if (chain) {
          for (int c = 0; c < 3; ++c) decay[c] = std::exp(-sigma_[c] * h);
        }
        if constexpr (kTemperature) {
          temperaturePiece(values[0], local, v, t, h, sum);
        } else {
          linearPiece(values, local, v, h, att, decay, sum);
        }
        if (chain) {
          for (int c = 0; c < 3; ++c) att[c] *= decay[c];
        }
        t = p.tExit;
      }
      if (more) plan(ring[planned++ % kLead]);
    }
    for (int c = 0; c < 3; ++c) total[c] += sum[c];
  }

  [[gnu::always_inline]] void linearPiece(const double values[C][8], const Vec3d& local, const Vec3d& v, double h,
                   const double att[3], const double decay[3], double sum[3]) const {
    if (!attenuated_) {
      // 2-point Gauss–Legendre, exact for the cubic and cheaper than its coefficients; the two
      // points are the two lanes of one vector, so each interpolation step serves both.
      using Pair = double __attribute__((vector_size(16)));
      constexpr double kNode = 0.21132486540518713;  // (1 − 1/√3)/2
      const Pair s = {kNode * h, (1 - kNode) * h};
      const Pair fx = local.x + v.x * s, fy = local.y + v.y * s, fz = local.z + v.z * s;
      auto lerp = [](Pair a, Pair b, Pair f) { return a + f * (b - a); };
      for (int c = 0; c < C; ++c) {
        const double* q = values[c];
        const Pair zero = {0, 0};
        const Pair x00 = lerp(zero + q[0], zero + q[4], fx), x01 = lerp(zero + q[1], zero + q[5], fx);
        const Pair x10 = lerp(zero + q[2], zero + q[6], fx), x11 = lerp(zero + q[3], zero + q[7], fx);
        const Pair e = lerp(lerp(x00, x10, fy), lerp(x01, x11, fy), fz);
        sum[c] += 0.5 * h * (e[0] + e[1]);
      }
      return;
    }
    for (int c = 0; c < C; ++c) {
      const Cubic q = cubicAlong(values[c], local, v);
      // A scalar grid is attenuated differently per colour channel; an RGB grid per its own.
      for (int out = (C == 1 ? 0 : c); out < (C == 1 ? 3 : c + 1); ++out) {
        double m[4];
        attenuatedMoments(sigma_[out], h, decay[out], m);
        sum[out] += att[out] * (q.a[0] * m[0] + q.a[1] * m[1] + q.a[2] * m[2] + q.a[3] * m[3]);
      }
    }
  }

  // Temperature T'(s) = (T(s) − offset)·scale is a cubic along the piece, but the blackbody
  // colour of it is not: split the piece where T' crosses the cutoff (emission jumps there) and
  // integrate each part that emits with 4-point Gauss–Legendre.
  void temperaturePiece(const double values[8], const Vec3d& local, const Vec3d& v, double t0,
                        double h, double sum[3]) const {
    const double off = params_.temperatureOffset, scl = params_.temperatureScale;
    const double cut = params_.temperatureCutoff;
    double lowest = kInfinity, highest = -kInfinity;
    for (int k = 0; k < 8; ++k) {
      const double tk = (values[k] - off) * scl;
      lowest = std::min(lowest, tk);
      highest = std::max(highest, tk);
    }
    if (highest <= cut) return;  // trilinear values lie within the corner values
    Cubic q = cubicAlong(values, local, v);
    q.a[0] = (q.a[0] - off) * scl;
    for (int k = 1; k < 4; ++k) q.a[k] *= scl;
    double cuts[8] = {0};
    int nCuts = 1;
    if (lowest <= cut) nCuts = cutoffCrossings(q, cut, h, cuts);
    cuts[nCuts] = h;
    for (int i = 0; i < nCuts; ++i) {
      const double a = cuts[i], b = cuts[i + 1];
      if (!(b > a) || q(0.5 * (a + b)) <= cut) continue;
      const double mid = 0.5 * (a + b), half = 0.5 * (b - a);
      for (int g = 0; g < 4; ++g) {
        const double s = mid + half * kGaussNode[g];
        const double temperature = q(s);
        if (temperature <= cut) continue;
        double e[3];
        table_.lookup(temperature, e);
        addAttenuated(e, t0 + s, half * kGaussWeight[g], sum);
      }
    }
  }

  // Start of every interval of [0, h] on which q − cut keeps one sign: cuts[0] = 0, then each
  // root; returns how many entries are set. q is monotone between its critical points.
  static int cutoffCrossings(const Cubic& q, double cut, double h, double cuts[8]) {
    double knots[4] = {0, 0, 0, h};
    int nKnots = 1;
    const double A = 3 * q.a[3], B = 2 * q.a[2], Cc = q.a[1];  // q'(s) = A s² + B s + Cc
    double crit[2];
    int nCrit = 0;
    if (A != 0) {
      const double disc = B * B - 4 * A * Cc;
      if (disc > 0) {
        const double r = std::sqrt(disc);
        crit[nCrit++] = (-B - r) / (2 * A);
        crit[nCrit++] = (-B + r) / (2 * A);
      }
    } else if (B != 0) {
      crit[nCrit++] = -Cc / B;
    }
    std::sort(crit, crit + nCrit);
    for (int i = 0; i < nCrit; ++i) {
      if (crit[i] > 0 && crit[i] < h) knots[nKnots++] = crit[i];
    }
    knots[nKnots++] = h;
    int n = 1;
    cuts[0] = 0;
    for (int i = 0; i + 1 < nKnots; ++i) {
      double a = knots[i], b = knots[i + 1];
      const bool aAbove = q(a) > cut;
      if (aAbove == (q(b) > cut)) continue;
      for (int it = 0; it < 60 && b - a > 1e-15 * h; ++it) {
        const double m = 0.5 * (a + b);
        ((q(m) > cut) == aAbove ? a : b) = m;
      }
      cuts[n++] = 0.5 * (a + b);
    }
    return n;
  }

  std::shared_ptr<const GridT> grid_;
  EmissionParams params_;
  MaskTree mask_{false};
  LeafTable<TreeT> leaves_;
  AffineToIndex toIndex_;
  Vec3d lo_, hi_;  // box of dual cells that can emit, in index space
  bool hasCells_ = false;
  bool attenuated_ = false;
  double sigma_[3] = {0, 0, 0};
  double gain_[3] = {1, 1, 1};
  BlackbodyTable table_;
  mutable tbb::enumerable_thread_specific<State, tbb::cache_aligned_allocator<State>,
                                          tbb::ets_key_per_instance>
      threadState_;
};

FieldKind resolveKind(const openvdb::GridBase& grid, FieldKind requested) {
  const bool isFloat = grid.isType<openvdb::FloatGrid>();
  const bool isVec3 = grid.isType<openvdb::Vec3SGrid>();
  if (!isFloat && !isVec3) {
    throw InputError("grid '" + grid.getName() + "' holds " + grid.valueType() +
                     " values; an emission field needs a float grid (emission or temperature) "
                     "or a vec3s grid (RGB Le)");
  }
  if (requested == FieldKind::Auto) {
    if (isVec3) return FieldKind::Rgb;
    return grid.getName() == "temperature" ? FieldKind::Temperature : FieldKind::Scalar;
  }
  if ((requested == FieldKind::Rgb) != isVec3) {
    throw InputError("grid '" + grid.getName() + "' holds " + grid.valueType() + " values, " +
                     (isVec3 ? "but a scalar emission or temperature field was requested"
                             : "but an RGB field needs vec3s values"));
  }
  return requested;
}

}  // namespace

EmissionField::EmissionField(ConstGridPtr grid, const EmissionParams& params) {
  if (!grid) throw InputError("no grid given for the emission field");
  const FieldKind kind = resolveKind(*grid, params.kind);
  switch (kind) {
    case FieldKind::Rgb:
      impl_ = std::make_unique<Field<openvdb::Vec3SGrid, false>>(
          openvdb::gridConstPtrCast<openvdb::Vec3SGrid>(grid), params, kind);
      break;
    case FieldKind::Temperature:
      impl_ = std::make_unique<Field<openvdb::FloatGrid, true>>(
          openvdb::gridConstPtrCast<openvdb::FloatGrid>(grid), params, kind);
      break;
    default:
      impl_ = std::make_unique<Field<openvdb::FloatGrid, false>>(
          openvdb::gridConstPtrCast<openvdb::FloatGrid>(grid), params, kind);
      break;
  }
}

EmissionField::~EmissionField() = default;
EmissionField::EmissionField(EmissionField&&) noexcept = default;
EmissionField& EmissionField::operator=(EmissionField&&) noexcept = default;

FieldKind EmissionField::kind() const { return impl_->kind; }

Rgb EmissionField::emission(const Vec3d& worldPoint) const { return impl_->emission(worldPoint); }

Rgb EmissionField::integrate(const Segment& segment, const LineIntegrator& integrator,
                             float u, LineStats* stats) const {
  return impl_->integrate(segment, integrator, u, stats);
}

void EmissionField::worldBounds(Vec3d& min, Vec3d& max) const {
  min = impl_->worldMin;
  max = impl_->worldMax;
}

}  // namespace molten
