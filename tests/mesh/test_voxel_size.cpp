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

}  // namespace
}  // namespace molten
