#include <gtest/gtest.h>
#include <openvdb/openvdb.h>

#include <filesystem>
#include <fstream>

#include "molten/core/error.h"
#include "molten/grid/grid_summary.h"
#include "molten/grid/vdb_io.h"

namespace fs = std::filesystem;

namespace {
fs::path tempFile(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / "molten-test-vdbio";
  fs::create_directories(dir);
  return dir / name;
}

openvdb::FloatGrid::Ptr smallGrid(const std::string& name) {
  molten::initializeVdb();
  auto grid = openvdb::FloatGrid::create(0.0f);
  grid->setName(name);
  grid->tree().setValue(openvdb::Coord(1, 2, 3), 4.5f);
  grid->tree().setValue(openvdb::Coord(-8, 0, 9), 0.25f);
  grid->setTransform(openvdb::math::Transform::createLinearTransform(0.5));
  return grid;
}
}  // namespace

TEST(VdbIo, RoundTripKeepsValuesTransformAndMetadata) {
  const fs::path file = tempFile("roundtrip.vdb");
  auto grid = smallGrid("emission");
  molten::setMetadataPairs(*grid, {"artist=ada", "take=3"});
  molten::writeGrids(file, {grid}, {molten::Compression::Zip, false});
  auto back = openvdb::gridPtrCast<openvdb::FloatGrid>(molten::readGrid(file, "emission"));
  ASSERT_TRUE(back);
  EXPECT_FLOAT_EQ(back->tree().getValue(openvdb::Coord(1, 2, 3)), 4.5f);
  EXPECT_FLOAT_EQ(back->tree().getValue(openvdb::Coord(-8, 0, 9)), 0.25f);
  EXPECT_EQ(back->activeVoxelCount(), 2u);
  EXPECT_DOUBLE_EQ(back->voxelSize()[0], 0.5);
  EXPECT_EQ(back->metaValue<std::string>("artist"), "ada");
}

TEST(VdbIo, HalfStorageRoundsToHalfPrecision) {
  const fs::path file = tempFile("half.vdb");
  auto grid = smallGrid("emission");
  grid->tree().setValue(openvdb::Coord(0, 0, 0), 1.0f / 3.0f);
  molten::writeGrids(file, {grid}, {molten::Compression::Blosc, true});
  auto back = openvdb::gridPtrCast<openvdb::FloatGrid>(molten::readGrid(file, "emission"));
  const float v = back->tree().getValue(openvdb::Coord(0, 0, 0));
  EXPECT_NE(v, 1.0f / 3.0f);               // really stored as 16 bits
  EXPECT_NEAR(v, 1.0f / 3.0f, 1.0 / 2048);  // half has an 11-bit significand
}

TEST(VdbIo, MissingGridNameListsTheGridsPresent) {
  const fs::path file = tempFile("names.vdb");
  molten::writeGrids(file, {smallGrid("density"), smallGrid("heat")});
  try {
    molten::readGrid(file, "emission");
    FAIL() << "expected an InputError";
  } catch (const molten::InputError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("no grid named 'emission'"), std::string::npos) << msg;
    EXPECT_NE(msg.find("'density' (float)"), std::string::npos) << msg;
    EXPECT_NE(msg.find("'heat' (float)"), std::string::npos) << msg;
  }
}

TEST(VdbIo, DuplicateNamesAreAmbiguous) {
  const fs::path file = tempFile("dupes.vdb");
  molten::writeGrids(file, {smallGrid("density"), smallGrid("density")});
  EXPECT_THROW(molten::readGrid(file, "density"), molten::InputError);
}

TEST(VdbIo, MissingAndCorruptFilesNameTheFile) {
  const fs::path missing = tempFile("missing.vdb");
  fs::remove(missing);
  try {
    molten::readGrid(missing, "x");
    FAIL();
  } catch (const molten::InputError& e) {
    EXPECT_NE(std::string(e.what()).find(missing.string()), std::string::npos);
  }
  const fs::path corrupt = tempFile("corrupt.vdb");
  std::ofstream(corrupt) << "this is not a vdb file";
  EXPECT_THROW(molten::listGrids(corrupt), molten::InputError);
}

TEST(VdbIo, BadMetadataPairIsAUsageError) {
  auto grid = smallGrid("g");
  EXPECT_THROW(molten::setMetadataPairs(*grid, {"novalue"}), molten::UsageError);
  EXPECT_THROW(molten::setMetadataPairs(*grid, {"=x"}), molten::UsageError);
}

TEST(GridSummary, CountsBoundsAndRange) {
  const molten::GridSummary s = molten::summarizeGrid(*smallGrid("emission"));
  EXPECT_EQ(s.activeVoxels, 2u);
  EXPECT_EQ(s.indexBounds[0], -8);
  EXPECT_EQ(s.indexBounds[5], 9);
  EXPECT_DOUBLE_EQ(s.minValue, 0.25);
  EXPECT_DOUBLE_EQ(s.maxValue, 4.5);
  EXPECT_DOUBLE_EQ(s.worldBounds[0], (-8 - 0.5) * 0.5);  // voxel corner, not centre
  EXPECT_NE(molten::formatSummary(s).find("active voxels  2"), std::string::npos);
}
