#include <gtest/gtest.h>

#include <cmath>

#include <filesystem>

#include "molten/mesh/mesh_check.h"
#include "molten/mesh/mesh_io.h"
#include "molten/mesh/snail.h"

namespace molten {
namespace {

TEST(Snail, SmallSnailIsOneClosedManifoldOutwardMeshNearItsTriangleTarget) {
  SnailOptions options;
  options.targetTriangles = 10000;
  const Snail snail = makeSnail(options);
  const MeshReport r = checkMesh(snail.mesh);
  EXPECT_TRUE(r.closedManifold());
  EXPECT_EQ(r.components, 1u);
  EXPECT_GT(r.volume, 0);
  EXPECT_EQ(r.degenerateTriangles, 0u);
  EXPECT_NEAR(double(r.triangles), 10000.0, 1000.0);
  // Length is tail to eye tips along x, within a voxel or two.
  EXPECT_NEAR(r.bounds.extent().x, options.length, 4 * snail.voxelSize);
  EXPECT_NEAR(r.bounds.min.y, 0.0, 2 * snail.voxelSize);  // resting on the ground
}

TEST(Snail, LengthScalesTheMesh) {
  SnailOptions small, large;
  small.targetTriangles = large.targetTriangles = 4000;
  large.length = 3.0;
  const double a = checkMesh(makeSnail(small).mesh).volume;
  const double b = checkMesh(makeSnail(large).mesh).volume;
  EXPECT_NEAR(b / a, 27.0, 27.0 * 0.1);
}

}  // namespace
}  // namespace molten

namespace molten {
namespace {

TEST(Snail, BundledSmallSnailIsClosedManifold) {
  const std::filesystem::path file = std::filesystem::path(MOLTEN_SOURCE_DIR) / "data/meshes/snail_10k.ply";
  const MeshReport r = checkMesh(readMesh(file));
  EXPECT_TRUE(r.closedManifold());
  EXPECT_EQ(r.components, 1u);
  EXPECT_GT(r.volume, 0);
  EXPECT_NEAR(double(r.triangles), 10000.0, 1000.0);
}

}  // namespace
}  // namespace molten
