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
  for (Vec3f& n : mesh.normals) n = -n;
}

std::vector<Vec3f> vertexNormals(const TriangleMesh& mesh) {
  std::vector<Vec3f> normals(mesh.points.size(), Vec3f(0, 0, 0));
  for (const auto& t : mesh.triangles) {
    const Vec3f a = mesh.points[t[0]], b = mesh.points[t[1]], c = mesh.points[t[2]];
    const Vec3f n = cross(b - a, c - a);
    for (std::uint32_t v : t) normals[v] += n;
  }
  for (Vec3f& n : normals)
    if (const float l = length(n); l > 0) n = n / l;
  return normals;
}

}  // namespace molten
