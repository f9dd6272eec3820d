#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <numbers>

#include "molten/core/error.h"
#include "molten/mesh/mesh_check.h"
#include "molten/mesh/mesh_io.h"
#include "test_meshes.h"

namespace molten {
namespace {

std::string voxelizeError(const TriangleMesh& mesh, bool allowOpen = false) {
  try {
    requireVoxelizable(checkMesh(mesh), mesh, "m.obj", allowOpen);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(MeshCheck, SphereIsClosedManifoldOutwardWithItsVolume) {
  const TriangleMesh sphere = test::makeSphere(2.0, 3);
  const MeshReport r = checkMesh(sphere);
  EXPECT_TRUE(r.closedManifold());
  EXPECT_EQ(r.components, 1u);
  EXPECT_EQ(r.triangles, 1280u);
  EXPECT_FALSE(r.insideOut());
  // An inscribed polyhedron: slightly less than the ball, converging as 1/4^n.
  const double ball = 4.0 / 3.0 * std::numbers::pi * 8.0;
  EXPECT_LT(r.volume, ball);
  EXPECT_GT(r.volume, 0.98 * ball);
  EXPECT_EQ(voxelizeError(sphere), "");
}

TEST(MeshCheck, FlippedSphereIsInsideOut) {
  TriangleMesh sphere = test::makeSphere(1.0, 2);
  const double volume = checkMesh(sphere).volume;
  flipOrientation(sphere);
  const MeshReport r = checkMesh(sphere);
  EXPECT_TRUE(r.insideOut());
  EXPECT_TRUE(r.closedManifold());
  EXPECT_DOUBLE_EQ(r.volume, -volume);
}

TEST(MeshCheck, MissingTriangleGivesThreeBoundaryEdgesAndIsRefused) {
  TriangleMesh sphere = test::makeSphere(1.0, 2);
  sphere.triangles.pop_back();
  const MeshReport r = checkMesh(sphere);
  EXPECT_EQ(r.boundaryEdges, 3u);
  ASSERT_TRUE(r.firstBoundaryEdge.has_value());
  EXPECT_EQ(r.firstBoundaryEdge->faces, 1u);
  EXPECT_FALSE(r.closedManifold());
  const std::string error = voxelizeError(sphere);
  EXPECT_NE(error.find("3 boundary edges"), std::string::npos) << error;
  EXPECT_NE(error.find("first boundary edge: vertices"), std::string::npos) << error;
  EXPECT_EQ(voxelizeError(sphere, /*allowOpen=*/true), "");
}

TEST(MeshCheck, DuplicateTriangleMakesNonManifoldEdges) {
  TriangleMesh sphere = test::makeSphere(1.0, 1);
  sphere.triangles.push_back(sphere.triangles[5]);
  const MeshReport r = checkMesh(sphere);
  EXPECT_EQ(r.duplicateTriangles, 1u);
  EXPECT_EQ(r.nonManifoldEdges, 3u);
  ASSERT_TRUE(r.firstNonManifoldEdge.has_value());
  EXPECT_EQ(r.firstNonManifoldEdge->faces, 3u);
  EXPECT_NE(voxelizeError(sphere).find("3 non-manifold edges"), std::string::npos);
}

TEST(MeshCheck, TetrahedraTouchingAtAVertexMakeANonManifoldVertex) {
  const MeshReport r = checkMesh(test::makeBowtie());
  EXPECT_EQ(r.nonManifoldVertices, 1u);
  EXPECT_EQ(r.nonManifoldEdges, 0u);
  EXPECT_EQ(r.boundaryEdges, 0u);
  EXPECT_EQ(r.components, 1u);
  EXPECT_FALSE(r.closedManifold());
}

TEST(MeshCheck, MisorientedTriangleIsCounted) {
  TriangleMesh sphere = test::makeSphere(1.0, 1);
  std::swap(sphere.triangles[0][1], sphere.triangles[0][2]);
  EXPECT_EQ(checkMesh(sphere).misorientedEdges, 3u);
}

TEST(MeshCheck, DegenerateAndUnreferencedAreCounted) {
  TriangleMesh sphere = test::makeSphere(1.0, 1);
  sphere.points.push_back({5, 5, 5});
  sphere.triangles.push_back({0, 0, 1});
  const MeshReport r = checkMesh(sphere);
  EXPECT_EQ(r.degenerateTriangles, 1u);
  EXPECT_EQ(r.unreferencedVertices, 1u);
}

TEST(MeshCheck, NaNCoordinatesAreAClearError) {
  TriangleMesh sphere = test::makeSphere(1.0, 1);
  sphere.points[3].y = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(checkMesh(sphere).nonFiniteVertices, 1u);
  EXPECT_NE(voxelizeError(sphere).find("1 vertices have NaN or Inf coordinates (first: vertex 3"),
            std::string::npos);
}

TEST(MeshCheck, ZeroVolumeIsAClearError) {
  TriangleMesh flat;
  flat.points = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  flat.triangles = {{0, 1, 2}, {0, 2, 1}};
  EXPECT_NE(voxelizeError(flat).find("encloses no volume"), std::string::npos);
}

// The shared data's defective meshes, each with the defect it is known for.
TEST(MeshCheck, SharedDefectiveMeshesReportTheirDefects) {
  const std::filesystem::path dir = std::filesystem::path(MOLTEN_SHARED_DATA_DIR) / "meshes/defective";
  if (!std::filesystem::exists(dir)) GTEST_SKIP() << dir << " is absent";
  struct Expected {
    const char* file;
    bool boundary, nonManifoldVertex;
  };
  for (const Expected& e : {Expected{"ajacobson_cow.obj", false, true},
                            Expected{"ajacobson_stanford-bunny.obj", true, false},
                            Expected{"ajacobson_teapot.obj", true, true},
                            Expected{"libigl_camelhead.off", true, false},
                            Expected{"odedstein_cube_no_bottom.obj", true, false}}) {
    SCOPED_TRACE(e.file);
    if (!std::filesystem::exists(dir / e.file)) continue;
    const TriangleMesh mesh = readMesh(dir / e.file);
    const MeshReport r = checkMesh(mesh);
    EXPECT_FALSE(r.closedManifold());
    EXPECT_EQ(r.boundaryEdges > 0, e.boundary) << r.boundaryEdges;
    EXPECT_EQ(r.nonManifoldVertices > 0, e.nonManifoldVertex) << r.nonManifoldVertices;
    EXPECT_NE(voxelizeError(mesh).find("not a closed manifold mesh"), std::string::npos);
  }
  // The open cube misses its bottom face: two triangles per unit square, 2 x 4 boundary edges.
  EXPECT_EQ(checkMesh(readMesh(dir / "odedstein_cube_no_bottom.obj")).boundaryEdges, 8u);
}

TEST(MeshCheck, SharedClosedMeshesAreClosedManifoldAndOutward) {
  const std::filesystem::path dir = std::filesystem::path(MOLTEN_SHARED_DATA_DIR) / "meshes/closed";
  if (!std::filesystem::exists(dir)) GTEST_SKIP() << dir << " is absent";
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    SCOPED_TRACE(entry.path().string());
    const MeshReport r = checkMesh(readMesh(entry.path()));
    EXPECT_TRUE(r.closedManifold());
    EXPECT_GT(r.volume, 0);
  }
}

}  // namespace
}  // namespace molten
