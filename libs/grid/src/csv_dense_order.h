#pragma once
// Dense boxes: which cell each row must be, inferring order and size from the rows when needed.

#include <array>
#include <cstdint>
#include <string>

namespace molten::csv {

// Checks that rows with coordinates walk a dense box in one order, fastest axis first.
class DenseOrder {
 public:
  // axes: fastest first, -1 where unknown; dims per level (same order), 0 where unknown.
  DenseOrder(std::array<int, 3> axes, std::array<std::int64_t, 3> dims)
      : axes_(axes), dims_(dims) {}

  // Checks the next row's cell; returns an empty string or what is wrong.
  std::string accept(const std::array<std::int64_t, 3>& cell);

  // After the last row: the box dims (inferring what the rows did not show) or what is missing.
  std::string finish(std::array<std::int64_t, 3>& dims);

  std::string orderName() const;

 private:
  bool tryStep(int level, const std::array<std::int64_t, 3>& cell);
  void fillUnknownAxes();
  std::array<std::int64_t, 3> expectedNext();

  std::array<int, 3> axes_;            // fastest first; -1 while unknown
  std::array<std::int64_t, 3> dims_;   // per level (same order as axes_); 0 while unknown
  std::array<std::int64_t, 3> first_{}, prev_{};
  std::uint64_t rows_ = 0;
};

// "--order" as axes, fastest first; all -1 when empty. UsageError when not a permutation of xyz.
std::array<int, 3> parseOrder(const std::string& order);

// Cell of row `r` of a dense box without coordinates.
std::array<std::int32_t, 3> denseCell(std::uint64_t r, const std::array<int, 3>& axes,
                                      const std::array<std::int64_t, 3>& dims);

}  // namespace molten::csv
