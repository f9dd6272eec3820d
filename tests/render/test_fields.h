#pragma once
// Emission-field files for the renderer's tests, written with OpenVDB into the temp directory.

#include <openvdb/openvdb.h>
#include <unistd.h>

#include <filesystem>
#include <functional>
#include <map>
#include <string>

#include "molten/grid/vdb_io.h"

namespace molten::render::test {

// A field file over [-1.5, 1.5]³ (voxel size 0.1) with e(x) at the voxel centres, written once
// per `name`: inside the unit sphere (or cube) every trilinear lookup sees only active voxels.
inline std::filesystem::path fieldFile(const std::string& name,
                                       const std::function<float(double, double, double)>& e) {
  static std::map<std::string, std::filesystem::path> files;
  if (auto it = files.find(name); it != files.end()) return it->second;
  initializeVdb();
  auto grid = openvdb::FloatGrid::create(0.f);
  grid->setName("emission");
  grid->setTransform(openvdb::math::Transform::createLinearTransform(0.1));
  auto accessor = grid->getAccessor();
  for (int i = -15; i <= 15; ++i)
    for (int j = -15; j <= 15; ++j)
      for (int k = -15; k <= 15; ++k)
        if (const float v = e(0.1 * i, 0.1 * j, 0.1 * k); v != 0)
          accessor.setValue(openvdb::Coord(i, j, k), v);
  const auto path = std::filesystem::temp_directory_path() /
                    ("molten_field_" + name + "_" + std::to_string(::getpid()) + ".vdb");
  writeGrids(path, {grid});
  return files[name] = path;
}

}  // namespace molten::render::test
