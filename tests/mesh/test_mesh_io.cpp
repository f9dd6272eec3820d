#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>

#include "molten/core/error.h"
#include "molten/mesh/mesh_check.h"
#include "molten/mesh/mesh_io.h"
#include "test_meshes.h"

namespace molten {
namespace {

namespace fs = std::filesystem;

class MeshIo : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("molten_mesh_io_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path path(const std::string& name) const { return dir_ / name; }

  static std::string readError(const fs::path& file) {
    try {
      readMesh(file);
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  }

  fs::path dir_;
};

// At a vertex shared by a triangle of area 2 in the plane z = 0 and one of area 1/2 in the plane
// x = 0, the area-weighted normal is (1/2·x̂ + 2·ẑ)/|…| (an angle-weighted one, with two right
// angles, would be (x̂ + ẑ)/√2).
TEST(VertexNormals, AreAreaWeighted) {
  TriangleMesh m;
  m.points = {{0, 0, 0}, {2, 0, 0}, {0, 2, 0}, {0, 0, 1}, {0, -1, 0}};
  m.triangles = {{0, 1, 2}, {0, 3, 4}};
  const std::vector<Vec3f> n = vertexNormals(m);
  ASSERT_EQ(n.size(), 5u);
  const float l = std::sqrt(0.25f + 4.f);
  EXPECT_NEAR(n[0].x, 0.5f / l, 1e-6);
  EXPECT_NEAR(n[0].y, 0.f, 1e-6);
  EXPECT_NEAR(n[0].z, 2.f / l, 1e-6);
  EXPECT_NEAR(n[1].z, 1.f, 1e-6);  // only in the first triangle
  EXPECT_NEAR(n[3].x, 1.f, 1e-6);  // only in the second
  flipOrientation(m);
  EXPECT_NEAR(vertexNormals(m)[0].z, -2.f / l, 1e-6);
}

// With vertex normals (as molten-snail writes them): PLY gets nx/ny/nz and OBJ vn, while OFF and
// STL stay plain, so that every file reads back.
TEST_F(MeshIo, RoundTripKeepsTopologyAndVolumeInEveryFormat) {
  TriangleMesh sphere = test::makeSphere(1.5, 2);
  sphere.normals = vertexNormals(sphere);
  const MeshReport original = checkMesh(sphere);
  for (const char* name : {"s.ply", "s.obj", "s.off", "s.stl"}) {
    SCOPED_TRACE(name);
    writeMesh(path(name), sphere);
    const TriangleMesh back = readMesh(path(name));
    const MeshReport r = checkMesh(back);
    EXPECT_EQ(r.triangles, original.triangles);
    EXPECT_EQ(r.vertices, original.vertices);  // STL's readers merge its repeated corners
    EXPECT_TRUE(r.closedManifold());
    EXPECT_NEAR(r.volume, original.volume, 1e-5 * original.volume);
  }
  auto contains = [&](const char* name, const std::string& text) {
    std::ifstream in(path(name), std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    return bytes.find(text) != std::string::npos;
  };
  EXPECT_TRUE(contains("s.ply", "property float nx\nproperty float ny\nproperty float nz\n"));
  EXPECT_TRUE(contains("s.obj", "\nvn "));
  EXPECT_FALSE(contains("s.off", "NOFF"));
}

TEST_F(MeshIo, ReadsAsciiPlyWithQuadsAndBinaryStl) {
  // A unit cube as six quads in ASCII PLY: triangulated into twelve triangles.
  std::ofstream(path("cube.ply")) << "ply\nformat ascii 1.0\nelement vertex 8\n"
                                     "property float x\nproperty float y\nproperty float z\n"
                                     "element face 6\nproperty list uchar int vertex_indices\n"
                                     "end_header\n"
                                     "0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 0 1\n1 0 1\n1 1 1\n0 1 1\n"
                                     "4 0 3 2 1\n4 4 5 6 7\n4 0 1 5 4\n4 2 3 7 6\n4 1 2 6 5\n"
                                     "4 3 0 4 7\n";
  const TriangleMesh cube = readMesh(path("cube.ply"));
  const MeshReport r = checkMesh(cube);
  EXPECT_EQ(r.triangles, 12u);
  EXPECT_TRUE(r.closedManifold());
  EXPECT_NEAR(r.volume, 1.0, 1e-6);

  // The same cube as binary STL: 80-byte header, count, 50 bytes per triangle.
  std::ofstream stl(path("cube.stl"), std::ios::binary);
  char header[80] = {};
  std::memcpy(header, "molten binary stl", 17);
  stl.write(header, 80);
  const std::uint32_t count = std::uint32_t(cube.triangles.size());
  stl.write(reinterpret_cast<const char*>(&count), 4);
  for (const auto& t : cube.triangles) {
    const float normal[3] = {0, 0, 0};
    stl.write(reinterpret_cast<const char*>(normal), 12);
    for (std::uint32_t v : t) stl.write(reinterpret_cast<const char*>(&cube.points[v]), 12);
    const std::uint16_t attributes = 0;
    stl.write(reinterpret_cast<const char*>(&attributes), 2);
  }
  stl.close();
  const MeshReport s = checkMesh(readMesh(path("cube.stl")));
  EXPECT_EQ(s.triangles, 12u);
  EXPECT_EQ(s.vertices, 8u);
  EXPECT_TRUE(s.closedManifold());
  EXPECT_NEAR(s.volume, 1.0, 1e-6);
}

TEST_F(MeshIo, NaNCoordinatesSurviveBinaryPlyAndAreRefused) {
  TriangleMesh sphere = test::makeSphere(1.0, 1);
  sphere.points[7].z = std::numeric_limits<float>::quiet_NaN();
  writeMesh(path("nan.ply"), sphere);
  const TriangleMesh back = readMesh(path("nan.ply"));
  const MeshReport r = checkMesh(back);
  EXPECT_EQ(r.nonFiniteVertices, 1u);
  EXPECT_FALSE(r.closedManifold());
  EXPECT_THROW(requireVoxelizable(r, back, "nan.ply", true), InputError);
  // ASCII OBJ readers cannot parse 'nan': the faces using that vertex are then an error.
  std::ofstream(path("nan.obj")) << "v 0 0 0\nv 1 0 0\nv 0 1 0\nv nan 0 1\n"
                                    "f 1 2 3\nf 1 2 4\nf 2 3 4\nf 3 1 4\n";
  EXPECT_NE(readError(path("nan.obj")).find("3 faces refer to vertices that do not exist"),
            std::string::npos);
}

TEST_F(MeshIo, BadFilesAreClearErrors) {
  EXPECT_NE(readError(path("missing.obj")).find("no such file"), std::string::npos);
  std::ofstream(path("empty.obj")).close();
  EXPECT_NE(readError(path("empty.obj")).find("the file is empty"), std::string::npos);
  std::ofstream(path("points.obj")) << "v 0 0 0\nv 1 0 0\n";
  EXPECT_NE(readError(path("points.obj")).find("no faces"), std::string::npos);
  std::ofstream(path("garbage.ply")) << "this is not a ply file\n";
  EXPECT_NE(readError(path("garbage.ply")).find("not a readable"), std::string::npos);
  std::ofstream(path("mesh.xyz")) << "1 2 3\n";
  EXPECT_NE(readError(path("mesh.xyz")).find("unknown mesh format"), std::string::npos);
}

}  // namespace
}  // namespace molten
