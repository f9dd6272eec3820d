#include "csv_dense_order.h"

#include <algorithm>
#include <cctype>
#include <set>

#include "molten/core/error.h"

namespace molten::csv {

namespace {

std::string cellName(const std::array<std::int64_t, 3>& c) {
  return "[" + std::to_string(c[0]) + ", " + std::to_string(c[1]) + ", " + std::to_string(c[2]) + "]";
}

}  // namespace

std::string DenseOrder::accept(const std::array<std::int64_t, 3>& cell) {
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

std::string DenseOrder::finish(std::array<std::int64_t, 3>& dims) {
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

std::string DenseOrder::orderName() const {
  std::string s;
  for (int a : axes_) s += a < 0 ? '?' : "xyz"[a];
  return s;
}

// Does `cell` follow prev_ by wrapping every level below `level` and stepping `level`?
bool DenseOrder::tryStep(int level, const std::array<std::int64_t, 3>& cell) {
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

void DenseOrder::fillUnknownAxes() {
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

std::array<std::int64_t, 3> DenseOrder::expectedNext() {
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


std::array<int, 3> parseOrder(const std::string& order) {
  std::array<int, 3> axes{-1, -1, -1};
  if (order.empty()) return axes;
  std::string o = order;
  for (char& c : o) c = char(std::tolower(static_cast<unsigned char>(c)));
  if (o.size() != 3 || std::set<char>(o.begin(), o.end()) != std::set<char>{'x', 'y', 'z'}) {
    throw UsageError("--order takes a permutation of xyz, fastest axis first (got '" + order + "')");
  }
  for (int l = 0; l < 3; ++l) axes[l] = o[l] - 'x';
  return axes;
}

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

}  // namespace molten::csv
