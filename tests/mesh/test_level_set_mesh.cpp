#include <gtest/gtest.h>

#include <openvdb/openvdb.h>
#include <openvdb/tools/Composite.h>
#include <openvdb/tools/LevelSetSphere.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "molten/grid/vdb_io.h"
#include "molten/mesh/level_set_mesh.h"
#include "molten/mesh/mesh_check.h"

namespace molten {
namespace {

double angleDegrees(const Vec3d& a, const Vec3d& b) {
  return std::atan2(length(cross(a, b)), dot(a, b)) * 180 / std::numbers::pi;
}

// Every triangle's normal makes an angle below 90° with the vertex normals of its corners.
void expectEveryNormalOnTheOuterSide(const TriangleMesh& mesh) {
  for (const auto& t : mesh.triangles) {
    const Vec3f a = mesh.points[t[0]];
    const Vec3f faceNormal = cross(mesh.points[t[1]] - a, mesh.points[t[2]] - a);
    for (std::uint32_t v : t) ASSERT_GT(dot(faceNormal, mesh.normals[v]), 0) << "vertex " << v;
  }
}

// A sphere's signed distance has the radial direction as its gradient everywhere, so the normals
// of its meshed level set are known exactly; the voxel is a twentieth of the radius.
TEST(LevelSetMesh, SphereNormalsAreRadialAndOutward) {
  initializeVdb();
  const openvdb::Vec3f centre(0.3f, -0.2f, 0.1f);
  const float radius = 1, voxel = 0.05f;
  const auto grid = openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(radius, centre, voxel);
  const LevelSetMesh m = meshLevelSet(*grid);
  const MeshReport report = checkMesh(m.mesh);
  EXPECT_TRUE(report.closedManifold());
  EXPECT_NEAR(report.volume, 4 * std::numbers::pi / 3, 0.01 * 4 * std::numbers::pi / 3);
  EXPECT_EQ(m.areaWeightedNormals, 0u);
  ASSERT_EQ(m.mesh.normals.size(), m.mesh.points.size());
  double worst = 0;
  for (std::size_t v = 0; v < m.mesh.points.size(); ++v) {
    const Vec3d n(m.mesh.normals[v]);
    EXPECT_NEAR(length(n), 1.0, 1e-6);
    const Vec3d radial = Vec3d(m.mesh.points[v]) - Vec3d(centre.x(), centre.y(), centre.z());
    worst = std::max(worst, angleDegrees(n, radial));
  }
  EXPECT_LT(worst, 0.1) << "the largest angle between a vertex normal and the radius, degrees";
  expectEveryNormalOnTheOuterSide(m.mesh);  // the triangles face out, like the normals
}

// A spherical shell one voxel thick: the central differences one voxel apart reach across the
// wall, so at some vertices the gradient points away from a neighbouring triangle. There the
// area-weighted normal stands in, and every normal stays on the outer side of its triangles.
TEST(LevelSetMesh, ThinWallsFallBackToAreaWeightedNormals) {
  initializeVdb();
  const float voxel = 0.05f;
  const auto shell = openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(1, {0, 0, 0}, voxel);
  const auto hollow =
      openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(1 - voxel, {0, 0, 0}, voxel);
  openvdb::tools::csgDifference(*shell, *hollow);
  const LevelSetMesh m = meshLevelSet(*shell);
  EXPECT_TRUE(checkMesh(m.mesh).closedManifold());
  EXPECT_GT(m.areaWeightedNormals, 0u);
  EXPECT_LT(m.areaWeightedNormals, m.mesh.points.size() / 100);
  const std::vector<Vec3f> areaWeighted = vertexNormals(m.mesh);
  std::size_t replaced = 0;
  for (std::size_t v = 0; v < m.mesh.points.size(); ++v) {
    EXPECT_NEAR(length(m.mesh.normals[v]), 1.f, 1e-6f);
    replaced += m.mesh.normals[v] == areaWeighted[v];
  }
  EXPECT_GE(replaced, m.areaWeightedNormals);
  expectEveryNormalOnTheOuterSide(m.mesh);
}

TEST(LevelSetMesh, RefusesAGridThatIsNotAFloatLevelSet) {
  initializeVdb();
  const openvdb::FloatGrid fog;  // a float grid of class "unknown"
  EXPECT_THROW(meshLevelSet(fog), std::invalid_argument);
  const openvdb::Vec3SGrid vectors;
  EXPECT_THROW(meshLevelSet(vectors), std::invalid_argument);
}

}  // namespace
}  // namespace molten
