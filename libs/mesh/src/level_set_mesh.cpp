#include "molten/mesh/level_set_mesh.h"

#include <openvdb/openvdb.h>
#include <openvdb/tools/Interpolation.h>
#include <openvdb/tools/VolumeToMesh.h>

#include <stdexcept>
#include <utility>

namespace molten {

namespace {

// The gradient of the trilinear interpolant by central differences one voxel apart, in index
// space (the direction is what matters; voxels are cubes).
Vec3f levelSetGradient(const openvdb::FloatGrid::ConstAccessor& accessor,
                       const openvdb::Vec3d& index) {
  auto at = [&](const openvdb::Vec3d& q) {
    float value = 0;
    openvdb::tools::BoxSampler::sample(accessor, q, value);
    return value;
  };
  Vec3f g;
  for (int axis = 0; axis < 3; ++axis) {
    openvdb::Vec3d step(0.0);
    step[axis] = 1.0;
    g[axis] = 0.5f * (at(index + step) - at(index - step));
  }
  return g;
}

Vec3f faceNormal(const TriangleMesh& mesh, const std::array<std::uint32_t, 3>& t) {
  const Vec3f a = mesh.points[t[0]];
  return cross(mesh.points[t[1]] - a, mesh.points[t[2]] - a);
}

// Whether each vertex normal lies on the outer side of every triangle around the vertex.
std::vector<bool> agreesWithItsFaces(const TriangleMesh& mesh) {
  std::vector<bool> agrees(mesh.points.size(), true);
  for (const auto& t : mesh.triangles) {
    const Vec3f n = faceNormal(mesh, t);
    for (std::uint32_t v : t)
      if (!(dot(mesh.normals[v], n) > 0)) agrees[v] = false;
  }
  return agrees;
}

}  // namespace

LevelSetMesh meshLevelSet(const openvdb::GridBase& levelSet) {
  const auto* grid = dynamic_cast<const openvdb::FloatGrid*>(&levelSet);
  if (!grid || grid->getGridClass() != openvdb::GRID_LEVEL_SET)
    throw std::invalid_argument("meshLevelSet needs a float level set grid");
  std::vector<openvdb::Vec3s> points;
  std::vector<openvdb::Vec3I> triangles;
  std::vector<openvdb::Vec4I> quads;
  openvdb::tools::volumeToMesh(*grid, points, triangles, quads, 0.0, 0.0);

  LevelSetMesh out;
  TriangleMesh& mesh = out.mesh;
  mesh.points.reserve(points.size());
  mesh.normals.reserve(points.size());
  const openvdb::FloatGrid::ConstAccessor accessor = grid->getConstAccessor();
  for (const openvdb::Vec3s& p : points) {
    mesh.points.push_back({p.x(), p.y(), p.z()});
    const Vec3f g = levelSetGradient(accessor, grid->worldToIndex(p));
    const float l = length(g);
    mesh.normals.push_back(l > 0 ? g / l : Vec3f(0, 0, 0));
  }
  mesh.triangles.reserve(triangles.size() + 2 * quads.size());
  for (const openvdb::Vec3I& t : triangles) mesh.triangles.push_back({t[0], t[1], t[2]});
  for (const openvdb::Vec4I& q : quads) {
    mesh.triangles.push_back({q[0], q[1], q[2]});
    mesh.triangles.push_back({q[0], q[2], q[3]});
  }

  // volumeToMesh winds all polygons alike: turn them all if they face against the gradient.
  double facing = 0;
  for (const auto& t : mesh.triangles)
    facing +=
        dot(faceNormal(mesh, t), mesh.normals[t[0]] + mesh.normals[t[1]] + mesh.normals[t[2]]);
  if (facing < 0)
    for (auto& t : mesh.triangles) std::swap(t[1], t[2]);

  const std::vector<bool> agrees = agreesWithItsFaces(mesh);
  const std::vector<Vec3f> areaWeighted = vertexNormals(mesh);
  for (std::size_t v = 0; v < agrees.size(); ++v) {
    if (agrees[v]) continue;
    mesh.normals[v] = areaWeighted[v];
    ++out.areaWeightedNormals;
  }
  return out;
}

}  // namespace molten
