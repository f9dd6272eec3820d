#include "molten/mesh/triangle_mesh.h"

#include <algorithm>
#include <utility>

namespace molten {

double Bounds3d::maxExtent() const {
  const Vec3d e = extent();
  return std::max({e.x, e.y, e.z});
}

Bounds3d TriangleMesh::bounds() const {
  if (points.empty()) return {};
  Bounds3d b{Vec3d(points[0]), Vec3d(points[0])};
  for (const Vec3f& p : points) {
    b.min = min(b.min, Vec3d(p));
    b.max = max(b.max, Vec3d(p));
  }
  return b;
}

void flipOrientation(TriangleMesh& mesh) {
  for (auto& t : mesh.triangles) std::swap(t[1], t[2]);
}

}  // namespace molten
