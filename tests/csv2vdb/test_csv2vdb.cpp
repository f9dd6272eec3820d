// molten-csv2vdb end to end: the binary is run on CSV files written here, its VDB output read
// back with OpenVDB, and its exit codes, messages and (absent) outputs checked for bad input.

#include <gtest/gtest.h>
#include <openvdb/openvdb.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <map>
#include <random>
#include <sstream>

#include "molten/grid/vdb_io.h"
#include "../tool_test.h"

namespace fs = std::filesystem;

namespace {

using molten::test::ToolRun;

class Csv2Vdb : public molten::test::ToolTest {
 protected:
  void SetUp() override {
    molten::initializeVdb();
    ToolTest::SetUp();
  }

  ToolRun run(const std::string& args) {
    return runCommand(std::string(MOLTEN_CSV2VDB) + " --quiet " + args);
  }

  // Converts in.csv to out.vdb and returns what the tool printed (its warnings); fails the test
  // when the tool fails.
  ToolRun convertPrinting(const std::string& csvText, const std::string& options) {
    const fs::path csv = write("in.csv", csvText);
    const ToolRun r = run(csv.string() + " " + (dir_ / "out.vdb").string() + " " + options);
    EXPECT_EQ(r.exitCode, 0) << r.output;
    return r;
  }

  // Converts and reads the grid back; fails the test when the tool fails.
  openvdb::GridBase::Ptr convert(const std::string& csvText, const std::string& options,
                                 const std::string& gridName = "emission") {
    if (convertPrinting(csvText, options).exitCode != 0) return nullptr;
    return molten::readGrid(dir_ / "out.vdb", gridName);
  }

  std::string warning(const std::string& what) const {
    return (dir_ / "in.csv").string() + ": warning: " + what + "\n";
  }

  // Runs on bad input: exit code 2, the one-line message, and no output file left behind.
  void expectRejected(const std::string& csvText, const std::string& options,
                      const std::string& where, const std::string& what) {
    const fs::path csv = write("bad.csv", csvText);
    const fs::path vdb = dir_ / "bad.vdb";
    const ToolRun r = run(csv.string() + " " + vdb.string() + " " + options);
    EXPECT_EQ(r.exitCode, 2) << r.output;
    EXPECT_EQ(r.output.rfind(csv.string() + where, 0), 0u) << r.output;
    EXPECT_NE(r.output.find(what), std::string::npos) << r.output;
    EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << r.output;
    EXPECT_FALSE(fs::exists(vdb));
    for (const auto& entry : fs::directory_iterator(dir_)) {  // no temporary left either
      EXPECT_EQ(entry.path().filename().string().find(".bad.tmp"), std::string::npos);
    }
  }
};

float valueAt(const openvdb::GridBase::Ptr& g, int i, int j, int k) {
  return openvdb::gridPtrCast<openvdb::FloatGrid>(g)->tree().getValue(openvdb::Coord(i, j, k));
}

// A 2x3x4 box (asymmetric, so a swapped axis cannot pass) with value 100x + 10y + z + 1.
float boxValue(int x, int y, int z) { return float(100 * x + 10 * y + z + 1); }

std::string denseBox(const std::string& order, bool withCoords) {
  const int n[3] = {2, 3, 4};
  const int fast = order[0] - 'x', mid = order[1] - 'x', slow = order[2] - 'x';
  std::string s = withCoords ? "i,j,k,value\n" : "value\n";
  for (int c = 0; c < n[slow]; ++c) {
    for (int b = 0; b < n[mid]; ++b) {
      for (int a = 0; a < n[fast]; ++a) {
        int xyz[3];
        xyz[fast] = a, xyz[mid] = b, xyz[slow] = c;
        if (withCoords) s += std::to_string(xyz[0]) + "," + std::to_string(xyz[1]) + "," + std::to_string(xyz[2]) + ",";
        s += std::to_string(boxValue(xyz[0], xyz[1], xyz[2])) + "\n";
      }
    }
  }
  return s;
}

void expectBox(const openvdb::GridBase::Ptr& g) {
  ASSERT_TRUE(g);
  EXPECT_EQ(g->activeVoxelCount(), 24u);
  for (int x = 0; x < 2; ++x)
    for (int y = 0; y < 3; ++y)
      for (int z = 0; z < 4; ++z) EXPECT_EQ(valueAt(g, x, y, z), boxValue(x, y, z)) << x << y << z;
}

}  // namespace

// ---- round trips -------------------------------------------------------------------------------

TEST_F(Csv2Vdb, SparseIndexRowsRoundTrip) {
  auto g = convert("i,j,k,value\n3,-2,7,1.5\n-100,0,5,0.25\n0,0,0,0\n", "--voxel-size 0.5");
  ASSERT_TRUE(g);
  EXPECT_EQ(g->activeVoxelCount(), 2u);  // the zero stays inactive background
  EXPECT_FLOAT_EQ(valueAt(g, 3, -2, 7), 1.5f);
  EXPECT_FLOAT_EQ(valueAt(g, -100, 0, 5), 0.25f);
  const openvdb::Vec3d world = g->transform().indexToWorld(openvdb::Coord(3, -2, 7));
  EXPECT_DOUBLE_EQ(world.x(), 1.5);
  EXPECT_DOUBLE_EQ(world.y(), -1.0);
  EXPECT_EQ(g->metaValue<std::string>("source_layout"), "sparse");
  EXPECT_EQ(g->metaValue<std::string>("source_rows"), "3");
  EXPECT_EQ(g->metaValue<std::string>("source_columns"), "i=i j=j k=k value=value");
}

TEST_F(Csv2Vdb, DenseWithoutCoordinatesInXyzAndZyxOrder) {
  expectBox(convert(denseBox("xyz", false), "--dims 2 3 4 --order xyz"));
  expectBox(convert(denseBox("zyx", false), "--dims 2 3 4 --order zyx"));
}

TEST_F(Csv2Vdb, DenseWithCoordinatesInfersOrderAndDims) {
  for (const std::string order : {"xyz", "zyx", "yzx"}) {
    const fs::path csv = write("in.csv", denseBox(order, true));
    const ToolRun r = run(csv.string() + " " + (dir_ / "o.vdb").string() + " --layout dense --summary");
    ASSERT_EQ(r.exitCode, 0) << r.output;
    EXPECT_NE(r.output.find("dense " + order + " 2x3x4"), std::string::npos) << r.output;
    expectBox(molten::readGrid(dir_ / "o.vdb", "emission"));
  }
}

TEST_F(Csv2Vdb, SwappedAxesAreCaught) {
  // zyx rows declared as xyz: the values land elsewhere, or the box does not fit the dims.
  const fs::path csv = write("in.csv", denseBox("zyx", false));
  const ToolRun r = run(csv.string() + " " + (dir_ / "o.vdb").string() + " --dims 2 3 4 --order xyz");
  ASSERT_EQ(r.exitCode, 0);
  auto g = molten::readGrid(dir_ / "o.vdb", "emission");
  EXPECT_NE(valueAt(g, 1, 0, 0), boxValue(1, 0, 0));
}

TEST_F(Csv2Vdb, WorldCoordinatesInferSpacingAndOrigin) {
  // A 3x2x2 lattice at spacing 0.25 starting at (-1, 2, 0.5), rows in scrambled order.
  std::string csv = "x,y,z,value\n";
  std::vector<std::string> rows;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 2; ++j)
      for (int k = 0; k < 2; ++k) {
        char line[128];
        std::snprintf(line, sizeof line, "%.7g,%.7g,%.7g,%d\n", -1 + 0.25 * i, 2 + 0.25 * j,
                      0.5 + 0.25 * k, 1 + i + 3 * j + 6 * k);
        rows.push_back(line);
      }
  std::shuffle(rows.begin(), rows.end(), std::mt19937(7));
  for (const auto& row : rows) csv += row;
  auto g = convert(csv, "");
  ASSERT_TRUE(g);
  EXPECT_DOUBLE_EQ(g->voxelSize()[0], 0.25);
  EXPECT_EQ(g->activeVoxelCount(), 12u);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 2; ++j)
      for (int k = 0; k < 2; ++k) {
        const openvdb::Vec3d w(-1 + 0.25 * i, 2 + 0.25 * j, 0.5 + 0.25 * k);
        const openvdb::Coord ijk = g->transform().worldToIndexCellCentered(w);
        EXPECT_EQ(valueAt(g, ijk.x(), ijk.y(), ijk.z()), float(1 + i + 3 * j + 6 * k));
      }
}

TEST_F(Csv2Vdb, GridIsNamedAfterAKnownValueColumn) {
  // A temperature CSV (800-1600 K) must become a temperature grid, not an emission grid.
  const fs::path csv = write("t.csv", "x,y,z,temperature\n0,0,0,800\n1,0,0,1600\n");
  const ToolRun r = run(csv.string() + " " + (dir_ / "t.vdb").string() + " --summary");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NE(r.output.find("grid name 'temperature', named after the value column 'temperature'"),
            std::string::npos) << r.output;
  auto t = molten::readGrid(dir_ / "t.vdb", "temperature");
  ASSERT_TRUE(t);
  EXPECT_FLOAT_EQ(valueAt(t, 1, 0, 0), 1600.0f);

  // Case and a unit do not hide the name; the renderer's spelling is used.
  EXPECT_TRUE(convert("i,j,k,Density [kg/m3]\n0,0,0,2\n", "", "density"));
  EXPECT_TRUE(convert("i,j,k,le\n0,0,0,2\n", "", "Le"));

  // Other names give the default, and --summary says why; --grid-name still wins.
  const fs::path other = write("o.csv", "i,j,k,T [K]\n0,0,0,900\n");
  const ToolRun d = run(other.string() + " --summary");
  ASSERT_EQ(d.exitCode, 0) << d.output;
  EXPECT_NE(d.output.find("grid name 'emission', the default: the value column 'T [K]' is not a "
                          "known grid name"),
            std::string::npos) << d.output;
  EXPECT_TRUE(convert("x,y,z,temperature\n0,0,0,800\n", "--grid-name emission", "emission"));
  const ToolRun e = run(other.string() + " --summary --grid-name temperature");
  EXPECT_NE(e.output.find("grid name 'temperature', set by --grid-name"), std::string::npos) << e.output;
}

// A 10x10x10 world-coordinate lattice of spacing `h` from (0.5, -1, 2), value 1 + cell index;
// `edit` may change a row's text (row r is on line r + 2).
std::string worldCube(double h, const std::function<void(int, std::string&)>& edit = {}) {
  std::string s = "x,y,z,value\n";
  int r = 0;
  for (int k = 0; k < 10; ++k)
    for (int j = 0; j < 10; ++j)
      for (int i = 0; i < 10; ++i, ++r) {
        char line[128];
        std::snprintf(line, sizeof line, "%.7g,%.7g,%.7g,%d\n", 0.5 + h * i, -1 + h * j, 2 + h * k, 1 + r);
        std::string row = line;
        if (edit) edit(r, row);
        s += row;
      }
  return s;
}

TEST_F(Csv2Vdb, LatticeSpacingIsTheMostCommonGap) {
  auto g = convert(worldCube(0.2), "");
  ASSERT_TRUE(g);
  EXPECT_NEAR(g->voxelSize()[1], 0.2, 1e-12);
  EXPECT_EQ(g->activeVoxelCount(), 1000u);
  EXPECT_EQ(convertPrinting(worldCube(0.2), "").output, "");  // a complete box: no warning
}

TEST_F(Csv2Vdb, CellCenteredOriginIsTheLowerCorner) {
  auto g = convert("i,j,k,value\n0,0,0,1\n", "--voxel-size 2 --origin 10 0 0 --cell-centered");
  ASSERT_TRUE(g);
  EXPECT_DOUBLE_EQ(g->transform().indexToWorld(openvdb::Coord(0, 0, 0)).x(), 11.0);
  auto h = convert("i,j,k,value\n0,0,0,1\n", "--voxel-size 2 --origin 10 0 0");
  EXPECT_DOUBLE_EQ(h->transform().indexToWorld(openvdb::Coord(0, 0, 0)).x(), 10.0);
}

TEST_F(Csv2Vdb, RgbColumnsMakeAVectorGrid) {
  auto g = convert("x,y,z,b,g,r\n0,0,0,0.1,0.2,0.3\n1,0,0,1,2,3\n", "--grid-name Le", "Le");
  ASSERT_TRUE(g);
  auto v = openvdb::gridPtrCast<openvdb::Vec3SGrid>(g);
  ASSERT_TRUE(v);
  const openvdb::Vec3s c = v->tree().getValue(openvdb::Coord(0, 0, 0));
  EXPECT_FLOAT_EQ(c[0], 0.3f);  // r, g, b in that order, whatever the column order
  EXPECT_FLOAT_EQ(c[2], 0.1f);
}

TEST_F(Csv2Vdb, DelimitersCommentsCrlfBomQuotesAndPandasIndex) {
  const std::string expected = "3 rows";
  for (const std::string& text :
       {std::string("\xEF\xBB\xBF# exported\n\"i\";\"j\";\"k\";\"value\"\r\n0;0;0;1\r\n1;0;0;2\r\n# mid\r\n2;0;0;3\r\n"),
        std::string("i\tj\tk\tvalue\n0\t0\t0\t1\n1\t0\t0\t2\n2\t0\t0\t3   # trailing comment\n"),
        std::string("  i   j k value\n 0 0  0 1\n1 0 0 2\n\n2 0 0 3\n"),
        std::string(",i,j,k,value\n0,0,0,0,1\n1,1,0,0,2\n2,2,0,0,3\n")}) {
    const fs::path csv = write("in.csv", text);
    const ToolRun r = run(csv.string() + " " + (dir_ / "o.vdb").string() + " --summary");
    ASSERT_EQ(r.exitCode, 0) << text << "\n" << r.output;
    EXPECT_NE(r.output.find(expected), std::string::npos) << r.output;
    auto g = molten::readGrid(dir_ / "o.vdb", "emission");
    EXPECT_FLOAT_EQ(valueAt(g, 2, 0, 0), 3.0f) << text;
  }
}

TEST_F(Csv2Vdb, HeadersWithUnitsWorkWithColumns) {
  const std::string text = "x [m],y [m],z [m],T [K],sensor id\n0,0,0,1.5,7\n0.5,0,0,2.5,8\n";
  auto g = convert(text, "--columns 'x [m],y [m],z [m],T [K]'");
  ASSERT_TRUE(g);
  EXPECT_FLOAT_EQ(valueAt(g, 1, 0, 0), 2.5f);
  EXPECT_DOUBLE_EQ(g->voxelSize()[0], 0.5);
  EXPECT_EQ(g->metaValue<std::string>("source_columns"), "x=x [m] y=y [m] z=z [m] value=T [K]");
  // The names without their units name the same columns; a whole name that is not there is refused.
  EXPECT_FLOAT_EQ(valueAt(convert(text, "--columns x,y,z,T"), 1, 0, 0), 2.5f);
  EXPECT_FLOAT_EQ(valueAt(convert(text, "--value-columns 'sensor id'"), 1, 0, 0), 8.0f);
  const ToolRun r = run(write("u.csv", text).string() + " o.vdb --columns 'x [m],y [m],z [m],T [C]'");
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.output.find("no column named 'T [C]'"), std::string::npos) << r.output;
}

TEST_F(Csv2Vdb, QuotedFieldsHoldDelimitersAndDoubledQuotes) {
  // RFC 4180: a quoted field may hold the delimiter, and "" is one quote.
  auto g = convert("\"i\",\"j\",\"k\",\"T \"\"hot\"\" [K]\",\"note, remark\"\n"
                   "0,0,0,\"1.5\",\"first, with a comma\"\n"
                   "1,0,0,2.5,\"say \"\"hi\"\", # not a comment\"  # a comment\n",
                   "--columns 'i,j,k,T \"hot\" [K]'");
  ASSERT_TRUE(g);
  EXPECT_FLOAT_EQ(valueAt(g, 0, 0, 0), 1.5f);
  EXPECT_FLOAT_EQ(valueAt(g, 1, 0, 0), 2.5f);
  EXPECT_EQ(g->metaValue<std::string>("source_columns"), "i=i j=j k=k value=T \"hot\" [K]");
  auto w = convert("i j k \"T [K]\"\n0 0 0 \"3\"\n", "");  // whitespace-separated
  EXPECT_FLOAT_EQ(valueAt(w, 0, 0, 0), 3.0f);
}

TEST_F(Csv2Vdb, DecimalCommaWithSemicolons) {
  auto g = convert("x;y;z;T [K]\n0;0;0;1,5\n0,5;0;0;2,25\n1;0;0;1e3\n", "--decimal-comma");
  ASSERT_TRUE(g);
  EXPECT_DOUBLE_EQ(g->voxelSize()[0], 0.5);
  EXPECT_FLOAT_EQ(valueAt(g, 0, 0, 0), 1.5f);
  EXPECT_FLOAT_EQ(valueAt(g, 1, 0, 0), 2.25f);
  EXPECT_FLOAT_EQ(valueAt(g, 2, 0, 0), 1000.0f);
  // Without the flag a decimal comma is no number: nothing is silently misread.
  expectRejected("x;y;z;T\n0;0;0;1,5\n", "", ":2:7:", "not a number in column 'T' (got '1,5')");
}

TEST_F(Csv2Vdb, ExtraColumnsAreRefusedUntilChosen) {
  const std::string text = "x,y,z,density,heat\n0,0,0,1,5\n";
  const fs::path csv = write("in.csv", text);
  const ToolRun refused = run(csv.string() + " " + (dir_ / "o.vdb").string());
  EXPECT_EQ(refused.exitCode, 1);
  EXPECT_NE(refused.output.find("'density', 'heat'"), std::string::npos) << refused.output;
  EXPECT_NE(refused.output.find("--help"), std::string::npos) << refused.output;
  EXPECT_FALSE(fs::exists(dir_ / "o.vdb"));
  auto g = convert(text, "--columns x,y,z,heat", "heat");
  EXPECT_FLOAT_EQ(valueAt(g, 0, 0, 0), 5.0f);
  auto h = convert(text, "--value-columns density", "density");
  EXPECT_FLOAT_EQ(valueAt(h, 0, 0, 0), 1.0f);
}

TEST_F(Csv2Vdb, DuplicatePoliciesCombineInFileOrder) {
  const std::string text = "i,j,k,value\n0,0,0,2\n0,0,0,5\n0,0,0,1\n";
  EXPECT_FLOAT_EQ(valueAt(convert(text, "--duplicates last"), 0, 0, 0), 1.0f);
  EXPECT_FLOAT_EQ(valueAt(convert(text, "--duplicates sum"), 0, 0, 0), 8.0f);
  EXPECT_FLOAT_EQ(valueAt(convert(text, "--duplicates max"), 0, 0, 0), 5.0f);
}

TEST_F(Csv2Vdb, ToleranceLeavesSmallValuesInactive) {
  auto g = convert("i,j,k,value\n0,0,0,0.001\n1,0,0,0.5\n2,0,0,0\n", "--tolerance 0.01");
  EXPECT_EQ(g->activeVoxelCount(), 1u);
  EXPECT_EQ(valueAt(g, 0, 0, 0), 0.0f);
}

TEST_F(Csv2Vdb, NegativeValuesNeedPermission) {
  auto g = convert("i,j,k,value\n0,0,0,-2\n", "--allow-negative");
  EXPECT_FLOAT_EQ(valueAt(g, 0, 0, 0), -2.0f);
}

TEST_F(Csv2Vdb, MetadataAndHalfStorage) {
  auto g = convert("i,j,k,value\n0,0,0,0.1\n", "--metadata artist=ada --metadata shot=7 --half");
  EXPECT_EQ(g->metaValue<std::string>("artist"), "ada");
  EXPECT_EQ(g->metaValue<std::string>("shot"), "7");
  EXPECT_NE(valueAt(g, 0, 0, 0), 0.1f);  // stored as a 16-bit half
  EXPECT_NEAR(valueAt(g, 0, 0, 0), 0.1f, 1e-4);
}

TEST_F(Csv2Vdb, LargeFileSpanningManyChunksKeepsEveryRowAndLineNumbers) {
  // > 2 MiB, so rows cross several parse chunks; the error line must still be exact.
  std::string text = "i,j,k,value\n";
  const int n = 150000;
  for (int r = 0; r < n; ++r) text += std::to_string(r % 97) + "," + std::to_string(r / 97) + ",3,1.25\n";
  auto g = convert(text, "");
  ASSERT_TRUE(g);
  EXPECT_EQ(g->activeVoxelCount(), std::uint64_t(n));
  text += "1,2,3,oops\n";
  expectRejected(text, "", ":" + std::to_string(n + 2) + ":7:", "not a number in column 'value'");
}

TEST_F(Csv2Vdb, ChunkBoundariesMayFallAnywhere) {
  // Rows of 16 bytes after a 12-byte header: the first 2 MiB chunk ends exactly after row
  // 131,071 (line 131,073), so the rows either side of that boundary are checked.
  auto rows = [](int bad) {
    std::string text = "i,j,k,value\n";
    for (int r = 0; r < 200000; ++r) {
      char line[32];
      std::snprintf(line, sizeof line, r == bad ? "%3d,%4d,0,1.0x\n" : "%3d,%4d,0,1.00\n", r % 512, r / 512);
      text += line;
    }
    return text;
  };
  auto g = convert(rows(-1), "");
  ASSERT_TRUE(g);
  EXPECT_EQ(g->activeVoxelCount(), 200000u);
  expectRejected(rows(131071), "", ":131073:12:", "not a number in column 'value' (got '1.0x')");
  expectRejected(rows(131072), "", ":131074:12:", "not a number in column 'value' (got '1.0x')");
  // A comment line longer than two chunks, and a last line without its newline.
  const std::string longLine = "0,0,0,1\n# " + std::string(5u << 20, 'x') + "\n1,0,0,2\n2,0,0,3";
  EXPECT_EQ(convert("i,j,k,value\n" + longLine, "")->activeVoxelCount(), 3u);
  expectRejected("i,j,k,value\n" + longLine + "x", "", ":5:7:", "(got '3x')");
}

// Rows of an 80x60x60 box in i-j-k order (~6 MB, so chunks share leaves), with every 97th
// cell named twice more after ~120,000 rows (another chunk), and every 7th value 0.
struct ManyChunks {
  std::string text = "i,j,k,value\n";
  std::vector<std::array<int, 3>> cells;  // row r's cell
  std::vector<float> values;

  ManyChunks() {
    std::mt19937 rng(18);
    std::uniform_real_distribution<float> exponent(-3, 3);
    for (int i = 0; i < 80; ++i)
      for (int j = 0; j < 60; ++j)
        for (int k = 0; k < 60; ++k) {
          const std::size_t r = cells.size();
          add({i, j, k}, r % 7 == 0 ? 0.0f : std::pow(10.0f, exponent(rng)));
          if (r % 97 == 0 && r >= 120000) {
            add(cells[r - 120000], std::pow(10.0f, exponent(rng)));
            add(cells[r - 120000], std::pow(10.0f, exponent(rng)));
          }
        }
  }
  void add(const std::array<int, 3>& cell, float value) {
    char line[96];
    std::snprintf(line, sizeof line, "%d,%d,%d,%.9g\n", cell[0], cell[1], cell[2], value);
    text += line;
    cells.push_back(cell);
    values.push_back(value);  // %.9g gives a float back exactly
  }
};

// Everything that is not the file's random UUID (36 bytes after the 21-byte header start).
std::string withoutUuid(const fs::path& vdb) {
  std::ifstream in(vdb, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return bytes.size() > 57 ? bytes.erase(21, 36) : bytes;
}

TEST_F(Csv2Vdb, ChunksBuiltInParallelGiveTheSerialSumsAndTheSameBytesForAnyThreadCount) {
  const ManyChunks file;
  ASSERT_GT(file.text.size(), 3u << 20);
  const fs::path csv = write("in.csv", file.text);
  for (const char* threads : {"1", "2"}) {
    const ToolRun r = run(csv.string() + " " + (dir_ / (std::string("t") + threads + ".vdb")).string() +
                          " --duplicates sum --threads " + threads);
    ASSERT_EQ(r.exitCode, 0) << r.output;
  }
  EXPECT_EQ(withoutUuid(dir_ / "t1.vdb"), withoutUuid(dir_ / "t2.vdb"));

  // The sums a serial pass makes, in float, in file order: cells named in two chunks combine
  // as (a + b) + c, not a + (b + c).
  std::map<std::array<int, 3>, float> sums;
  for (std::size_t r = 0; r < file.cells.size(); ++r) sums[file.cells[r]] += file.values[r];
  auto g = openvdb::gridPtrCast<openvdb::FloatGrid>(molten::readGrid(dir_ / "t2.vdb", "emission"));
  ASSERT_TRUE(g);
  std::uint64_t active = 0;
  for (const auto& [cell, sum] : sums) {
    const openvdb::Coord ijk(cell[0], cell[1], cell[2]);
    ASSERT_EQ(g->tree().getValue(ijk), sum) << ijk;
    ASSERT_EQ(g->tree().isValueOn(ijk), sum != 0) << ijk;
    active += sum != 0;
  }
  EXPECT_EQ(g->activeVoxelCount(), active);
}

TEST_F(Csv2Vdb, ADuplicateAcrossChunksIsTheFirstErrorInFileOrder) {
  // ~10 bytes a row, so chunks of 2 MiB hold ~200,000 rows. Line 230,003 repeats a cell of the
  // first chunk; later lines of its own chunk repeat each other, and the third chunk has a bad
  // number: with two threads the first of them is still the one reported.
  std::string text = "i,j,k,value\n";
  for (int r = 0; r < 450000; ++r) {
    text += std::to_string(r % 100) + "," + std::to_string(r / 100 % 100) + "," + std::to_string(r / 10000) + ",1\n";
    if (r == 230000) text += "5,6,0,2\n";  // cell [5, 6, 0] was line 607
    if (r == 230010) text += "7,7,77,2\n7,7,77,2\n";
  }
  text += "1,2,3,oops\n";
  ASSERT_GT(text.size(), 4u << 20);
  expectRejected(text, "--threads 2", ":230003:1:", "duplicate cell [5, 6, 0]");
}

// ---- bad input: exit code 2, file:line:column, nothing written ---------------------------------

TEST_F(Csv2Vdb, WrongColumnCount) {
  expectRejected("i,j,k,value\n0,0,0,1\n1,0,0\n", "", ":3:6:", "row has 3 columns, the header names 4");
  expectRejected("i,j,k,value\n0,0,0,1,9\n", "", ":2:9:", "row has 5 columns");
}

TEST_F(Csv2Vdb, NonNumericText) {
  expectRejected("i,j,k,value\n0,0,0,1\n0,1,0,bright\n", "", ":3:7:", "not a number in column 'value' (got 'bright')");
  expectRejected("i,j,k,value\n0,x,0,1\n", "", ":2:3:", "not a number in column 'j'");
}

TEST_F(Csv2Vdb, NanAndInf) {
  expectRejected("i,j,k,value\n0,0,0,nan\n", "", ":2:7:", "is not finite (got 'nan')");
  expectRejected("i,j,k,value\n0,0,0,1\n0,0,1,-inf\n", "--allow-negative", ":3:7:", "is not finite");
  expectRejected("x,y,z,value\n0,inf,0,1\n", "", ":2:3:", "is not finite");
}

TEST_F(Csv2Vdb, NegativeValue) {
  expectRejected("i,j,k,value\n0,0,0,1\n0,0,1,-0.5\n", "", ":3:7:", "negative value in column 'value'");
}

TEST_F(Csv2Vdb, DuplicateCell) {
  expectRejected("i,j,k,value\n0,0,0,1\n1,0,0,1\n0,0,0,2\n", "", ":4:1:", "duplicate cell [0, 0, 0]");
  // Zero values are inactive, yet still name their cell.
  expectRejected("i,j,k,value\n0,0,0,0\n0,0,0,2\n", "", ":3:1:", "duplicate cell [0, 0, 0]");
}

TEST_F(Csv2Vdb, CoordinatesBeyondTheIndexRange) {
  expectRejected("i,j,k,value\n0,0,2147483648,1\n", "", ":2:5:", "beyond the 32-bit index range");
  expectRejected("x,y,z,value\n0,0,0,1\n0,0,1e300,1\n", "--voxel-size 1 --origin 0 0 0", ":3:5:",
                 "beyond the 32-bit index range");
}

TEST_F(Csv2Vdb, IncompleteDenseGridNamesTheFirstMissingCell) {
  std::string box = denseBox("xyz", false);
  box.erase(box.rfind('\n', box.size() - 2) + 1);  // drop the last row
  expectRejected(box, "--dims 2 3 4", ":24:", "first missing cell [1, 2, 3]");
  // With coordinates: a row missing in the middle is found where the lattice breaks.
  std::string withCoords = denseBox("xyz", true);
  const std::string gone = "1,1,0," + std::to_string(boxValue(1, 1, 0)) + "\n";
  withCoords.erase(withCoords.find(gone), gone.size());
  expectRejected(withCoords, "--layout dense", ":5:1:", "expected [1, 1, 0], got [0, 2, 0]");
}

TEST_F(Csv2Vdb, EmptyFile) {
  expectRejected("", "", ":1", "empty file");
  expectRejected("# only a comment\n\n", "", ":2", "no header and no rows");
  expectRejected("i,j,k,value\n# nothing\n", "", ":1", "no data rows after the header");
}

TEST_F(Csv2Vdb, HeaderWithNoUsableColumns) {
  expectRejected("i,j,k\n0,0,0\n", "", ":1:1:", "names no usable value column");
  expectRejected("1,2,3,4\n5,6,7,8\n", "", ":1:1:", "expected a header naming the columns");
}

TEST_F(Csv2Vdb, ScatteredPointsAreNotALattice) {
  expectRejected("x,y,z,value\n0,0,0,1\n1,0,0,1\n0.37,0,0,1\n", "", ":3:1:", "not a lattice");
  expectRejected("x,y,z,value\n0,0,0,1\n0.5,0,0,1\n", "--voxel-size 1 --origin 0 0 0", ":3:1:",
                 "lies 0.5 voxels off the lattice");
}

TEST_F(Csv2Vdb, OneRowOffTheInferredLatticeIsNamed) {
  // One y moved by 0.05 in a lattice of spacing 0.2 once made the inferred spacing 0.05.
  const auto moveY = [](int row) {
    return [row](int r, std::string& line) {
      if (r != row) return;
      const std::size_t a = line.find(','), b = line.find(',', a + 1);
      char y[32];
      std::snprintf(y, sizeof y, "%.7g", std::stod(line.substr(a + 1, b - a - 1)) + 0.05);
      line.replace(a + 1, b - a - 1, y);
    };
  };
  // Row 437 (line 439) is at i=7, j=3, k=4: y = -1 + 0.6 + 0.05; the error gives the value.
  expectRejected(worldCube(0.2, moveY(437)), "", ":439:5:",
                 "not a lattice: y = -0.35 lies 0.25 voxels off the lattice with origin -1 and "
                 "spacing 0.2 (inferred from the most common gap");
  // Moved below the lowest y, it is still that row that is named, not every other one.
  expectRejected(worldCube(0.2, [](int r, std::string& line) {
                   if (r == 5) line = "1.5,-1.05,2,6\n";
                 }),
                 "", ":7:5:", "y = -1.05 lies 0.25 voxels off the lattice with origin -1");
}

TEST_F(Csv2Vdb, InferredSpacingsThatDifferBetweenAxesWarn) {
  std::string text = "x,y,z,value\n";
  for (int k = 0; k < 3; ++k)
    for (int j = 0; j < 3; ++j)
      for (int i = 0; i < 3; ++i)
        text += std::to_string(0.2 * i) + "," + std::to_string(0.2 * j) + "," + std::to_string(0.5 * k) + ",1\n";
  EXPECT_EQ(convertPrinting(text, "").output,
            warning("the inferred voxel spacings differ between axes by more than 10 % (x 0.2, "
                    "y 0.2, z 0.5); give --voxel-size if the lattice is finer along some axis"));
  auto g = molten::readGrid(dir_ / "out.vdb", "emission");
  EXPECT_NEAR(g->voxelSize()[2], 0.5, 1e-12);
  EXPECT_EQ(g->activeVoxelCount(), 27u);
  // Given, the voxel size is not questioned.
  EXPECT_EQ(convertPrinting(text, "--voxel-size 0.2 0.2 0.5").output, "");
}

TEST_F(Csv2Vdb, AnInferredBoxLessThanHalfFilledWarns) {
  // Ten points on the diagonal of a 10x10x10 box fill 1 % of it.
  std::string text = "x,y,z,value\n";
  for (int i = 0; i < 10; ++i) {
    text += std::to_string(i) + "," + std::to_string(i) + "," + std::to_string(i) + ",1\n";
  }
  EXPECT_EQ(convertPrinting(text, "").output,
            warning("the rows fill 1 % of the 10x10x10 box of the inferred lattice (spacing 1 x "
                    "1 x 1); give --voxel-size if the data's spacing is coarser"));
  EXPECT_EQ(molten::readGrid(dir_ / "out.vdb", "emission")->activeVoxelCount(), 10u);
}

TEST_F(Csv2Vdb, MalformedQuotedFields) {
  expectRejected("i,j,k,value\n0,0,0,\"1.5\n", "", ":2:7:", "a quoted field is not closed on its line");
  expectRejected("i,j,k,value\n0,0,\"0\"1,1.5\n", "", ":2:8:", "text after the closing quote");
  expectRejected("\"i,j,k,value\n", "", ":1:1:", "a quoted field is not closed on its line");
}

TEST_F(Csv2Vdb, DecimalCommaRefusesPointsAndCommaDelimiters) {
  expectRejected("i;j;k;value\n0;0;0;1.5\n", "--decimal-comma", ":2:7:",
                 "not a number in column 'value' (with --decimal-comma the decimal separator is ',')");
  const ToolRun r = run(write("c.csv", "i,j,k,value\n0,0,0,1\n").string() + " o.vdb --decimal-comma");
  EXPECT_EQ(r.exitCode, 1) << r.output;
  EXPECT_NE(r.output.find("--decimal-comma needs a delimiter other than ','"), std::string::npos) << r.output;
}

TEST_F(Csv2Vdb, UsageErrorsExitWithOneAndPointToHelp) {
  const fs::path csv = write("in.csv", "i,j,k,value\n0,0,0,1\n");
  for (const std::string& args : {std::string(""), csv.string() + " o.vdb --duplicates often",
                                  csv.string() + " o.vdb --order xxz", csv.string() + " o.vdb --no-such-flag"}) {
    const ToolRun r = run(args);
    EXPECT_EQ(r.exitCode, 1) << args << "\n" << r.output;
    EXPECT_NE(r.output.find("--help"), std::string::npos) << r.output;
  }
  const ToolRun help = run("--help");
  EXPECT_EQ(help.exitCode, 0);
  EXPECT_NE(help.output.find("--cell-centered"), std::string::npos);
}

TEST_F(Csv2Vdb, FailureLeavesAnExistingOutputUntouched) {
  const fs::path vdb = dir_ / "keep.vdb";
  std::ofstream(vdb) << "previous good output";
  const fs::path csv = write("in.csv", "i,j,k,value\n0,0,0,1\n0,0,0,oops\n");
  EXPECT_EQ(run(csv.string() + " " + vdb.string()).exitCode, 2);
  std::ifstream in(vdb);
  std::string s;
  std::getline(in, s);
  EXPECT_EQ(s, "previous good output");
}

// ---- files made by others (skipped when the shared data is absent) ----------------------------

class SharedCsv : public Csv2Vdb {
 protected:
  fs::path shared(const std::string& name) {
    const fs::path p = fs::path(MOLTEN_SHARED_DATA_DIR) / "csv" / name;
    if (!fs::exists(p)) return {};
    return p;
  }
};

TEST_F(SharedCsv, ClebschCubicBecomesA25CubedGridMatchingItsRows) {
  const fs::path csv = shared("plotly_clebsch-cubic.csv");
  if (csv.empty()) GTEST_SKIP() << "shared data absent: " << MOLTEN_SHARED_DATA_DIR;
  const ToolRun r = run(csv.string() + " " + (dir_ / "c.vdb").string() + " --allow-negative --layout dense --summary");
  ASSERT_EQ(r.exitCode, 0) << r.output;
  EXPECT_NE(r.output.find("dense zyx 25x25x25"), std::string::npos) << r.output;
  auto g = openvdb::gridPtrCast<openvdb::FloatGrid>(molten::readGrid(dir_ / "c.vdb", "emission"));
  ASSERT_TRUE(g);
  const openvdb::CoordBBox box = g->evalActiveVoxelBoundingBox();
  EXPECT_EQ(box.dim(), openvdb::Coord(25, 25, 25));

  std::ifstream in(csv);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  std::mt19937 rng(2026);
  std::uniform_int_distribution<std::size_t> pick(1, lines.size() - 1);
  for (int n = 0; n < 20; ++n) {
    const std::string& line = lines[pick(rng)];
    double idx, x, y, z, v;
    ASSERT_EQ(std::sscanf(line.c_str(), "%lf,%lf,%lf,%lf,%lf", &idx, &x, &y, &z, &v), 5) << line;
    const openvdb::Coord ijk = g->transform().worldToIndexCellCentered(openvdb::Vec3d(x, y, z));
    const openvdb::Vec3d back = g->transform().indexToWorld(ijk);
    EXPECT_NEAR(back.x(), x, 1e-9);
    EXPECT_NEAR(back.z(), z, 1e-9);
    EXPECT_FLOAT_EQ(g->tree().getValue(ijk), float(v)) << line;
  }
}

TEST_F(SharedCsv, VortexPointsAreRejectedAsNotALattice) {
  const fs::path csv = shared("plotly_vortex.csv");
  if (csv.empty()) GTEST_SKIP() << "shared data absent: " << MOLTEN_SHARED_DATA_DIR;
  const ToolRun r = run(csv.string() + " " + (dir_ / "v.vdb").string() + " --value-columns u,v,w --allow-negative");
  EXPECT_EQ(r.exitCode, 2) << r.output;
  EXPECT_NE(r.output.find("not a lattice"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir_ / "v.vdb"));
}

TEST_F(SharedCsv, TabSeparatedScatteredPointsAreRejected) {
  const fs::path csv = shared("vtkdata_sparsePoints.txt");
  if (csv.empty()) GTEST_SKIP() << "shared data absent: " << MOLTEN_SHARED_DATA_DIR;
  const ToolRun r = run(csv.string() + " " + (dir_ / "p.vdb").string());
  EXPECT_EQ(r.exitCode, 2) << r.output;
  EXPECT_NE(r.output.find("not a lattice"), std::string::npos) << r.output;
}
