#pragma once
// What a grid holds, as `--summary` prints it.

#include <array>
#include <cstdint>
#include <string>

#include "molten/grid/vdb_fwd.h"

namespace molten {

struct GridSummary {
  std::string name;
  std::string valueType;
  std::uint64_t activeVoxels = 0;
  std::uint64_t activeTiles = 0;
  std::uint64_t leafNodes = 0;
  std::array<int, 6> indexBounds{};     // min xyz, max xyz (inclusive); zero when empty
  std::array<double, 6> worldBounds{};  // of the active voxels' extent (voxel corners)
  std::array<double, 3> voxelSize{};
  double minValue = 0, maxValue = 0;    // for vector grids: of the component values
  std::uint64_t memoryBytes = 0;
  bool empty = true;
};

GridSummary summarizeGrid(const openvdb::GridBase& grid);
std::string formatSummary(const GridSummary& summary);

}  // namespace molten
