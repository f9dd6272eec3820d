#include "molten/grid/grid_summary.h"

#include <openvdb/openvdb.h>
#include <openvdb/tools/Count.h>

#include <cstdio>

namespace molten {

namespace {

void valueRange(const openvdb::FloatGrid& grid, GridSummary& s) {
  if (s.empty) return;
  // In parallel: molten-render summarizes every emission grid it loads, some of 10^8 voxels.
  const auto range = openvdb::tools::minMax(grid.tree());
  s.minValue = range.min();
  s.maxValue = range.max();
}

void valueRange(const openvdb::Vec3SGrid& grid, GridSummary& s) {
  bool first = true;
  for (auto it = grid.cbeginValueOn(); it; ++it) {
    const auto v = *it;
    for (int c = 0; c < 3; ++c) {
      if (first || v[c] < s.minValue) s.minValue = v[c];
      if (first || v[c] > s.maxValue) s.maxValue = v[c];
      first = false;
    }
  }
}

}  // namespace

GridSummary summarizeGrid(const openvdb::GridBase& grid) {
  GridSummary s;
  s.name = grid.getName();
  s.valueType = grid.valueType();
  s.activeVoxels = grid.activeVoxelCount();
  s.memoryBytes = grid.memUsage();
  const openvdb::Vec3d vs = grid.voxelSize();
  s.voxelSize = {vs[0], vs[1], vs[2]};
  const openvdb::CoordBBox box = grid.evalActiveVoxelBoundingBox();
  s.empty = grid.empty() || s.activeVoxels == 0;
  if (!s.empty) {
    s.indexBounds = {box.min()[0], box.min()[1], box.min()[2],
                     box.max()[0], box.max()[1], box.max()[2]};
    // Voxel centres sit at integer index coordinates: a voxel spans ±0.5 around its centre.
    const openvdb::BBoxd indexBox(box.min().asVec3d() - 0.5, box.max().asVec3d() + 0.5);
    const openvdb::BBoxd world = grid.transform().indexToWorld(indexBox);
    s.worldBounds = {world.min()[0], world.min()[1], world.min()[2],
                     world.max()[0], world.max()[1], world.max()[2]};
  }
  if (const auto* f = dynamic_cast<const openvdb::FloatGrid*>(&grid)) {
    s.leafNodes = f->tree().leafCount();
    s.activeTiles = f->tree().activeTileCount();
    valueRange(*f, s);
  } else if (const auto* v = dynamic_cast<const openvdb::Vec3SGrid*>(&grid)) {
    s.leafNodes = v->tree().leafCount();
    s.activeTiles = v->tree().activeTileCount();
    valueRange(*v, s);
  }
  return s;
}

std::string formatSummary(const GridSummary& s) {
  char buf[1024];
  std::string out;
  std::snprintf(buf, sizeof buf, "grid '%s' (%s)\n  active voxels  %llu in %llu leaves, %llu tiles\n",
                s.name.c_str(), s.valueType.c_str(), (unsigned long long)s.activeVoxels,
                (unsigned long long)s.leafNodes, (unsigned long long)s.activeTiles);
  out += buf;
  if (s.empty) {
    out += "  (empty)\n";
  } else {
    std::snprintf(buf, sizeof buf,
                  "  index bbox     [%d, %d, %d] .. [%d, %d, %d]\n"
                  "  world bbox     [%g, %g, %g] .. [%g, %g, %g]\n"
                  "  voxel size     %g x %g x %g\n"
                  "  value range    [%g, %g]\n",
                  s.indexBounds[0], s.indexBounds[1], s.indexBounds[2], s.indexBounds[3],
                  s.indexBounds[4], s.indexBounds[5], s.worldBounds[0], s.worldBounds[1],
                  s.worldBounds[2], s.worldBounds[3], s.worldBounds[4], s.worldBounds[5],
                  s.voxelSize[0], s.voxelSize[1], s.voxelSize[2], s.minValue, s.maxValue);
    out += buf;
  }
  std::snprintf(buf, sizeof buf, "  memory         %.2f MiB\n", double(s.memoryBytes) / (1 << 20));
  out += buf;
  return out;
}

}  // namespace molten
