#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>

#include "molten/core/error.h"
#include "molten/mesh/voxel_size.h"
#include "test_meshes.h"

namespace molten {
namespace {

namespace fs = std::filesystem;

fs::path writeScene(const std::string& name, const std::string& text) {
  const fs::path p = fs::temp_directory_path() / ("molten_camera_" + name + ".pbrt");
  std::ofstream(p) << text;
  return p;
}

TEST(VoxelSize, ResolutionDividesTheLargestExtent) {
  TriangleMesh m = test::makeSphere(2.0, 1);
  for (Vec3f& p : m.points) p.y *= 0.5f;
  EXPECT_NEAR(voxelSizeForResolution(m, 100), 4.0 / 100, 1e-6);
}

TEST(VoxelSize, CameraFootprintAtTheNearestVertex) {
  const fs::path scene = writeScene("lookat",
      "# a comment\nLookAt 0 0 5  0 0 0  0 1 0\nCamera \"perspective\" \"float fov\" [ 45 ]\n"
      "Sampler \"halton\" \"integer pixelsamples\" 16\n"
      "Film \"rgb\" \"integer xresolution\" [400] \"integer yresolution\" [200]\n"
      "  \"string filename\" \"x.exr\"\nWorldBegin\nShape \"sphere\"\n");
  const PbrtCamera camera = readPbrtCamera(scene);
  EXPECT_NEAR(camera.position.z, 5.0, 1e-12);
  EXPECT_EQ(camera.fovDegrees, 45);
  EXPECT_EQ(camera.xResolution, 400);
  EXPECT_EQ(camera.yResolution, 200);
  const TriangleMesh sphere = test::makeSphere(1.0, 2);  // a vertex at (0, 0, 1)? nearest 4 away
  double nearest = 1e30;
  for (const Vec3f& p : sphere.points) nearest = std::min(nearest, length(Vec3d(p) - camera.position));
  const double pixel = 2 * nearest * std::tan(22.5 * std::numbers::pi / 180) / 200;
  EXPECT_NEAR(voxelSizeForCamera(camera, sphere, 2.0), 2 * pixel, 1e-9);
  fs::remove(scene);
}

TEST(VoxelSize, TransformDirectivesPlaceTheCamera) {
  // camera-from-world = Translate(0 0 7) · Rotate(90 about y): the camera sits at R⁻¹·(0 0 -7).
  const fs::path scene = writeScene("transform",
      "Translate 0 0 7\nRotate 90 0 1 0\nCamera \"perspective\"\nWorldBegin\n");
  const PbrtCamera camera = readPbrtCamera(scene);
  EXPECT_NEAR(camera.position.x, 7.0, 1e-9);
  EXPECT_NEAR(camera.position.y, 0.0, 1e-9);
  EXPECT_NEAR(camera.position.z, 0.0, 1e-9);
  EXPECT_EQ(camera.fovDegrees, 90);  // pbrt-v4's default
  fs::remove(scene);
  // pbrt's Transform lists the matrix column by column: the translation comes last.
  const fs::path matrix = writeScene("matrix",
      "Transform [1 0 0 0  0 1 0 0  0 0 1 0  1 2 3 1]\nCamera \"perspective\"\nWorldBegin\n");
  const PbrtCamera moved = readPbrtCamera(matrix);
  EXPECT_NEAR(moved.position.x, -1.0, 1e-12);
  EXPECT_NEAR(moved.position.y, -2.0, 1e-12);
  EXPECT_NEAR(moved.position.z, -3.0, 1e-12);
  fs::remove(matrix);
}

TEST(VoxelSize, UnsupportedCameraIsAnErrorWithItsLocation) {
  const fs::path scene = writeScene("ortho", "LookAt 0 0 5 0 0 0 0 1 0\n  Camera \"orthographic\"\n");
  try {
    readPbrtCamera(scene);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(":2:3: --camera reads only a \"perspective\" camera"),
              std::string::npos) << e.what();
  }
  fs::remove(scene);
  const fs::path none = writeScene("none", "WorldBegin\n");
  EXPECT_THROW(readPbrtCamera(none), InputError);
  fs::remove(none);
}

// The voxel follows the transform in force at the shape: Translate 0 0 -3 and Scale 2 move the
// unit sphere away from the camera and make each mesh unit 2 world units long.
TEST(VoxelSize, CameraAppliesTheShapesTransform) {
  const fs::path dir = fs::temp_directory_path() / "molten_camera_placed";
  fs::create_directories(dir);
  const TriangleMesh sphere = test::makeSphere(1.0, 2);
  // The distance from the camera at z = 5 to the nearest vertex, scaled by s and moved by dz.
  auto nearestPlaced = [&](double s, double dz) {
    double nearest = 1e30;
    for (const Vec3f& p : sphere.points)
      nearest = std::min(nearest, length(Vec3d(s * p.x, s * p.y, dz + s * p.z) - Vec3d(0, 0, 5)));
    return nearest;
  };
  const std::string header =
      "LookAt 0 0 5  0 0 0  0 1 0\nCamera \"perspective\" \"float fov\" 45\n"
      "Film \"rgb\" \"integer xresolution\" 400 \"integer yresolution\" 200\nWorldBegin\n";
  std::ofstream(dir / "placed.pbrt")
      << header << "Translate 5 0 0\nAttributeBegin\n  Identity\n  Translate 0 0 -3\n"
      << "  Scale 2 2 2\n  Shape \"plymesh\" \"string filename\" \"sphere.ply\"\nAttributeEnd\n"
      << "Shape \"plymesh\" \"string filename\" \"other.ply\"\n";
  const PbrtCamera camera = readPbrtCamera(dir / "placed.pbrt", dir / "sphere.ply");
  ASSERT_EQ(camera.meshPlacements.size(), 1u);
  EXPECT_NEAR(voxelSizeForCamera(camera, sphere, 2.0),
              2 * pixelFootprint(camera, nearestPlaced(2, -3)) / 2, 1e-9);
  // Placed twice: the nearer placement decides.
  std::ofstream(dir / "twice.pbrt")
      << header << "Shape \"plymesh\" \"string filename\" \"sphere.ply\"\n"
      << "Translate 0 0 3\nShape \"plymesh\" \"string filename\" \"./sphere.ply\"\n";
  const PbrtCamera twice = readPbrtCamera(dir / "twice.pbrt", dir / "sphere.ply");
  ASSERT_EQ(twice.meshPlacements.size(), 2u);
  EXPECT_NEAR(voxelSizeForCamera(twice, sphere, 1.0), pixelFootprint(twice, nearestPlaced(1, 3)),
              1e-9);
  fs::remove_all(dir);
}

TEST(VoxelSize, CameraRefusesWhatItCannotPlace) {
  const fs::path dir = fs::temp_directory_path() / "molten_camera_refused";
  fs::create_directories(dir);
  const std::string header = "LookAt 0 0 5  0 0 0  0 1 0\nCamera \"perspective\"\nWorldBegin\n";
  auto error = [&](const std::string& name, const std::string& world) {
    std::ofstream(dir / name) << header << world;
    try {
      readPbrtCamera(dir / name, dir / "mesh.ply");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_NE(error("none.pbrt", "Shape \"sphere\"\n")
                .find("none.pbrt: no Shape \"plymesh\" names " + (dir / "mesh.ply").string()),
            std::string::npos);
  EXPECT_NE(error("include.pbrt", "Include \"more.pbrt\"\n")
                .find("include.pbrt:4:1: the --camera reader does not follow Include"),
            std::string::npos);
  EXPECT_NE(error("object.pbrt",
                  "ObjectBegin \"glass\"\n  Shape \"plymesh\" \"string filename\" \"mesh.ply\"\n"
                  "ObjectEnd\n")
                .find("object.pbrt:5:3: the --camera reader does not place shapes inside "
                      "ObjectBegin/ObjectEnd"),
            std::string::npos);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace molten
