// Bad inputs end to end (docs/BAD_INPUTS.md): molten-render, molten-voxelize, molten-imgtool and
// molten-snail are run on broken scenes, meshes, grids and images written here (and on the
// real broken files in ../shared/data). Each refusal is checked for its exit code, its message
// (with file:line:column where the fault has a line) and for leaving no output file behind.

#include <gtest/gtest.h>
#include <openvdb/openvdb.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "molten/grid/vdb_io.h"
#include "../tool_test.h"

namespace fs = std::filesystem;

namespace {

using Outcome = molten::test::ToolRun;

// "line:column" of the first `needle` in `text` (1-based), for expected error locations.
std::string locationOf(const std::string& text, const std::string& needle) {
  const std::size_t at = text.find(needle);
  if (at == std::string::npos) return "(" + needle + " not in the text)";
  const std::size_t newline = text.rfind('\n', at);
  const std::size_t lineStart = newline == std::string::npos ? 0 : newline + 1;
  const auto line = 1 + std::count(text.begin(), text.begin() + std::ptrdiff_t(at), '\n');
  return std::to_string(line) + ":" + std::to_string(at - lineStart + 1);
}

fs::path sharedData(const std::string& relative) {
  return fs::path(MOLTEN_SHARED_DATA_DIR) / relative;
}

class BadInput : public molten::test::ToolTest {
 protected:
  void SetUp() override {
    molten::initializeVdb();
    ToolTest::SetUp();
  }

  Outcome run(const std::string& tool, const std::string& args) {
    return runCommand(tool + " " + args);
  }

  // A refusal: the exit code, every expected message fragment, and nothing written: neither
  // `output` nor any other new file in the test's directory (an AtomicFile temporary).
  void expectRefused(const Outcome& r, int exitCode, const std::vector<std::string>& fragments,
                     const fs::path& output) {
    EXPECT_EQ(r.exitCode, exitCode) << r.output;
    for (const std::string& f : fragments)
      EXPECT_NE(r.output.find(f), std::string::npos) << "missing '" << f << "' in: " << r.output;
    EXPECT_FALSE(fs::exists(output)) << output;
    for (const auto& entry : fs::directory_iterator(dir_))
      EXPECT_EQ(entry.path().filename().string().find(".tmp-"), std::string::npos)
          << entry.path();
  }

  // molten-render on `scene` (written as s.pbrt): the output is out.exr.
  Outcome render(const std::string& scene, const std::string& extra = "") {
    write("s.pbrt", scene);
    return run(MOLTEN_RENDER, "s.pbrt --outfile out.exr --quiet --nthreads 1 " + extra);
  }
  void expectSceneRefused(const std::string& scene, const std::string& needle,
                          const std::string& what) {
    const Outcome r = render(scene);
    expectRefused(r, 2, {"s.pbrt:" + locationOf(scene, needle) + ": ", what}, dir_ / "out.exr");
  }
  void expectRendered(const Outcome& r) {
    EXPECT_EQ(r.exitCode, 0) << r.output;
    EXPECT_TRUE(fs::exists(dir_ / "out.exr")) << r.output;
  }

  // molten-voxelize on `mesh`: the output is out.vdb.
  Outcome voxelize(const fs::path& mesh) {
    return run(MOLTEN_VOXELIZE, mesh.string() + " -o out.vdb --resolution 8 --quiet");
  }
};

constexpr const char* kHeader =
    "LookAt 0 0 5  0 0 0  0 1 0\nCamera \"perspective\" \"float fov\" 30\n"
    "Film \"rgb\" \"integer xresolution\" 4 \"integer yresolution\" 4\n"
    "Sampler \"independent\" \"integer pixelsamples\" 1\nWorldBegin\n";

// A glass sphere glowing with grid `grid` of `file`.
std::string volumeScene(const std::string& file, const std::string& grid) {
  return std::string(kHeader) +
         "AttributeBegin\n  Material \"dielectric\" \"float eta\" 1.5\n"
         "  AreaLightSource \"volume\" \"string filename\" \"" + file + "\" \"string grid\" \"" +
         grid + "\" \"rgb L\" [1 1 1]\n  Shape \"sphere\" \"float radius\" 1\nAttributeEnd\n";
}

// A grid filled with `value` over [-8, 8]³ voxels of (0.1, 0.1, 0.1)·`scale`.
template <typename GridT>
typename GridT::Ptr filledGrid(const std::string& name, typename GridT::ValueType value,
                               const openvdb::Vec3d& voxel = openvdb::Vec3d(0.1)) {
  auto grid = GridT::create(openvdb::zeroVal<typename GridT::ValueType>());
  grid->setName(name);
  auto xf = openvdb::math::Transform::createLinearTransform(1.0);
  xf->preScale(voxel);
  grid->setTransform(xf);
  grid->tree().denseFill(openvdb::CoordBBox({-8, -8, -8}, {8, 8, 8}), value, true);
  return grid;
}

// Binary little-endian PLY of a tetrahedron: `positions` 4×3 floats, faces as given.
std::string binaryPly(const std::vector<float>& positions,
                      const std::vector<std::array<std::uint32_t, 3>>& faces) {
  std::string s = "ply\nformat binary_little_endian 1.0\nelement vertex " +
                  std::to_string(positions.size() / 3) +
                  "\nproperty float x\nproperty float y\nproperty float z\nelement face " +
                  std::to_string(faces.size()) +
                  "\nproperty list uchar uint vertex_indices\nend_header\n";
  s.append(reinterpret_cast<const char*>(positions.data()), positions.size() * sizeof(float));
  for (const auto& f : faces) {
    s += char(3);
    s.append(reinterpret_cast<const char*>(f.data()), sizeof f);
  }
  return s;
}

const std::vector<float> kTetraPoints = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
const std::vector<std::array<std::uint32_t, 3>> kTetraFaces = {
    {0, 2, 1}, {0, 1, 3}, {1, 2, 3}, {0, 3, 2}};

std::string plymeshScene(const std::string& file) {
  return std::string(kHeader) + "Shape \"plymesh\" \"string filename\" \"" + file + "\"\n";
}

}  // namespace

// ---------------------------------------------------------------- molten-render: scene files

TEST_F(BadInput, RenderUnterminatedString) {
  expectSceneRefused(std::string(kHeader) + "Shape \"sphere\" \"float radius\n", "\"float radius",
                     "unterminated string");
}

TEST_F(BadInput, RenderWrongParameterType) {
  expectSceneRefused(std::string(kHeader) + "Shape \"sphere\" \"integer radius\" 1\n",
                     "\"integer radius\"", "parameter 'radius' must have type 'float'");
}

TEST_F(BadInput, RenderStringWhereANumberBelongs) {
  expectSceneRefused(std::string(kHeader) + "Shape \"sphere\" \"float radius\" \"one\"\n",
                     "\"float radius\"", "parameter 'radius' needs numbers");
}

TEST_F(BadInput, RenderIntegerBeyondIntRange) {
  const std::string scene =
      "Camera \"perspective\"\nFilm \"rgb\" \"integer xresolution\" 1e20\nWorldBegin\n";
  expectSceneRefused(scene, "\"integer xresolution\"", "must be an integer in int's range");
}

TEST_F(BadInput, RenderNanAndInfinityInTheScene) {
  expectSceneRefused(std::string(kHeader) +
                         "Shape \"trianglemesh\" \"point3 P\" [0 0 0 1 0 0 0 nan 0]\n",
                     "nan", "expected a finite number (got 'nan')");
  expectSceneRefused("Translate 0 inf 0\n", "inf", "expected a finite number (got 'inf')");
}

TEST_F(BadInput, RenderMissingIncludedFile) {
  expectSceneRefused(std::string(kHeader) + "Include \"nowhere.pbrt\"\n", "Include",
                     "cannot open the included file (got '");
}

TEST_F(BadInput, RenderIncludeOfADevice) {
  expectSceneRefused(std::string(kHeader) + "Import \"/dev/zero\"\n", "Import",
                     "cannot open the included file (got '/dev/zero')");
}

TEST_F(BadInput, RenderRecursiveIncludeOfItself) {
  expectSceneRefused(std::string(kHeader) + "Include \"s.pbrt\"\n", "Include",
                     "recursive Include: the file is already being read");
}

TEST_F(BadInput, RenderMutuallyRecursiveIncludes) {
  write("a.pbrt", "# a\nInclude \"b.pbrt\"\n");
  write("b.pbrt", "\n\n  Import \"a.pbrt\"\n");
  const Outcome r = render(std::string(kHeader) + "Include \"a.pbrt\"\n");
  expectRefused(r, 2, {"b.pbrt:3:3: recursive Import: the file is already being read"},
                dir_ / "out.exr");
}

TEST_F(BadInput, RenderSameFileIncludedTwiceInSequenceIsFine) {
  write("part.pbrt", "Shape \"sphere\" \"float radius\" 0.5\n");
  expectRendered(render(std::string(kHeader) + "Include \"part.pbrt\"\nInclude \"part.pbrt\"\n"));
}

TEST_F(BadInput, RenderMissingSceneFileIsAUsageError) {
  const Outcome r = run(MOLTEN_RENDER, "missing.pbrt --outfile out.exr");
  expectRefused(r, 1, {"missing.pbrt"}, dir_ / "out.exr");
}

TEST_F(BadInput, RenderUnwritableOutputLeavesNothing) {
  write("s.pbrt", std::string(kHeader) + "Shape \"sphere\"\n");
  const Outcome r = run(MOLTEN_RENDER, "s.pbrt --outfile no/such/dir/out.exr --quiet");
  EXPECT_EQ(r.exitCode, 2) << r.output;
  EXPECT_NE(r.output.find("no/such/dir/out.exr"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir_ / "no"));
}

TEST_F(BadInput, RenderUnsupportedFeatureIsNamed) {
  expectSceneRefused(std::string(kHeader) + "Shape \"sphere\"\nMakeNamedMedium \"fog\"\n",
                     "MakeNamedMedium",
                     "MakeNamedMedium is not supported by molten (participating media); "
                     "--lenient renders the scene without it");
  expectSceneRefused("Integrator \"sppm\"\n" + std::string(kHeader), "Integrator",
                     "Integrator \"sppm\" is not supported by molten (stochastic progressive "
                     "photon mapping)");
}

TEST_F(BadInput, RenderLenientWarnsOncePerUnsupportedFeature) {
  write("s.pbrt", std::string(kHeader) +
                      "MakeNamedMedium \"fog\" \"string type\" \"homogeneous\"\n"
                      "MakeNamedMedium \"smoke\" \"string type\" \"homogeneous\"\n"
                      "MediumInterface \"fog\" \"smoke\"\nShape \"sphere\"\n");
  const Outcome r = run(MOLTEN_RENDER, "s.pbrt --outfile out.exr --nthreads 1 --lenient");
  expectRendered(r);
  const std::string warning =
      "s.pbrt:6:1: warning: MakeNamedMedium is not supported by molten (participating media): "
      "rendered without participating media";
  EXPECT_NE(r.output.find(warning), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("warning:"), r.output.rfind("warning:")) << r.output;
}

// ---------------------------------------------------------------- molten-render: plymesh

TEST_F(BadInput, RenderPlyMissing) {
  expectSceneRefused(plymeshScene("none.ply"), "\"string filename\"", "cannot open PLY file");
}

TEST_F(BadInput, RenderPlyWithNanVertex) {
  std::vector<float> p = kTetraPoints;
  p[4] = std::numeric_limits<float>::quiet_NaN();
  write("nan.ply", binaryPly(p, kTetraFaces));
  expectSceneRefused(plymeshScene("nan.ply"), "\"string filename\"",
                     "has vertex 1 with a non-finite coordinate");
}

TEST_F(BadInput, RenderPlyWithZeroFaces) {
  write("nofaces.ply", binaryPly(kTetraPoints, {}));
  expectSceneRefused(plymeshScene("nofaces.ply"), "\"string filename\"", "has no faces");
}

TEST_F(BadInput, RenderPlyWithIndexOutOfRange) {
  write("range.ply", binaryPly(kTetraPoints, {{0, 1, 7}}));
  expectSceneRefused(plymeshScene("range.ply"), "\"string filename\"",
                     "has a face with vertex index 7 out of range");
}

TEST_F(BadInput, RenderPlyTruncated) {
  const std::string ply = binaryPly(kTetraPoints, kTetraFaces);
  write("cut.ply", ply.substr(0, ply.size() - 5));
  expectSceneRefused(plymeshScene("cut.ply"), "\"string filename\"", "ends early");
}

TEST_F(BadInput, RenderPlyWithHugeElementCountAndNoProperties) {
  write("huge.ply", "ply\nformat ascii 1.0\nelement junk 18446744073709551615\nend_header\n");
  expectSceneRefused(plymeshScene("huge.ply"), "\"string filename\"",
                     "has an element 'junk' without properties");
}

TEST_F(BadInput, RenderPlyWithNegativeListLength) {
  write("negative.ply",
        "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
        "property float z\nelement face 1\nproperty list int int vertex_indices\nend_header\n"
        "0 0 0\n1 0 0\n0 1 0\n-3 0 1 2\n");
  expectSceneRefused(plymeshScene("negative.ply"), "\"string filename\"",
                     "has a list length that is not a whole number");
}

TEST_F(BadInput, RenderTriangleMeshIndexOutOfRange) {
  expectSceneRefused(std::string(kHeader) +
                         "Shape \"trianglemesh\" \"point3 P\" [0 0 0 1 0 0 0 1 0] "
                         "\"integer indices\" [0 1 3]\n",
                     "\"integer indices\"", "vertex index 3 is out of range (3 vertices)");
}

// ---------------------------------------------------------------- molten-render: VDB grids

TEST_F(BadInput, RenderVdbMissing) {
  expectSceneRefused(volumeScene("none.vdb", "emission"), "\"string filename\"",
                     "none.vdb: no such file");
}

TEST_F(BadInput, RenderVdbTruncated) {
  molten::writeGrids(dir_ / "whole.vdb", {filledGrid<openvdb::FloatGrid>("emission", 1.f)});
  std::ifstream in(dir_ / "whole.vdb", std::ios::binary);
  const std::string bytes{std::istreambuf_iterator<char>(in), {}};
  for (const std::size_t keep : {std::size_t(7), bytes.size() / 2}) {
    write("cut.vdb", bytes.substr(0, keep));
    const Outcome r = render(volumeScene("cut.vdb", "emission"));
    expectRefused(r, 2, {"s.pbrt:" + locationOf(volumeScene("cut.vdb", ""), "\"string filename\""),
                         "cut.vdb: "},
                  dir_ / "out.exr");
  }
}

TEST_F(BadInput, RenderVdbThatIsText) {
  write("text.vdb", "this is not a VDB file\n");
  expectSceneRefused(volumeScene("text.vdb", "emission"), "\"string filename\"",
                     "text.vdb: not a readable VDB file");
}

TEST_F(BadInput, RenderVdbWithCorruptBytes) {
  molten::writeGrids(dir_ / "whole.vdb", {filledGrid<openvdb::FloatGrid>("emission", 1.f)},
                     {molten::Compression::None, false});
  std::ifstream in(dir_ / "whole.vdb", std::ios::binary);
  std::string bytes{std::istreambuf_iterator<char>(in), {}};
  for (std::size_t i = bytes.size() / 3; i < bytes.size(); i += 7) bytes[i] = char(0xff);
  write("corrupt.vdb", bytes);
  const Outcome r = render(volumeScene("corrupt.vdb", "emission"));
  // Either refused or rendered; never a crash, a hang or a partial image.
  EXPECT_TRUE(r.exitCode == 0 || r.exitCode == 2) << r.output;
  if (r.exitCode == 2) {
    EXPECT_NE(r.output.find("corrupt.vdb"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(dir_ / "out.exr"));
  }
}

TEST_F(BadInput, RenderVdbGridOfTheWrongName) {
  molten::writeGrids(dir_ / "g.vdb", {filledGrid<openvdb::FloatGrid>("density", 1.f)});
  expectSceneRefused(volumeScene("g.vdb", "emission"), "\"string filename\"",
                     "no grid named 'emission'; grids present: 'density' (float)");
}

TEST_F(BadInput, RenderVdbDoubleGrid) {
  molten::writeGrids(dir_ / "d.vdb", {filledGrid<openvdb::DoubleGrid>("emission", 1.0)});
  expectSceneRefused(volumeScene("d.vdb", "emission"), "\"string filename\"",
                     "grid 'emission' holds double values; an emission field needs a float grid");
}

TEST_F(BadInput, RenderVdbIntegerGrid) {
  molten::writeGrids(dir_ / "i.vdb", {filledGrid<openvdb::Int32Grid>("emission", 1)});
  expectSceneRefused(volumeScene("i.vdb", "emission"), "\"string filename\"",
                     "grid 'emission' holds int32 values");
}

TEST_F(BadInput, RenderVdbEmittingBackground) {
  auto grid = openvdb::FloatGrid::create(1.f);
  grid->setName("emission");
  molten::writeGrids(dir_ / "bg.vdb", {grid});
  expectSceneRefused(volumeScene("bg.vdb", "emission"), "\"string filename\"",
                     "its background value emits");
}

TEST_F(BadInput, RenderVdbHalfFloatGridIsRead) {
  molten::writeGrids(dir_ / "h.vdb", {filledGrid<openvdb::FloatGrid>("emission", 1.f)},
                     {molten::Compression::Blosc, true});
  expectRendered(render(volumeScene("h.vdb", "emission")));
}

TEST_F(BadInput, RenderVdbNonUniformVoxelSizeIsRead) {
  molten::writeGrids(dir_ / "nu.vdb", {filledGrid<openvdb::FloatGrid>(
                                          "emission", 1.f, openvdb::Vec3d(0.1, 0.2, 0.05))});
  expectRendered(render(volumeScene("nu.vdb", "emission")));
}

TEST_F(BadInput, RenderVdbEmptyGridIsRead) {
  auto grid = openvdb::FloatGrid::create(0.f);
  grid->setName("emission");
  molten::writeGrids(dir_ / "empty.vdb", {grid});
  expectRendered(render(volumeScene("empty.vdb", "emission")));
}

class SharedVdb : public BadInput {
 protected:
  void SetUp() override {
    if (!fs::exists(sharedData("vdb")))
      GTEST_SKIP() << "no shared data at " << MOLTEN_SHARED_DATA_DIR;
    BadInput::SetUp();
  }
};

TEST_F(SharedVdb, PointDataGridIsRefused) {
  const std::string file = sharedData("vdb/vtkdata_sphere_points.vdb").string();
  const std::string scene = volumeScene(file, "points");
  const Outcome r = render(scene);
  expectRefused(r, 2,
                {"s.pbrt:" + locationOf(scene, "\"string filename\"") + ": ",
                 "grid 'points' holds ptdataidx32 values; an emission field needs a float grid"},
                dir_ / "out.exr");
}

TEST_F(SharedVdb, DuplicateGridNamesAreAmbiguous) {
  const std::string file = sharedData("vdb/arnold-usd_test_2315_data_grids.vdb").string();
  const std::string scene = volumeScene(file, "density");
  expectRefused(render(scene), 2,
                {"s.pbrt:" + locationOf(scene, "\"string filename\"") + ": ",
                 "3 grids are named 'density', so the name does not say which one to read"},
                dir_ / "out.exr");
}

TEST_F(SharedVdb, EmptyGridsRender) {
  expectRendered(
      render(volumeScene(sharedData("vdb/openusd_smoke_000001.vdb").string(), "density")));
}

TEST_F(SharedVdb, NonUniformVoxelsRender) {
  expectRendered(
      render(volumeScene(sharedData("vdb/openusd_densityAndHeat.vdb").string(), "heat")));
}

TEST_F(SharedVdb, HalfFloatVectorGridRendersAsRgb) {
  // Blender's mantaflow cache stores `velocity` as half-float vec3s: read as an RGB field.
  expectRendered(render(
      volumeScene(sharedData("vdb/c42-blender-mantaflow_fluid_data_0010.vdb").string(), "velocity")));
}

// ---------------------------------------------------------------- molten-voxelize: meshes

TEST_F(BadInput, VoxelizeObjWithNanVertices) {
  const fs::path mesh = write("nan.obj", "v 0 0 0\nv nan 0 0\nv 0 1 0\nv 0 0 1\n"
                                         "f 1 3 2\nf 1 2 4\nf 2 3 4\nf 1 4 3\n");
  expectRefused(voxelize(mesh), 2,
                {"nan.obj: ", "faces refer to vertices that do not exist", "such as 'nan'"},
                dir_ / "out.vdb");
}

TEST_F(BadInput, VoxelizePlyWithNanVertices) {
  std::vector<float> p = kTetraPoints;
  p[0] = std::numeric_limits<float>::quiet_NaN();
  const fs::path mesh = write("nan.ply", binaryPly(p, kTetraFaces));
  expectRefused(voxelize(mesh), 2, {"nan.ply", "NaN"}, dir_ / "out.vdb");
}

TEST_F(BadInput, VoxelizeObjWithZeroFaces) {
  const fs::path mesh = write("nofaces.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n");
  expectRefused(voxelize(mesh), 2, {"nofaces.obj: the mesh has no faces (3 vertices)"},
                dir_ / "out.vdb");
}

TEST_F(BadInput, VoxelizePlyWithZeroFaces) {
  const fs::path mesh = write("nofaces.ply", binaryPly(kTetraPoints, {}));
  expectRefused(voxelize(mesh), 2, {"nofaces.ply: the mesh has no faces (4 vertices)"},
                dir_ / "out.vdb");
}

TEST_F(BadInput, VoxelizeObjWithIndexOutOfRange) {
  const fs::path mesh = write("range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n");
  expectRefused(voxelize(mesh), 2, {"range.obj: 1 faces refer to vertices that do not exist"},
                dir_ / "out.vdb");
}

TEST_F(BadInput, VoxelizePlyWithIndexOutOfRange) {
  const fs::path mesh = write("range.ply", binaryPly(kTetraPoints, {{0, 1, 9}}));
  expectRefused(voxelize(mesh), 2, {"range.ply: ", "do not exist"}, dir_ / "out.vdb");
}

TEST_F(BadInput, VoxelizeTruncatedBinaryPly) {
  const std::string ply = binaryPly(kTetraPoints, kTetraFaces);
  const fs::path mesh = write("cut.ply", ply.substr(0, ply.size() - 20));
  expectRefused(voxelize(mesh), 2, {"cut.ply: "}, dir_ / "out.vdb");
}

TEST_F(BadInput, VoxelizePlyWithoutEndHeader) {
  const fs::path mesh =
      write("hang.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n");
  expectRefused(voxelize(mesh), 2,
                {"hang.ply: not a readable .ply mesh (its header has no 'end_header')"},
                dir_ / "out.vdb");
}

TEST_F(BadInput, VoxelizeOffWithImpossibleCounts) {
  const fs::path mesh = write("huge.off", "OFF\n3 100000000 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  expectRefused(voxelize(mesh), 2,
                {"huge.off: the file ends after 1 of 100000000 faces"},
                dir_ / "out.vdb");
}

// OpenMesh's OFF reader loops over its counts on a failed stream, so every departure from plain
// OFF is refused before it reads the file, with the line at fault.
TEST_F(BadInput, VoxelizeOffOutsidePlainGrammar) {
  const std::string tetraBody = "0 0 0\n1 0 0\n0 1 0\n0 0 1\n";
  const std::string tetraFaces = "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";
  struct Case {
    const char* name;
    std::string text;
    const char* message;
  };
  const Case cases[] = {
      {"negative.off", "OFF\n-8 l\n", "negative.off:2: expected the counts 'VERTICES FACES EDGES'"},
      {"variant.off", "COFF\n4 4 0\n" + tetraBody + tetraFaces,
       "variant.off:1: expected 'OFF' alone on the first line"},
      {"inline.off", "OFF 4 4 0\n" + tetraBody + tetraFaces,
       "inline.off:1: expected 'OFF' alone on the first line"},
      {"comment.off", "OFF\n# a tetrahedron\n4 4 0\n" + tetraBody + tetraFaces,
       "comment.off:2: comments are not supported in OFF files"},
      {"nan.off", "OFF\n4 4 0\n0 0 0\nnan 0 0\n0 1 0\n0 0 1\n" + tetraFaces,
       "nan.off:4: expected a vertex 'X Y Z' of three decimal numbers (got 'nan 0 0')"},
      {"range.off", "OFF\n4 4 0\n0 0 0\n1e39 0 0\n0 1 0\n0 0 1\n" + tetraFaces,
       "range.off:4: a vertex coordinate beyond float range"},
      {"index.off", "OFF\n4 4 0\n" + tetraBody + "3 0 2 1\n3 0 1 4\n3 0 3 2\n3 1 2 3\n",
       "index.off:8: a face vertex index that is not one of the 4 vertices (got '3 0 1 4')"},
      {"face.off", "OFF\n4 4 0\n" + tetraBody + "3 0 2 1 3 0 1 3\n3 0 3 2\n3 1 2 3\n",
       "face.off:7: expected a face 'K i1 .. iK' with K >= 3 vertex indices"},
      {"short.off", "OFF\n4 4 0\n" + tetraBody + "3 0 2 1\n3 0 1 3\n3 0 3 2\n",
       "short.off: the file ends after 3 of 4 faces"},
      {"extra.off", "OFF\n4 4 0\n" + tetraBody + tetraFaces + "3 0 1 2\n",
       "extra.off:11: more lines after the last face than the header counts"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    expectRefused(voxelize(write(c.name, c.text)), 2, {c.message}, dir_ / "out.vdb");
  }
  // The same tetrahedron in plain OFF (blank lines and CRLF allowed) is read.
  const fs::path good = write("good.off", "OFF\r\n4 4 0\r\n\n" + tetraBody + tetraFaces + "\n");
  const Outcome r = voxelize(good);
  EXPECT_EQ(r.exitCode, 0) << r.output;
}

TEST_F(BadInput, VoxelizeEmptyAndUnknownFiles) {
  expectRefused(voxelize(write("empty.obj", "")), 2, {"empty.obj: the file is empty"},
                dir_ / "out.vdb");
  expectRefused(voxelize(write("mesh.xyz", "1 2 3\n")), 2, {"unknown mesh format '.xyz'"},
                dir_ / "out.vdb");
  expectRefused(voxelize(dir_ / "missing.obj"), 2, {"missing.obj: no such file"},
                dir_ / "out.vdb");
}

TEST_F(BadInput, VoxelizeOpenMeshIsRefused) {
  const fs::path mesh = write("open.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n"
                                          "f 1 3 2\nf 1 2 4\nf 2 3 4\n");
  expectRefused(voxelize(mesh), 2, {"open.obj"}, dir_ / "out.vdb");
}

// ---------------------------------------------------------------- molten-imgtool

TEST_F(BadInput, ImgtoolTruncatedExr) {
  write("s.pbrt", std::string(kHeader) + "LightSource \"infinite\"\nShape \"sphere\"\n");
  ASSERT_EQ(run(MOLTEN_RENDER, "s.pbrt --outfile whole.exr --quiet").exitCode, 0);
  std::ifstream in(dir_ / "whole.exr", std::ios::binary);
  const std::string bytes{std::istreambuf_iterator<char>(in), {}};
  write("cut.exr", bytes.substr(0, bytes.size() / 2));
  expectRefused(run(MOLTEN_IMGTOOL, "topng cut.exr out.png"), 2, {"cut.exr"}, dir_ / "out.png");
  expectRefused(run(MOLTEN_IMGTOOL, "stats cut.exr"), 2, {"cut.exr"}, dir_ / "out.png");
}

TEST_F(BadInput, ImgtoolTextFileAsImage) {
  write("text.exr", "not an image\n");
  expectRefused(run(MOLTEN_IMGTOOL, "topng text.exr out.png"), 2,
                {"text.exr: not an OpenEXR image"}, dir_ / "out.png");
}

TEST_F(BadInput, ImgtoolPngWhereAnExrBelongsSaysSo) {
  write("s.pbrt", std::string(kHeader) + "LightSource \"infinite\"\nShape \"sphere\"\n");
  ASSERT_EQ(run(MOLTEN_RENDER, "s.pbrt --outfile x.png --quiet").exitCode, 0);
  expectRefused(run(MOLTEN_IMGTOOL, "topng x.png out.png"), 2,
                {"x.png: not an OpenEXR image (molten-render and molten-imgtool read .exr files; "
                 "'molten-imgtool stats' also reads PNG)"},
                dir_ / "out.png");
  // stats reads the PNG itself: 4x4 pixels of the sphere's white environment.
  const Outcome r = run(MOLTEN_IMGTOOL, "stats x.png");
  EXPECT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NE(r.output.find("x.png: 4x4 (data window at 0,0 of 4x4), PNG: the stored sRGB-encoded "
                          "values in [0, 1]"),
            std::string::npos)
      << r.output;
}

TEST_F(BadInput, ImgtoolMergeOfDifferentSizes) {
  write("a.pbrt", std::string(kHeader) + "Shape \"sphere\"\n");
  std::string other = std::string(kHeader) + "Shape \"sphere\"\n";
  const std::string four = "\"integer yresolution\" 4";
  other.replace(other.find(four), four.size(), "\"integer yresolution\" 3");
  write("b.pbrt", other);
  ASSERT_EQ(run(MOLTEN_RENDER, "a.pbrt --outfile a.exr --quiet").exitCode, 0);
  ASSERT_EQ(run(MOLTEN_RENDER, "b.pbrt --outfile b.exr --quiet").exitCode, 0);
  expectRefused(run(MOLTEN_IMGTOOL, "merge -o out.exr a.exr b.exr"), 2,
                {"merge: the images differ in display window or channels"}, dir_ / "out.exr");
}

TEST_F(BadInput, ImgtoolMissingImageIsAUsageError) {
  expectRefused(run(MOLTEN_IMGTOOL, "topng none.exr out.png"), 1, {"none.exr"}, dir_ / "out.png");
}

// ---------------------------------------------------------------- warnings (issue 18)

// What loads but is probably not meant: one line each at the light's file:line:column.
class Warning : public BadInput {
 protected:
  // Renders `scene` (s.pbrt) without --quiet; it must succeed.
  std::string renderWarnings(const std::string& scene, const std::string& extra = "") {
    write("s.pbrt", scene);
    const Outcome r = run(MOLTEN_RENDER, "s.pbrt --outfile out.exr --nthreads 1 " + extra);
    EXPECT_EQ(r.exitCode, 0) << r.output;
    return r.output;
  }
  std::string at(const std::string& scene) {
    return "s.pbrt:" + locationOf(scene, "AreaLightSource") + ": warning: VolumeLight: ";
  }
  // `grid` written to g.vdb, lighting the unit sphere, gives the warning `what`.
  void expectWarning(const openvdb::GridBase::Ptr& grid, const std::string& what) {
    molten::writeGrids(dir_ / "g.vdb", {grid});
    const std::string scene = volumeScene("g.vdb", grid->getName());
    const std::string out = renderWarnings(scene);
    EXPECT_NE(out.find(at(scene) + what), std::string::npos) << out;
  }
};

TEST_F(Warning, NoneForAGridThatFillsTheGlass) {
  molten::writeGrids(dir_ / "g.vdb", {filledGrid<openvdb::FloatGrid>("emission", 1.f)});
  const std::string out = renderWarnings(volumeScene("g.vdb", "emission"));
  EXPECT_EQ(out.find("warning"), std::string::npos) << out;
}

TEST_F(Warning, GridCoveringLittleOfTheShapeShowsBothBoxes) {
  // A sphere of radius 80 around a grid over [-0.85, 0.85]^3: the grid lives in object space.
  molten::writeGrids(dir_ / "g.vdb", {filledGrid<openvdb::FloatGrid>("emission", 1.f)});
  std::string scene = volumeScene("g.vdb", "emission");
  const std::string radius = "\"float radius\" 1\n";
  scene.replace(scene.find(radius), radius.size(), "\"float radius\" 80\n");
  const std::string out = renderWarnings(scene);
  EXPECT_NE(out.find(at(scene) + "the active box [-0.85 -0.85 -0.85] .. [0.85 0.85 0.85] of the "
                                 "grid 'emission' covers 0% of the shape's bounds [-80 -80 -80] "
                                 ".. [80 80 80] (the grid lives in the shape's object space"),
            std::string::npos)
      << out;
  // One line each: this, the zero power (64 power samples on the sphere all miss the grid), the
  // power and the image.
  EXPECT_NE(out.find("s.pbrt:" + locationOf(scene, "AreaLightSource") +
                     ": warning: VolumeLight power is 0"),
            std::string::npos)
      << out;
  EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 4) << out;
}

TEST_F(Warning, ZeroPowerIsNamed) {
  auto grid = filledGrid<openvdb::FloatGrid>("emission", 1.f);
  grid->transform().postTranslate(openvdb::Vec3d(5, 0, 0));  // beside the unit sphere
  molten::writeGrids(dir_ / "g.vdb", {grid});
  const std::string scene = volumeScene("g.vdb", "emission");
  const std::string out = renderWarnings(scene);
  EXPECT_NE(out.find("s.pbrt:" + locationOf(scene, "AreaLightSource") +
                     ": warning: VolumeLight power is 0: no emission reaches the glass's surface"),
            std::string::npos)
      << out;
  EXPECT_NE(out.find("covers 0% of the shape's bounds [-1 -1 -1] .. [1 1 1]"), std::string::npos)
      << out;
}

// Reference mode samples no VolumeLight faces: no power estimate, and a light cache is unused.
TEST_F(Warning, ReferenceModeNamesAnUnusedLightCache) {
  molten::writeGrids(dir_ / "g.vdb", {filledGrid<openvdb::FloatGrid>("emission", 1.f)});
  std::string scene = volumeScene("g.vdb", "emission");
  scene.insert(0, "Integrator \"path\" \"string volumemode\" \"reference\"\n");
  const std::string out = renderWarnings(scene, "--light-cache l.cache");
  EXPECT_NE(out.find("warning: --light-cache l.cache is not used: Integrator \"string volumemode\" "
                     "\"reference\" needs no face powers"),
            std::string::npos)
      << out;
  EXPECT_FALSE(std::filesystem::exists(dir_ / "l.cache"));
}

// "rgb L" on grids that ignore it, kelvin in an emission grid and emission in a temperature grid.
TEST_F(Warning, ValuesAndParametersThatDoNotFitTheGrid) {
  const std::vector<std::pair<openvdb::GridBase::Ptr, std::string>> cases = {
      {filledGrid<openvdb::Vec3SGrid>("Le", openvdb::Vec3s(1, 0.5f, 0.2f)),
       "\"rgb L\" is ignored: the grid 'Le' is a Vec3f grid, whose values are the colour "
       "(\"float scale\" applies)"},
      {filledGrid<openvdb::FloatGrid>("temperature", 1500.f),
       "\"rgb L\" is ignored: the grid 'temperature' holds temperatures, whose colour is the "
       "blackbody's"},
      {filledGrid<openvdb::FloatGrid>("emission", 1200.f),
       "the grid 'emission' holds 1200 to 1200, values that look like temperatures in kelvin "
       "but are rendered as emission"},
      {filledGrid<openvdb::FloatGrid>("temperature", 2.f),
       "the grid 'temperature' holds 2 to 2, no voxel above the temperaturecutoff of 100 K "
       "after temperatureoffset and temperaturescale: values that look like emission"}};
  for (const auto& [grid, what] : cases) expectWarning(grid, what);
}

TEST_F(Warning, QuietSilencesThemAndStatsListsThem) {
  molten::writeGrids(dir_ / "e.vdb", {filledGrid<openvdb::FloatGrid>("emission", 1200.f)});
  const std::string scene = volumeScene("e.vdb", "emission");
  const std::string out = renderWarnings(scene, "--quiet --stats stats.json");
  EXPECT_EQ(out, "");
  std::ifstream in(dir_ / "stats.json");
  const std::string json{std::istreambuf_iterator<char>(in), {}};
  EXPECT_NE(json.find("\"warnings\": [\n    \"" + at(scene) + "the grid 'emission' holds 1200"),
            std::string::npos)
      << json;
  molten::writeGrids(dir_ / "g.vdb", {filledGrid<openvdb::FloatGrid>("emission", 1.f)});
  renderWarnings(volumeScene("g.vdb", "emission"), "--quiet --stats ok.json");
  std::ifstream ok(dir_ / "ok.json");
  const std::string none{std::istreambuf_iterator<char>(ok), {}};
  EXPECT_NE(none.find("\"warnings\": []\n}"), std::string::npos) << none;
}

// ---------------------------------------------------------------- molten-voxelize errors name
// the mesh (issue 18)

TEST_F(BadInput, VoxelizeErrorsNameTheMesh) {
  write("tetra.ply", binaryPly(kTetraPoints, kTetraFaces));
  const std::string header = "LookAt 0 0 5  0 0 0  0 1 0\nCamera \"perspective\"\nWorldBegin\n";
  write("elsewhere.pbrt", header + "Shape \"plymesh\" \"string filename\" \"other.ply\"\n");
  expectRefused(run(MOLTEN_VOXELIZE, "tetra.ply -o out.vdb --camera elsewhere.pbrt"), 2,
                {"elsewhere.pbrt: no Shape \"plymesh\" names tetra.ply, so --camera cannot tell "
                 "where the mesh is"},
                dir_ / "out.vdb");
  write("include.pbrt", header + "Include \"more.pbrt\"\n");
  expectRefused(run(MOLTEN_VOXELIZE, "tetra.ply -o out.vdb --camera include.pbrt"), 2,
                {"include.pbrt:4:1: the --camera reader does not follow Include; give "
                 "--voxel-size or --resolution instead (voxelizing tetra.ply)"},
                dir_ / "out.vdb");
  write("on.pbrt", "LookAt 0 0 0  0 0 1  0 1 0\nCamera \"perspective\"\nWorldBegin\n"
                   "Shape \"plymesh\" \"string filename\" \"tetra.ply\"\n");
  expectRefused(run(MOLTEN_VOXELIZE, "tetra.ply -o out.vdb --camera on.pbrt"), 2,
                {"tetra.ply: the camera sits on the mesh"}, dir_ / "out.vdb");
  // Between the voxel centres 0 and 10: no voxel lies inside.
  write("far.ply", binaryPly({5, 5, 5, 6, 5, 5, 5, 6, 5, 5, 5, 6}, kTetraFaces));
  expectRefused(run(MOLTEN_VOXELIZE, "far.ply -o out.vdb --voxel-size 10"), 2,
                {"far.ply: ", "no voxel centre lies inside"}, dir_ / "out.vdb");
}

// ---------------------------------------------------------------- molten-snail

TEST_F(BadInput, SnailOutOfRangeOptions) {
  expectRefused(run(MOLTEN_SNAIL, "-o out.ply --turns 0"), 1, {"turns must lie in [1, 8]"},
                dir_ / "out.ply");
  expectRefused(run(MOLTEN_SNAIL, "-o out.ply --triangles 10"), 1,
                {"triangle target must lie in [2000, 20000000]"}, dir_ / "out.ply");
  expectRefused(run(MOLTEN_SNAIL, "-o out.ply --length -1"), 1, {"length must be positive"},
                dir_ / "out.ply");
}

TEST_F(BadInput, SnailUnknownOutputFormat) {
  expectRefused(run(MOLTEN_SNAIL, "-o out.xyz --triangles 2000"), 1,
                {"unknown mesh format '.xyz'"}, dir_ / "out.xyz");
}
