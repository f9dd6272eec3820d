#include "molten/grid/emission_field.h"

#include <gtest/gtest.h>
#include <openvdb/openvdb.h>
#include <openvdb/tools/Interpolation.h>
#include <tbb/parallel_for.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <random>
#include <vector>

#include "molten/core/error.h"
#include "molten/grid/vdb_io.h"

namespace molten {
namespace {

const LineIntegrator kExact{LineMethod::Exact, 1};
LineIntegrator midpoint(int n) { return {LineMethod::Midpoint, n}; }
LineIntegrator stratified(int n) { return {LineMethod::Stratified, n}; }

// A float grid with the given voxel size whose voxels in [lo, hi]³ hold f(i, j, k).
openvdb::FloatGrid::Ptr makeGrid(int lo, int hi, double voxelSize,
                                 const std::function<float(int, int, int)>& f) {
  initializeVdb();
  auto grid = openvdb::FloatGrid::create(0.f);
  grid->setTransform(openvdb::math::Transform::createLinearTransform(voxelSize));
  auto acc = grid->getAccessor();
  for (int i = lo; i <= hi; ++i)
    for (int j = lo; j <= hi; ++j)
      for (int k = lo; k <= hi; ++k) acc.setValue({i, j, k}, f(i, j, k));
  return grid;
}

Segment between(const Vec3d& a, const Vec3d& b) {
  const Vec3d d = b - a;
  return {a, d / length(d), length(d)};
}

double relativeError(const Rgb& a, const Rgb& b) {
  const double scale = std::max({std::fabs(b.r), std::fabs(b.g), std::fabs(b.b), 1e-30f});
  return std::max({std::fabs(a.r - b.r), std::fabs(a.g - b.g), std::fabs(a.b - b.b)}) / scale;
}

bool finite(const Rgb& c) { return std::isfinite(c.r) && std::isfinite(c.g) && std::isfinite(c.b); }

Vec3d randomPoint(std::mt19937& rng, double lo, double hi) {
  std::uniform_real_distribution<double> u(lo, hi);
  return {u(rng), u(rng), u(rng)};
}

TEST(EmissionField, LinearFieldIsIntegratedExactlyByExactAndMidpoint) {
  // Trilinear interpolation reproduces a linear field, so E = L·(e(a) + e(b))/2.
  const double h = 0.1;
  auto e = [](const Vec3d& p) { return 2.0 + 0.3 * p.x - 0.2 * p.y + 0.5 * p.z; };
  auto grid = makeGrid(0, 31, h, [&](int i, int j, int k) { return float(e(Vec3d(i, j, k) * h)); });
  EmissionParams params;
  params.L = Rgb(1.f, 0.5f, 0.25f);
  params.scale = 3;
  const EmissionField field(grid, params);
  std::mt19937 rng(1);
  for (int trial = 0; trial < 20; ++trial) {
    const Vec3d a = randomPoint(rng, 0.05, 3.05), b = randomPoint(rng, 0.05, 3.05);
    const Segment s = between(a, b);
    const double expected = s.length * (e(a) + e(b)) / 2;
    const Rgb want = params.L * float(params.scale * expected);
    for (const LineIntegrator& li : {kExact, midpoint(1), midpoint(7), midpoint(64)}) {
      EXPECT_LT(relativeError(field.integrate(s, li), want), 2e-6)
          << lineMethodName(li.method) << " " << li.steps;
    }
  }
}

TEST(EmissionField, NonUniformVoxelSizesAreIntegratedInIndexSpace) {
  // Voxels 0.5 × 0.7 × 1.3 and a world-space linear field: still exact.
  initializeVdb();
  auto grid = openvdb::FloatGrid::create(0.f);
  const openvdb::Vec3d voxel(0.5, 0.7, 1.3), shift(-3, 1, 2);
  grid->setTransform(openvdb::math::Transform::Ptr(new openvdb::math::Transform(
      openvdb::math::MapBase::Ptr(new openvdb::math::ScaleTranslateMap(voxel, shift)))));
  auto e = [](const Vec3d& p) { return 5.0 + 0.3 * p.x + 0.2 * p.y - 0.1 * p.z; };
  auto acc = grid->getAccessor();
  for (int i = 0; i < 24; ++i)
    for (int j = 0; j < 24; ++j)
      for (int k = 0; k < 24; ++k) {
        const openvdb::Vec3d w = grid->indexToWorld(openvdb::Coord(i, j, k));
        acc.setValue({i, j, k}, float(e({w.x(), w.y(), w.z()})));
      }
  const EmissionField field(grid);
  std::mt19937 rng(2);
  for (int trial = 0; trial < 20; ++trial) {
    auto inside = [&] {
      std::uniform_real_distribution<double> u(0.2, 22.8);
      const openvdb::Vec3d w = grid->indexToWorld(openvdb::Vec3d(u(rng), u(rng), u(rng)));
      return Vec3d(w.x(), w.y(), w.z());
    };
    const Vec3d a = inside(), b = inside();
    const Segment s = between(a, b);
    const float expected = float(s.length * (e(a) + e(b)) / 2);
    EXPECT_LT(relativeError(field.integrate(s, kExact), Rgb(expected)), 2e-6);
    EXPECT_LT(relativeError(field.integrate(s, midpoint(3)), Rgb(expected)), 2e-6);
  }
}

// Random trilinear fields with empty leaves and negative coordinates, as scalar and RGB grids.
TEST(EmissionField, ExactMatchesFineMidpointOnRandomFields) {
  initializeVdb();
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> value(0.f, 1.f);
  auto scalar = openvdb::FloatGrid::create(0.f);
  auto rgb = openvdb::Vec3SGrid::create(openvdb::Vec3s(0.f));
  for (auto* g : {static_cast<openvdb::GridBase*>(scalar.get()), static_cast<openvdb::GridBase*>(rgb.get())}) {
    g->setTransform(openvdb::math::Transform::createLinearTransform(0.05));
  }
  auto sAcc = scalar->getAccessor();
  auto cAcc = rgb->getAccessor();
  for (int i = -12; i < 12; ++i)
    for (int j = -12; j < 12; ++j)
      for (int k = -12; k < 12; ++k) {
        if ((i >= 0 && i < 8 && j >= 0 && j < 8)) continue;  // empty leaves inside the box
        sAcc.setValue({i, j, k}, value(rng));
        cAcc.setValue({i, j, k}, openvdb::Vec3s(value(rng), value(rng), value(rng)));
      }
  const EmissionField fScalar(scalar), fRgb(rgb);
  EXPECT_EQ(fScalar.kind(), FieldKind::Scalar);
  EXPECT_EQ(fRgb.kind(), FieldKind::Rgb);
  for (int trial = 0; trial < 10; ++trial) {
    const Segment s = between(randomPoint(rng, -0.8, 0.8), randomPoint(rng, -0.8, 0.8));
    for (const EmissionField* f : {&fScalar, &fRgb}) {
      const Rgb exact = f->integrate(s, kExact);
      EXPECT_LT(relativeError(exact, f->integrate(s, midpoint(100000))), 1e-5);
    }
  }
}

// The header promises OpenVDB's BoxSampler convention (trilinear between voxel centres, the
// background outside stored voxels): compare with it at random points of a random sparse grid
// with a translated, non-cubic voxel, and compare short exact integrals with a fine midpoint
// rule over BoxSampler's values.
TEST(EmissionField, AgreesWithOpenVdbBoxSampler) {
  initializeVdb();
  std::mt19937 rng(12);
  std::uniform_real_distribution<float> value(0.f, 1.f);
  auto grid = openvdb::FloatGrid::create(0.f);
  grid->setTransform(openvdb::math::Transform::Ptr(new openvdb::math::Transform(
      openvdb::math::MapBase::Ptr(new openvdb::math::ScaleTranslateMap(
          openvdb::Vec3d(0.3, 0.25, 0.4), openvdb::Vec3d(0.11, -0.7, 0.25))))));
  auto acc = grid->getAccessor();
  std::bernoulli_distribution storedLeaf(0.6), storedVoxel(0.8);
  for (int li = -2; li < 2; ++li)
    for (int lj = -2; lj < 2; ++lj)
      for (int lk = -2; lk < 2; ++lk) {
        if (!storedLeaf(rng)) continue;
        for (int v = 0; v < 512; ++v) {
          if (storedVoxel(rng)) acc.setValue({8 * li + (v >> 6), 8 * lj + ((v >> 3) & 7), 8 * lk + (v & 7)}, value(rng));
        }
      }
  const EmissionField field(grid);
  const openvdb::tools::GridSampler<openvdb::FloatGrid, openvdb::tools::BoxSampler> sampler(*grid);
  auto worldPoint = [&] {  // anywhere in and around the stored leaves, index [-20, 20]³
    std::uniform_real_distribution<double> u(-20, 20);
    const openvdb::Vec3d w = grid->indexToWorld(openvdb::Vec3d(u(rng), u(rng), u(rng)));
    return Vec3d(w.x(), w.y(), w.z());
  };
  auto boxSample = [&](const Vec3d& p) { return double(sampler.wsSample(openvdb::Vec3d(p.x, p.y, p.z))); };
  for (int trial = 0; trial < 2000; ++trial) {
    const Vec3d p = worldPoint();
    EXPECT_NEAR(field.emission(p).r, boxSample(p), 1e-6) << p.x << " " << p.y << " " << p.z;
  }
  for (int trial = 0; trial < 20; ++trial) {
    const Vec3d a = worldPoint();
    const Segment s{a, normalize(worldPoint() - a), 1.5};  // a few voxels long
    constexpr int kSteps = 20000;
    double midpointSum = 0;
    for (int i = 0; i < kSteps; ++i) midpointSum += boxSample(s.origin + s.direction * ((i + 0.5) * s.length / kSteps));
    const double expected = midpointSum * s.length / kSteps;
    EXPECT_NEAR(field.integrate(s, kExact).r, expected, 1e-6 * std::max(1.0, expected));
  }
}

TEST(EmissionField, MidpointErrorFallsAsInverseSquareOfSteps) {
  // A smooth field at voxel size 1/128 of a unit sphere's radius; log-log slope of the error.
  const double h = 1.0 / 128;
  auto grid = makeGrid(-130, 130, h, [&](int i, int j, int k) {
    const double x = i * h, y = j * h, z = k * h;
    return float(1 + 0.5 * std::sin(3 * x + 1) * std::cos(2 * y) + 0.3 * z * z);
  });
  const EmissionField field(grid);
  const Segment s = between({-0.9, -0.3, 0.2}, {0.8, 0.6, -0.5});
  const double exact = field.integrate(s, kExact).r;
  std::vector<double> logN, logErr;
  for (int n : {4, 8, 16, 32, 64}) {
    logN.push_back(std::log(n));
    logErr.push_back(std::log(std::fabs(field.integrate(s, midpoint(n)).r - exact)));
  }
  double mx = 0, my = 0;
  for (size_t i = 0; i < logN.size(); ++i) mx += logN[i] / logN.size(), my += logErr[i] / logN.size();
  double sxy = 0, sxx = 0;
  for (size_t i = 0; i < logN.size(); ++i) {
    sxy += (logN[i] - mx) * (logErr[i] - my);
    sxx += (logN[i] - mx) * (logN[i] - mx);
  }
  EXPECT_NEAR(sxy / sxx, -2.0, 0.25);
}

TEST(EmissionField, AttenuationMatchesClosedFormForConstantField) {
  auto grid = makeGrid(0, 40, 0.1, [](int, int, int) { return 2.f; });
  EmissionParams params;
  for (Rgb sigma : {Rgb(0.5f, 2.f, 8.f), Rgb(1e-4f, 0.f, 40.f)}) {
    params.sigmaA = sigma;
    const EmissionField field(grid, params);
    const Segment s = between({0.3, 0.5, 0.4}, {3.7, 2.9, 3.1});
    auto closed = [&](float sg) { return sg == 0 ? 2 * s.length : 2 * (1 - std::exp(-sg * s.length)) / sg; };
    const Rgb want(float(closed(sigma.r)), float(closed(sigma.g)), float(closed(sigma.b)));
    EXPECT_LT(relativeError(field.integrate(s, kExact), want), 1e-5);
  }
}

TEST(EmissionField, AttenuatedRandomFieldExactMatchesFineMidpoint) {
  std::mt19937 rng(4);
  std::uniform_real_distribution<float> value(0.f, 1.f);
  auto grid = makeGrid(0, 20, 0.1, [&](int, int, int) { return value(rng); });
  EmissionParams params;
  params.sigmaA = Rgb(0.3f, 1.5f, 6.f);
  params.L = Rgb(1.f, 0.4f, 0.1f);
  const EmissionField field(grid, params);
  for (int trial = 0; trial < 5; ++trial) {
    const Segment s = between(randomPoint(rng, 0.02, 1.98), randomPoint(rng, 0.02, 1.98));
    EXPECT_LT(relativeError(field.integrate(s, kExact), field.integrate(s, midpoint(100000))), 1e-5);
  }
}

TEST(EmissionField, StratifiedIsUnbiased) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> value(0.f, 1.f);
  auto grid = makeGrid(0, 20, 0.1, [&](int, int, int) { return value(rng); });
  const EmissionField field(grid);
  const Segment s = between({0.1, 0.2, 0.3}, {1.9, 1.2, 1.7});
  const double exact = field.integrate(s, kExact).r;
  for (int n : {1, 4}) {
    const int m = 20000;
    double sum = 0, sum2 = 0;
    std::uniform_real_distribution<float> u(0.f, 1.f);
    for (int i = 0; i < m; ++i) {
      const double x = field.integrate(s, stratified(n), u(rng)).r;
      sum += x, sum2 += x * x;
    }
    const double mean = sum / m, stdError = std::sqrt((sum2 / m - mean * mean) / m);
    EXPECT_GT(stdError, 0);
    EXPECT_LT(std::fabs(mean - exact), 4 * stdError) << n << " steps";
  }
}

TEST(EmissionField, AdditiveOverSplitSegments) {
  // E(a, L) = E(a, l) + exp(−σl)·E(a + l·d, L − l): the walk starts correctly anywhere inside.
  std::mt19937 rng(6);
  std::uniform_real_distribution<float> value(0.f, 1.f);
  auto grid = makeGrid(-9, 9, 0.1, [&](int, int, int) { return value(rng); });
  EmissionParams params;
  params.sigmaA = Rgb(0.f, 0.7f, 3.f);
  const EmissionField field(grid, params);
  for (int trial = 0; trial < 10; ++trial) {
    const Segment s = between(randomPoint(rng, -1.2, 1.2), randomPoint(rng, -1.2, 1.2));
    const double l = s.length * std::uniform_real_distribution<double>(0, 1)(rng);
    const Rgb whole = field.integrate(s, kExact);
    const Rgb first = field.integrate({s.origin, s.direction, l}, kExact);
    const Rgb second = field.integrate({s.origin + s.direction * l, s.direction, s.length - l}, kExact);
    const Rgb decay(1.f, std::exp(-0.7f * float(l)), std::exp(-3.f * float(l)));
    EXPECT_LT(relativeError(first + decay * second, whole), 1e-5);
  }
}

// --- Stability: the cases where walks classically fail -------------------------------------

class Stability : public ::testing::Test {
 protected:
  void SetUp() override {
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> value(0.1f, 1.f);
    grid_ = makeGrid(0, 15, 1.0, [&](int, int, int) { return value(rng); });
    field_ = std::make_unique<EmissionField>(grid_);
  }
  // Every method returns a finite, non-negative value, and exact agrees with fine midpoint.
  void checkAll(const Segment& s, const char* what) {
    LineStats stats;
    const Rgb exact = field_->integrate(s, kExact, 0.5f, &stats);
    EXPECT_TRUE(finite(exact) && exact.r >= 0) << what;
    EXPECT_LE(stats.cells, 3 * 17 + 3) << what;  // at most the cells of the box, per axis
    for (const LineIntegrator& li : {midpoint(16), stratified(16)}) {
      const Rgb r = field_->integrate(s, li, 0.3f);
      EXPECT_TRUE(finite(r) && r.r >= 0) << what;
    }
    if (s.length > 0 && s.length < 1e3) {
      EXPECT_LT(relativeError(exact, field_->integrate(s, midpoint(200000))), 1e-5) << what;
    }
  }
  openvdb::FloatGrid::Ptr grid_;
  std::unique_ptr<EmissionField> field_;
};

TEST_F(Stability, SegmentMissingTheGridIsZero) {
  for (const Segment& s : {between({-5, -5, -5}, {-5, 30, -5}), between({20, 0, 0}, {40, 10, 3}),
                           between({-3, 8, 8}, {-1.01, 8, 8})}) {
    LineStats stats;
    EXPECT_TRUE(field_->integrate(s, kExact, 0.5f, &stats).isBlack());
    EXPECT_EQ(stats.cells, 0);
    EXPECT_TRUE(field_->integrate(s, midpoint(32)).isBlack());
  }
}

TEST_F(Stability, StartsInsideTheGrid) { checkAll(between({7.3, 7.1, 7.9}, {30, 2, -4}), "inside"); }

TEST_F(Stability, LiesOnVoxelFacesAndAlongAxes) {
  checkAll(between({5, 7, -3}, {5, 7, 20}), "on a line of dual-cell edges");
  checkAll(between({5, -3, 7.5}, {5, 20, 7.5}), "on a dual-cell face");
  checkAll(between({-3, 4.25, 9.5}, {20, 4.25, 9.5}), "along x");
  checkAll(between({0, 0, 0}, {15, 15, 15}), "along the diagonal through lattice points");
}

TEST_F(Stability, ZeroLengthAndInvalidSegmentsAreZero) {
  for (const Segment& s : {Segment{{5, 5, 5}, {1, 0, 0}, 0}, Segment{{5, 5, 5}, {1, 0, 0}, -2},
                           Segment{{5, 5, 5}, {NAN, 0, 0}, 3}, Segment{{5, 5, 5}, {1, 0, 0}, NAN}}) {
    for (const LineIntegrator& li : {kExact, midpoint(8), stratified(8)}) {
      EXPECT_TRUE(field_->integrate(s, li).isBlack());
    }
  }
}

TEST_F(Stability, FarLongerThanTheGrid) {
  const Segment inside = between({-2, 3.3, 4.4}, {18, 9.1, 11.7});
  const Rgb expected = field_->integrate(inside, kExact);
  for (double len : {1e6, 1e15, 1e300}) {
    const Segment longer{inside.origin, inside.direction, len};
    LineStats stats;
    EXPECT_LT(relativeError(field_->integrate(longer, kExact, 0.5f, &stats), expected), 1e-6);
    EXPECT_LE(stats.cells, 60);
    EXPECT_TRUE(finite(field_->integrate(longer, stratified(64), 0.7f)));
  }
}

TEST_F(Stability, GrazesASingleCorner) {
  // Touches the grid's outermost dual-cell corner (−1, −1, −1) and nothing else.
  const Segment s = between({-3, -1, -1}, {1, -1, -5});
  checkAll(s, "corner");
  EXPECT_NEAR(field_->integrate(s, kExact).r, 0.f, 1e-6f);
  checkAll(between({-1.5, -0.5, 3}, {0.5, -2.5, 3}), "one corner cell");
}

TEST(EmissionFieldStability, SkipsEmptySpaceBetweenActiveRegions) {
  auto grid = makeGrid(0, 7, 1.0, [](int, int, int) { return 1.f; });
  auto acc = grid->getAccessor();
  for (int i = 0; i < 8; ++i) acc.setValue({100000 + i, 3, 3}, 1.f);
  const EmissionField both(grid);
  const Segment s = between({-4, 3, 3}, {100020, 3, 3});
  LineStats stats;
  const Rgb r = both.integrate(s, kExact, 0.5f, &stats);
  // Each region: 9 dual cells of value-weighted length; a constant row of 8 ones has
  // integral 7 (between centres) + 2·½ (ramps at the ends) = 8.
  EXPECT_NEAR(r.r, 16.f, 1e-4f);
  EXPECT_LE(stats.cells, 40);  // 2 regions × (16 cells of two mask blocks), not 100 000
}

TEST(EmissionFieldStability, GridsTooWideForTheLeafTableReadTheTree) {
  // The same random block alone (its leaves in a table) and with a copy 16,000 voxels away on
  // every axis (a box of 2,001³ leaves, too many to tabulate, so the walk reads the tree).
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> value(0.5f, 2.f);
  auto alone = makeGrid(0, 11, 0.5, [&](int, int, int) { return value(rng); });
  auto wide = alone->deepCopy();
  auto acc = wide->getAccessor();
  for (auto it = alone->cbeginValueOn(); it; ++it) {
    acc.setValue(it.getCoord().offsetBy(16000), *it);
  }
  const EmissionField narrowField(alone), wideField(wide);
  for (int i = 0; i < 20; ++i) {
    const Segment s = between(randomPoint(rng, -1, 7), randomPoint(rng, -1, 7));
    const Rgb expected = narrowField.integrate(s, midpoint(100000));
    EXPECT_LT(relativeError(narrowField.integrate(s, kExact), expected), 1e-6) << "chord " << i;
    EXPECT_LT(relativeError(wideField.integrate(s, kExact), expected), 1e-6) << "chord " << i;
  }
}

TEST(EmissionFieldStability, ActiveTilesEmitLikeTheirVoxels) {
  // A constant tile of 8³ voxels (value 2) next to a 128³ tile (value 1): no leaves at all.
  initializeVdb();
  auto grid = openvdb::FloatGrid::create(0.f);
  grid->tree().addTile(1, openvdb::Coord(-8, 0, 0), 2.f, true);
  grid->tree().addTile(2, openvdb::Coord(0, 0, 0), 1.f, true);
  const EmissionField field(grid);
  // Along x at y = z = 4: 2 on [−8, −1], 1 on [0, 127], linear ramps between centres.
  const Segment s = between({-20, 4, 4}, {200, 4, 4});
  const double expected = 0.5 * 2 + 7 * 2 + 0.5 * (2 + 1) + 127 * 1 + 0.5 * 1;
  EXPECT_NEAR(field.integrate(s, kExact).r, expected, 1e-4);
  EXPECT_NEAR(field.integrate(s, midpoint(200000)).r, expected, 1e-3);
  const Segment oblique = between({-9.3, 1.2, -0.7}, {130, 127.6, 40.1});
  EXPECT_LT(relativeError(field.integrate(oblique, kExact), field.integrate(oblique, midpoint(200000))), 1e-5);
}

TEST(EmissionFieldStability, SingleActiveVoxelGivesTheHatIntegral) {
  const double h = 0.25;
  auto grid = makeGrid(3, 3, h, [](int, int, int) { return 1.f; });
  const EmissionField field(grid);
  // Along x through the voxel centre the trilinear hat is (1 − |x|): integral one voxel = h.
  const Segment s = between({-1, 3 * h, 3 * h}, {2, 3 * h, 3 * h});
  EXPECT_NEAR(field.integrate(s, kExact).r, h, 1e-6);
  EXPECT_NEAR(field.integrate(s, midpoint(120000)).r, h, 1e-6);
  // Any line: exact agrees with fine midpoint.
  const Segment oblique = between({0.5, 0.6, 0.95}, {1.0, 0.9, 0.6});
  EXPECT_NEAR(field.integrate(oblique, kExact).r, field.integrate(oblique, midpoint(200000)).r, 1e-6);
  Vec3d lo, hi;
  field.worldBounds(lo, hi);
  EXPECT_LE(lo.x, 2 * h);  // conservative: the voxel's dual cells lie in [2h, 4h]
  EXPECT_GE(hi.x, 4 * h);
  EXPECT_LE(hi.x - lo.x, 9 * h);
}

TEST(EmissionFieldStability, EmptyGridIsZeroEverywhere) {
  initializeVdb();
  const EmissionField field(openvdb::FloatGrid::create(0.f));
  const Segment s = between({-10, -10, -10}, {10, 10, 10});
  for (const LineIntegrator& li : {kExact, midpoint(8), stratified(8)}) {
    EXPECT_TRUE(field.integrate(s, li).isBlack());
  }
  EXPECT_TRUE(field.emission({0, 0, 0}).isBlack());
  Vec3d lo, hi;
  field.worldBounds(lo, hi);
  EXPECT_GT(lo.x, hi.x);
}

TEST(EmissionField, ParallelIntegrationEqualsSerial) {
  std::mt19937 rng(8);
  std::uniform_real_distribution<float> value(0.f, 1.f);
  auto grid = makeGrid(-20, 20, 0.05, [&](int, int, int) { return value(rng); });
  const EmissionField field(grid);
  std::vector<Segment> segments;
  for (int i = 0; i < 2000; ++i) segments.push_back(between(randomPoint(rng, -1, 1), randomPoint(rng, -1, 1)));
  std::vector<Rgb> serial, parallel(segments.size());
  for (const Segment& s : segments) serial.push_back(field.integrate(s, kExact));
  tbb::parallel_for(size_t(0), segments.size(), [&](size_t i) { parallel[i] = field.integrate(segments[i], kExact); });
  EXPECT_EQ(serial, parallel);
}

// --- Temperature grids ---------------------------------------------------------------------

openvdb::FloatGrid::Ptr randomTemperatureGrid(std::mt19937& rng) {
  std::uniform_real_distribution<float> kelvin(500.f, 3000.f);
  auto grid = makeGrid(0, 12, 0.1, [&](int, int, int) { return kelvin(rng); });
  grid->setName("temperature");
  return grid;
}

TEST(EmissionFieldTemperature, PointEmissionIsTheBlackbodyColour) {
  std::mt19937 rng(9);
  auto grid = randomTemperatureGrid(rng);
  EmissionParams params;
  params.temperatureOffset = 100;
  params.temperatureScale = 1.5f;
  params.scale = 2;
  for (BlackbodyMode mode : {BlackbodyMode::Normalized, BlackbodyMode::Physical}) {
    params.blackbodyMode = mode;
    const EmissionField field(grid, params);
    EXPECT_EQ(field.kind(), FieldKind::Temperature);
    for (int trial = 0; trial < 20; ++trial) {
      const openvdb::Coord ijk(trial % 13, (trial * 7) % 13, (trial * 5) % 13);
      const double t = (grid->tree().getValue(ijk) - 100.0) * 1.5;
      const Rgb got = field.emission({ijk.x() * 0.1, ijk.y() * 0.1, ijk.z() * 0.1});
      EXPECT_LT(relativeError(got, blackbodyRgb(t, mode) * 2.f), 1e-5) << t << " K";
    }
  }
}

TEST(EmissionFieldTemperature, ExactIsWithin1e4OfFineMidpointAcrossTheCutoff) {
  std::mt19937 rng(10);
  auto grid = randomTemperatureGrid(rng);
  EmissionParams params;
  params.temperatureCutoff = 1500;  // about 40 % of the voxels are below: many crossings
  for (BlackbodyMode mode : {BlackbodyMode::Normalized, BlackbodyMode::Physical}) {
    params.blackbodyMode = mode;
    params.sigmaA = mode == BlackbodyMode::Physical ? Rgb(0.5f, 1.f, 2.f) : Rgb(0.f);
    const EmissionField field(grid, params);
    for (int trial = 0; trial < 4; ++trial) {
      const Segment s = between(randomPoint(rng, 0.02, 1.18), randomPoint(rng, 0.02, 1.18));
      const Rgb exact = field.integrate(s, kExact);
      EXPECT_LT(relativeError(exact, field.integrate(s, midpoint(200000))), 1e-4);
    }
  }
}

// --- Bad input --------------------------------------------------------------------------------

TEST(EmissionFieldErrors, RefusesWhatItCannotIntegrate) {
  initializeVdb();
  auto message = [](const std::function<void()>& f) {
    try {
      f();
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message([] { EmissionField(openvdb::Int32Grid::create(0)); }).find("float grid"), std::string::npos);
  EXPECT_NE(message([] { EmissionField(openvdb::FloatGrid::create(1.f)); }).find("background"), std::string::npos);
  EmissionParams rgbKind;
  rgbKind.kind = FieldKind::Rgb;
  EXPECT_NE(message([&] { EmissionField(openvdb::FloatGrid::create(0.f), rgbKind); }).find("vec3s"), std::string::npos);
  EmissionParams negative;
  negative.sigmaA = Rgb(-1.f);
  EXPECT_NE(message([&] { EmissionField(openvdb::FloatGrid::create(0.f), negative); }).find("sigma_a"), std::string::npos);
  auto frustum = openvdb::FloatGrid::create(0.f);
  frustum->setTransform(openvdb::math::Transform::createFrustumTransform(
      openvdb::BBoxd(openvdb::Vec3d(0), openvdb::Vec3d(10)), 0.5, 1.0));
  EXPECT_NE(message([&] { EmissionField{frustum}; }).find("non-linear"), std::string::npos);
  EXPECT_THROW(parseLineIntegrator("simpson"), UsageError);
  EXPECT_THROW(parseLineIntegrator("midpoint", 0), UsageError);
  EXPECT_EQ(parseLineIntegrator("stratified", 8).method, LineMethod::Stratified);
  EXPECT_EQ(parseLineIntegrator("exact").method, LineMethod::Exact);
}

// --- A real grid with non-uniform voxels (0.703, 0.703, 0.716) ----------------------------------

TEST(EmissionFieldData, OpenUsdDensityWithNonUniformVoxels) {
  const std::filesystem::path file = std::filesystem::path(MOLTEN_SHARED_DATA_DIR) / "vdb/openusd_densityAndHeat.vdb";
  if (!std::filesystem::exists(file)) GTEST_SKIP() << file << " is absent";
  const GridPtr grid = readGrid(file, "density");
  const EmissionField field(grid);
  Vec3d lo, hi;
  field.worldBounds(lo, hi);
  std::mt19937 rng(11);
  int nonZero = 0;
  for (int trial = 0; trial < 8; ++trial) {
    auto inBox = [&] {
      std::uniform_real_distribution<double> u(0, 1);
      return Vec3d(lo.x + u(rng) * (hi.x - lo.x), lo.y + u(rng) * (hi.y - lo.y), lo.z + u(rng) * (hi.z - lo.z));
    };
    const Segment s = between(inBox(), inBox());
    const Rgb exact = field.integrate(s, kExact);
    nonZero += exact.r > 0;
    const Rgb reference = field.integrate(s, midpoint(100000));
    EXPECT_NEAR(exact.r, reference.r, 1e-5 * std::max(1.f, reference.r));
  }
  EXPECT_GT(nonZero, 0);
}

}  // namespace
}  // namespace molten
