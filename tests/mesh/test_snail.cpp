#include <gtest/gtest.h>

#include <openvdb/openvdb.h>
#include <openvdb/tools/GridOperators.h>
#include <openvdb/tools/Interpolation.h>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <random>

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

// The normals written with the snail are the implicit surface's: unit, on the outer side of every
// triangle around them, and at random vertices the direction of OpenVDB's own central-difference
// gradient of the level set (tools::gradient), interpolated trilinearly.
TEST(Snail, NormalsAreTheLevelSetGradient) {
  SnailOptions options;
  options.targetTriangles = 10000;
  const Snail snail = makeSnail(options);
  const TriangleMesh& m = snail.mesh;
  ASSERT_EQ(m.normals.size(), m.points.size());
  for (const Vec3f& n : m.normals) ASSERT_NEAR(length(n), 1.f, 1e-5f);
  std::size_t inward = 0;  // triangles with a vertex normal on their inner side
  for (const auto& t : m.triangles) {
    const Vec3f a = m.points[t[0]];
    const Vec3f faceNormal = cross(m.points[t[1]] - a, m.points[t[2]] - a);
    for (std::uint32_t v : t) inward += !(dot(faceNormal, m.normals[v]) > 0);
  }
  EXPECT_EQ(inward, 0u);
  // Only where the surface is a voxel or two thick (the eye stalks) may the gradient miss.
  EXPECT_LT(snail.areaWeightedNormals, m.points.size() / 200);

  const auto& levelSet = static_cast<const openvdb::FloatGrid&>(*snail.levelSet);
  const openvdb::Vec3SGrid::Ptr gradient = openvdb::tools::gradient(levelSet);
  const openvdb::tools::GridSampler<openvdb::Vec3SGrid, openvdb::tools::BoxSampler> sampler(
      *gradient);
  std::mt19937 random(17);
  const int samples = 300;
  int agree = 0;
  for (int i = 0; i < samples; ++i) {
    const std::size_t v = random() % m.points.size();
    const Vec3f p = m.points[v], n = m.normals[v];
    const openvdb::Vec3s g = sampler.wsSample(openvdb::Vec3R(p.x, p.y, p.z));
    const Vec3d expected(g.x(), g.y(), g.z());
    const double degrees = std::atan2(length(cross(Vec3d(n), expected)), dot(Vec3d(n), expected)) *
                           180 / std::numbers::pi;
    agree += degrees < 1e-3;
  }
  // The area-weighted stand-ins are under 1/200 of the vertices: at most a few of the samples.
  EXPECT_GE(agree, samples - 5);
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
