// molten-mesh convert end to end (issue 18): OBJ, OFF, STL and PLY become the PLY that the
// renderer's plymesh reads, with the same triangles; --normals adds area-weighted vertex normals
// (radial on a sphere); an inside-out mesh comes out flipped; the output must be a PLY.

#include <gtest/gtest.h>

#include "../mesh/test_meshes.h"
#include "../tool_test.h"
#include "molten/mesh/mesh_check.h"
#include "molten/mesh/mesh_io.h"
#include "shapes.h"

namespace {

class MeshConvert : public molten::test::ToolTest {
 protected:
  molten::test::ToolRun convert(const std::string& args) {
    return runCommand(std::string(MOLTEN_MESH) + " convert " + args);
  }
};

TEST_F(MeshConvert, EveryFormatBecomesAPlyWithRadialNormals) {
  const molten::TriangleMesh sphere = molten::test::makeSphere(1.0, 2);
  for (const std::string ext : {".obj", ".off", ".stl", ".ply"}) {
    molten::writeMesh(dir_ / ("sphere" + ext), sphere);
    const molten::test::ToolRun r = convert("sphere" + ext + " out.ply --normals");
    ASSERT_EQ(r.exitCode, 0) << ext << ": " << r.output;
    EXPECT_NE(r.output.find("sphere" + ext + ": 320 triangles, 162 vertices, closed and manifold "
                            "-> out.ply with area-weighted vertex normals"),
              std::string::npos)
        << r.output;
    const molten::render::TriangleMesh ply = molten::render::readPly(dir_ / "out.ply", {});
    EXPECT_EQ(ply.triangleCount(), sphere.triangles.size()) << ext;
    ASSERT_EQ(ply.n.size(), ply.p.size()) << ext;
    for (std::size_t i = 0; i < ply.p.size(); ++i)
      ASSERT_GT(molten::dot(ply.n[i], molten::normalize(ply.p[i])), 0.99f) << ext << " vertex " << i;
  }
  // Without --normals: positions and faces only.
  ASSERT_EQ(convert("sphere.obj plain.ply").exitCode, 0);
  EXPECT_TRUE(molten::render::readPly(dir_ / "plain.ply", {}).n.empty());
}

TEST_F(MeshConvert, InsideOutMeshIsFlipped) {
  molten::TriangleMesh sphere = molten::test::makeSphere(1.0, 1);
  molten::flipOrientation(sphere);
  molten::writeMesh(dir_ / "inverted.obj", sphere);
  const molten::test::ToolRun r = convert("inverted.obj out.ply");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NE(r.output.find("inverted.obj is inside-out (signed volume -"), std::string::npos)
      << r.output;
  EXPECT_FALSE(molten::checkMesh(molten::readMesh(dir_ / "out.ply")).insideOut());
}

TEST_F(MeshConvert, OutputMustBeAPlyAndInputErrorsNameTheFile) {
  molten::writeMesh(dir_ / "sphere.obj", molten::test::makeSphere(1.0, 1));
  molten::test::ToolRun r = convert("sphere.obj out.obj");
  EXPECT_EQ(r.exitCode, 1) << r.output;
  EXPECT_NE(r.output.find("the output must be a .ply file (got 'out.obj')"), std::string::npos);
  write("empty.stl", "");
  r = convert("empty.stl out.ply");
  EXPECT_EQ(r.exitCode, 2) << r.output;
  EXPECT_NE(r.output.find("empty.stl"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir_ / "out.ply"));
}

}  // namespace
