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
  // Unit vertex normals, one per point, or none (readMesh reads none; see vertexNormals).
  std::vector<Vec3f> normals;

  Bounds3d bounds() const;  // of all points; zero when there are none
};

// Reverses the winding of every triangle (turns an inside-out mesh outward), and the normals.
void flipOrientation(TriangleMesh& mesh);

// Area-weighted vertex normals: at each vertex the sum of its triangles' cross products
// (b − a) × (c − a), whose length is twice the triangle's area, normalized. They point to the
// side the winding makes the front (outward for an outward mesh); a vertex of degenerate
// triangles only gets (0, 0, 0).
std::vector<Vec3f> vertexNormals(const TriangleMesh& mesh);

}  // namespace molten
