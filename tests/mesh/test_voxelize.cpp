#include <gtest/gtest.h>
#include <openvdb/openvdb.h>

#include <cmath>
#include <filesystem>
#include <numbers>

#include "molten/core/error.h"
#include "molten/grid/grid_summary.h"
#include "molten/mesh/emission_rules.h"
#include "molten/mesh/mesh_check.h"
#include "molten/mesh/mesh_io.h"
#include "molten/mesh/voxel_size.h"
#include "molten/mesh/voxelize.h"
#include "molten/mesh/winding_number.h"
#include "test_meshes.h"

namespace molten {
namespace {

using openvdb::FloatGrid;

const FloatGrid& asFloat(const GridPtr& g) { return dynamic_cast<const FloatGrid&>(*g); }

Interior voxelizeSphere(double r, double h, bool windingNumber, double exactDepth = 0,
                        int subdivisions = 5) {
  VoxelizeOptions options;
  options.voxelSize = h;
  options.windingNumber = windingNumber;
  options.exactDepth = exactDepth;
  options.quiet = true;
  return voxelizeInterior(test::makeSphere(r, subdivisions), options);
}

// Every active voxel (or tile) of the interior, with its world-space centre.
template <typename Fn>
void forEachActiveVoxelBox(const FloatGrid& grid, const Fn& fn) {
  for (auto it = grid.cbeginValueOn(); it; ++it) fn(it.getBoundingBox(), *it);
}

TEST(Voxelize, SphereVoxelCountMatchesItsVolumeAndCentresLieInside) {
  const double r = 1.0, h = 1.0 / 20;
  const Interior interior = voxelizeSphere(r, h, false);
  const FloatGrid& grid = asFloat(interior.distance);
  const double expected = 4.0 / 3.0 * std::numbers::pi * std::pow(r / h, 3);
  EXPECT_NEAR(double(grid.activeVoxelCount()), expected, 0.02 * expected);
  EXPECT_GT(grid.tree().activeTileCount(), 0u) << "the deep interior should be tiles";
  forEachActiveVoxelBox(grid, [&](const openvdb::CoordBBox& box, float distance) {
    for (int corner = 0; corner < 8; ++corner) {
      const openvdb::Coord c((corner & 1) ? box.max().x() : box.min().x(),
                             (corner & 2) ? box.max().y() : box.min().y(),
                             (corner & 4) ? box.max().z() : box.min().z());
      ASSERT_LE(grid.transform().indexToWorld(c).length(), r + h) << c;
    }
    ASSERT_LE(distance, 0.0f);
    ASSERT_GE(distance, -float(interior.depth));
  });
}

TEST(Voxelize, WindingNumberInsideTestAgreesWithFloodFillOnAClosedMesh) {
  const double h = 1.0 / 12;
  const Interior flood = voxelizeSphere(1.0, h, false, 0, 3);
  const Interior winding = voxelizeSphere(1.0, h, true, 0, 3);
  const double a = double(flood.distance->activeVoxelCount());
  const double b = double(winding.distance->activeVoxelCount());
  EXPECT_NEAR(b, a, 0.005 * a);
  EXPECT_LT(double(winding.ambiguousVoxels), 0.001 * a);
}

TEST(Voxelize, WindingNumberIsOneInsideAndZeroOutside) {
  const TriangleMesh sphere = test::makeSphere(1.0, 3);
  EXPECT_NEAR(windingNumber(sphere, {0.1, 0.2, -0.3}), 1.0, 1e-9);
  EXPECT_NEAR(windingNumber(sphere, {2.0, 0.0, 0.0}), 0.0, 1e-9);
}

TEST(Voxelize, FastWindingNumberAgreesWithTheExactSum) {
  // An open mesh (a sphere with a cap removed), where the winding number takes every value.
  TriangleMesh open = test::makeSphere(1.0, 4);
  std::erase_if(open.triangles, [&](const auto& t) { return open.points[t[0]].y > 0.7f; });
  const auto worstError = [&](double accuracy) {
    const FastWindingNumber fast(open, accuracy);
    double worst = 0;
    for (int i = 0; i < 400; ++i) {
      // A fixed scatter of points in and around the sphere.
      const Vec3d p(-1.3 + 2.6 * ((i * 37) % 400) / 400.0, -1.3 + 2.6 * ((i * 91) % 400) / 400.0,
                    -1.3 + 2.6 * i / 400.0);
      worst = std::max(worst, std::abs(fast(p) - windingNumber(open, p)));
    }
    return worst;
  };
  // Far below the 1/4 margin the inside test keeps around 1/2, and shrinking with the accuracy.
  const double coarse = worstError(3.0), fine = worstError(6.0);
  EXPECT_LT(coarse, 0.02);
  EXPECT_LT(fine, 0.5 * coarse);
}

TEST(Voxelize, ExactDistanceReachesTheRequestedDepth) {
  const double h = 1.0 / 16, depth = 0.25;
  const Interior interior = voxelizeSphere(1.0, h, false, depth);
  EXPECT_GE(interior.depth, depth);
  // A voxel 0.15 below the surface of the (inscribed) sphere holds about -0.15.
  const openvdb::Vec3d p(0.0, 0.0, 1.0 - 0.15 - std::fmod(1.0 - 0.15, h));
  const float d = asFloat(interior.distance).tree().getValue(
      asFloat(interior.distance).transform().worldToIndexCellCentered(p));
  EXPECT_NEAR(-d, 1.0 - p.z(), 0.2 * h);
}

TEST(Voxelize, OpenCubeWithWindingNumberVoxelizesAndCountsAmbiguity) {
  const std::filesystem::path file =
      std::filesystem::path(MOLTEN_SHARED_DATA_DIR) / "meshes/defective/odedstein_cube_no_bottom.obj";
  if (!std::filesystem::exists(file)) GTEST_SKIP() << file << " is absent";
  const TriangleMesh cube = readMesh(file);
  VoxelizeOptions options;
  options.voxelSize = 0.1;
  options.windingNumber = true;
  options.quiet = true;
  const Interior interior = voxelizeInterior(cube, options);
  // The open face's plane is where the winding number falls to 1/2: about half a layer is lost.
  const double full = 20.0 * 20 * 20;
  EXPECT_NEAR(double(interior.distance->activeVoxelCount()), full, 0.06 * full);
  EXPECT_GT(interior.ambiguousVoxels, 0u);
}

TEST(Voxelize, SharedClosedMeshesVoxelizeWithoutError) {
  const std::filesystem::path dir = std::filesystem::path(MOLTEN_SHARED_DATA_DIR) / "meshes/closed";
  if (!std::filesystem::exists(dir)) GTEST_SKIP() << dir << " is absent";
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    SCOPED_TRACE(entry.path().string());
    const TriangleMesh mesh = readMesh(entry.path());
    const MeshReport report = checkMesh(mesh);
    ASSERT_NO_THROW(requireVoxelizable(report, mesh, entry.path().string(), false));
    VoxelizeOptions options;
    options.voxelSize = voxelSizeForResolution(mesh, 32);
    options.quiet = true;
    const Interior interior = voxelizeInterior(mesh, options);
    const double voxelVolume = std::pow(options.voxelSize, 3);
    // Voxel count times voxel volume approximates the mesh volume.
    EXPECT_NEAR(double(interior.distance->activeVoxelCount()) * voxelVolume, report.volume,
                0.15 * report.volume);
  }
}

TEST(Voxelize, TooCoarseVoxelsAreAClearError) {
  VoxelizeOptions options;
  options.voxelSize = 10.0;
  options.quiet = true;
  TriangleMesh sphere = test::makeSphere(1.0, 2);
  for (Vec3f& p : sphere.points) p += Vec3f(5, 5, 5);  // between the voxel centres 0 and 10
  try {
    voxelizeInterior(sphere, options);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no voxel centre lies inside"), std::string::npos);
  }
}

// The up-front estimate bounds what the interior and the emission grid made from it hold, without
// overstating it by more than a small factor (it also counts meshToVolume's transient grids).
TEST(Voxelize, MemoryEstimateBoundsTheGridsAndRefusesUpFront) {
  const TriangleMesh sphere = test::makeSphere(1.0, 5);
  for (double h : {1.0 / 16, 1.0 / 32}) {
    VoxelizeOptions options;
    options.voxelSize = h;
    options.quiet = true;
    const double estimate = voxelizeMemoryEstimate(sphere, options);
    const Interior interior = voxelizeInterior(sphere, options);
    HeightRule rule;
    rule.height = {1, -1, 1, Ramp::Linear};
    const double held = double(summarizeGrid(*interior.distance).memoryBytes) +
                        double(summarizeGrid(*applyHeightRule(*interior.distance, rule)).memoryBytes);
    EXPECT_GT(estimate, held) << "h = " << h;
    EXPECT_LT(estimate, 4 * held) << "h = " << h;
    options.maxMemoryBytes = std::uint64_t(estimate / 2);
    try {
      voxelizeInterior(sphere, options);
      ADD_FAILURE() << "not refused";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("would need about"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("choose a coarser voxel"), std::string::npos);
    }
  }
}

TEST(HeightRule, MonotoneAlongItsAxisWithTheRequestedEndValues) {
  const double h = 1.0 / 16;
  const Interior interior = voxelizeSphere(1.0, h, false);
  for (Ramp ramp : {Ramp::Linear, Ramp::Smoothstep}) {
    HeightRule rule;
    rule.height = {1, -0.5, 0.5, ramp};
    rule.startValue = 3.0;
    rule.endValue = 0.5;
    const GridPtr out = applyHeightRule(*interior.distance, rule);
    const FloatGrid& grid = asFloat(out);
    EXPECT_EQ(grid.getName(), "emission");
    EXPECT_EQ(grid.activeVoxelCount(), interior.distance->activeVoxelCount());
    EXPECT_EQ(grid.tree().activeTileCount(), 0u);
    EXPECT_EQ(grid.metaValue<std::string>("molten_rule"), "height");
    EXPECT_EQ(grid.metaValue<std::string>("molten_ramp"), rampName(ramp));
    EXPECT_EQ(grid.metaValue<double>("molten_start_value"), 3.0);
    // Down the central column: the requested values beyond the range, monotone within it.
    const openvdb::FloatGrid::ConstAccessor acc = grid.getConstAccessor();
    float previous = 0;
    int count = 0;
    for (int j = -15; j <= 15; ++j) {
      const openvdb::Coord ijk(0, j, 0);
      ASSERT_TRUE(acc.isValueOn(ijk)) << j;
      const float v = acc.getValue(ijk);
      const double y = j * h;
      if (y <= -0.5) {
        EXPECT_FLOAT_EQ(v, 3.0f);
      } else if (y >= 0.5) {
        EXPECT_FLOAT_EQ(v, 0.5f);
      } else {
        EXPECT_LT(v, previous) << j;
      }
      if (count++ > 0) {
        EXPECT_LE(v, previous) << j;
      }
      previous = v;
    }
    if (ramp == Ramp::Linear) {
      EXPECT_NEAR(acc.getValue(openvdb::Coord(3, 0, 2)), 1.75f, 1e-5f);
    }
  }
}

TEST(HeightRule, ColourMakesAnRgbLeGrid) {
  const Interior interior = voxelizeSphere(1.0, 1.0 / 8, false);
  HeightRule rule;
  rule.height = {2, -1, 1, Ramp::Linear};
  rule.startValue = 2.0;
  rule.endValue = 0.0;
  rule.colour = Rgb(1.0f, 0.5f, 0.25f);
  const GridPtr out = applyHeightRule(*interior.distance, rule);
  const auto& grid = dynamic_cast<const openvdb::Vec3SGrid&>(*out);
  EXPECT_EQ(grid.getName(), "Le");
  const openvdb::Vec3s v = grid.tree().getValue(openvdb::Coord(0, 0, 4));  // z = 0.5: emission 0.5
  EXPECT_NEAR(v.x(), 0.5f, 1e-6f);
  EXPECT_NEAR(v.y(), 0.25f, 1e-6f);
  EXPECT_NEAR(v.z(), 0.125f, 1e-6f);
}

TEST(TemperatureRule, SkinIsCoolerThanTheSameHeightDeeperIn) {
  const double h = 1.0 / 16;
  TemperatureRule rule;
  rule.height = {1, -1, 1, Ramp::Linear};
  rule.startKelvin = 1500;
  rule.endKelvin = 900;
  rule.skinDepth = 0.25;
  rule.skinDrop = 300;
  const Interior interior = voxelizeSphere(1.0, h, false, rule.skinDepth);
  const GridPtr out = applyTemperatureRule(*interior.distance, rule);
  const FloatGrid& grid = asFloat(out);
  EXPECT_EQ(grid.getName(), "temperature");
  EXPECT_EQ(grid.metaValue<double>("molten_skin_drop"), 300.0);
  const openvdb::FloatGrid::ConstAccessor acc = grid.getConstAccessor();
  // Along x at height y = 0 (core 1200 K): constant deep inside, falling towards the surface.
  EXPECT_NEAR(acc.getValue(openvdb::Coord(0, 0, 0)), 1200.0f, 1e-3f);
  EXPECT_NEAR(acc.getValue(openvdb::Coord(8, 0, 0)), 1200.0f, 1e-3f);  // 0.5 deep
  float previous = acc.getValue(openvdb::Coord(12, 0, 0));  // 0.25 deep: the skin's inner edge
  for (int i = 13; i <= 15; ++i) {
    const float t = acc.getValue(openvdb::Coord(i, 0, 0));
    EXPECT_LT(t, previous) << i;
    previous = t;
  }
  // The outermost voxel (centre 0.9375, about 0.06 deep) matches the rule at its depth.
  const double depth = 1.0 - 15 * h;
  EXPECT_NEAR(previous, rule.kelvinAt({15 * h, 0, 0}, depth), 300.0 * (h / rule.skinDepth) * 0.3);
  EXPECT_LT(previous, 1200.0f - 150.0f);
}

}  // namespace
}  // namespace molten

namespace molten {
namespace {

TEST(TemperatureRule, BakedRgbIsTheBlackbodyColourOfEachVoxel) {
  TemperatureRule rule;
  rule.height = {1, -1, 1, Ramp::Linear};
  rule.startKelvin = 3000;
  rule.endKelvin = 1500;
  const Interior interior = voxelizeSphere(1.0, 1.0 / 8, false);
  const GridPtr kelvin = applyTemperatureRule(*interior.distance, rule);
  const GridPtr baked = bakeBlackbody(*kelvin, BlackbodyMode::Normalized, 2.0);
  const auto& le = dynamic_cast<const openvdb::Vec3SGrid&>(*baked);
  EXPECT_EQ(le.getName(), "Le");
  EXPECT_EQ(le.activeVoxelCount(), kelvin->activeVoxelCount());
  EXPECT_EQ(le.metaValue<std::string>("molten_rule"), "temperature");
  EXPECT_EQ(le.metaValue<std::string>("molten_baked"), "blackbody normalized");
  const FloatGrid& t = asFloat(kelvin);
  for (const int j : {-7, 0, 7}) {
    const openvdb::Coord ijk(0, j, 0);
    const Rgb expected = blackbodyRgb(double(t.tree().getValue(ijk)), BlackbodyMode::Normalized) * 2.0f;
    const openvdb::Vec3s v = le.tree().getValue(ijk);
    EXPECT_FLOAT_EQ(v.x(), expected.r);
    EXPECT_FLOAT_EQ(v.z(), expected.b);
    EXPECT_NEAR(0.2126 * v.x() + 0.7152 * v.y() + 0.0722 * v.z(), 2.0, 1e-3);  // luminance 1, x2
  }
  // Hotter (bottom) is bluer relative to red than cooler (top).
  const openvdb::Vec3s hot = le.tree().getValue(openvdb::Coord(0, -7, 0));
  const openvdb::Vec3s cool = le.tree().getValue(openvdb::Coord(0, 7, 0));
  EXPECT_GT(hot.z() / hot.x(), cool.z() / cool.x());
}

}  // namespace
}  // namespace molten
