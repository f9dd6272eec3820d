#pragma once
// An indexed triangle mesh as plain data: what the loaders produce and the voxelizer consumes.

#include <array>
#include <cstdint>
#include <vector>

#include "molten/core/vec.h"

namespace molten {

struct Bounds3d {
  Vec3d min{0, 0, 0}, max{0, 0, 0};

  Vec3d extent() const { return max - min; }
  double maxExtent() const;
};

struct TriangleMesh {
  std::vector<Vec3f> points;
  std::vector<std::array<std::uint32_t, 3>> triangles;

  Bounds3d bounds() const;  // of all points; zero when there are none
};

// Reverses the winding of every triangle (turns an inside-out mesh outward).
void flipOrientation(TriangleMesh& mesh);

}  // namespace molten
