// pbrt-v4's disk, cylinder and loopsubdiv shapes against closed forms: areas, ray hits,
// orientation, a disk light's power and irradiance, and Loop subdivision's limit surface; the
// ray origins' one-float steps against std::nextafter.

#include <gtest/gtest.h>

#include <bit>
#include <cfloat>
#include <cmath>
#include <random>

#include "accel.h"
#include "loop_subdivision.h"
#include "molten/core/error.h"
#include "molten/render/renderer.h"
#include "molten/render/scene.h"
#include "sample_moments.h"
#include "scene_data.h"

using namespace molten::render;
using molten::Vec3d;
using molten::Vec3f;

namespace {

const char* kHeader = "Camera \"perspective\"\nWorldBegin\n";

Scene sceneOf(const std::string& worldText) {
  return Scene::fromString(std::string(kHeader) + worldText, "t.pbrt");
}

std::string errorOf(const std::string& worldText) {
  try {
    sceneOf(worldText);
  } catch (const molten::InputError& e) {
    return e.what();
  }
  return "(no error)";
}

const TriangleMesh& meshOf(const Scene& scene, std::size_t i = 0) {
  return std::get<TriangleMesh>(scene.data().shapes.at(i).geometry);
}

double meshArea(const TriangleMesh& mesh) {
  double sum = 0;
  for (std::uint32_t t = 0; t < mesh.triangleCount(); ++t) sum += mesh.area(t);
  return sum;
}

// The tessellation's bound: 512 chords per turn fall short of the arc's area by at most
// 1 - sin(d)/d < d^2/6 with d = 2 pi / 512, and lie within 1 - cos(d/2) of the radius.
const double kAreaShortfall = std::pow(2 * M_PI / 512, 2) / 6;
const double kRadialDeviation = 1 - std::cos(M_PI / 512);

}  // namespace

TEST(Shapes, RayOffsetsStepOneFloatAsNextafterDoes) {
  // The ray origin's offset steps by bits; it must agree with std::nextafter everywhere,
  // across zero, denormals, the largest float and the infinities.
  const float inf = std::numeric_limits<float>::infinity();
  std::vector<float> values = {0.f, -0.f, inf, -inf, FLT_MAX, -FLT_MAX, FLT_MIN, -FLT_MIN,
                               std::numeric_limits<float>::denorm_min(), 1.f, -1.f, 1e-38f};
  std::mt19937 rng(5);
  std::uniform_int_distribution<std::uint32_t> bits;
  for (int i = 0; i < 10000; ++i) values.push_back(std::bit_cast<float>(bits(rng)));
  for (float v : values) {
    if (std::isnan(v)) {
      EXPECT_TRUE(std::isnan(nextFloatUp(v)) && std::isnan(nextFloatDown(v)));
      continue;
    }
    EXPECT_EQ(std::bit_cast<std::uint32_t>(nextFloatUp(v)),
              std::bit_cast<std::uint32_t>(std::nextafter(v, inf)))
        << v;
    EXPECT_EQ(std::bit_cast<std::uint32_t>(nextFloatDown(v)),
              std::bit_cast<std::uint32_t>(std::nextafter(v, -inf)))
        << v;
  }
}

TEST(Shapes, DiskAndCylinderAreasMatchClosedForms) {
  const Scene scene = sceneOf(
      "Shape \"disk\" \"float radius\" 2 \"float innerradius\" 0.5 \"float phimax\" 270\n"
      "Shape \"disk\" \"float radius\" 3 \"float height\" 1\n"
      "Shape \"cylinder\" \"float radius\" 0.5 \"float zmin\" 2 \"float zmax\" -1 "
      "\"float phimax\" 90\n"
      "Shape \"cylinder\"\n");
  const double expected[] = {0.75 * M_PI * (4 - 0.25), M_PI * 9, 0.5 * M_PI * 0.5 * 3,
                             2 * M_PI * 2};
  for (std::size_t i = 0; i < 4; ++i) {
    const double area = meshArea(meshOf(scene, i));
    EXPECT_LE(area, expected[i]) << i;  // chords lie inside the circle
    EXPECT_GE(area, expected[i] * (1 - kAreaShortfall)) << i;
  }
}

TEST(Shapes, RayHitsOnADiskMatchTheClosedForm) {
  // An annulus sector at z = 1, tilted away from the axes by the transform.
  const Scene scene = sceneOf(
      "Rotate 30 1 1 0\nShape \"disk\" \"float radius\" 2 \"float innerradius\" 0.5 "
      "\"float height\" 1 \"float phimax\" 300\n");
  const Transform toWorld = Transform::rotate(30, {1, 1, 0});
  const Accel& accel = *scene.data().accel;
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> uniform(-1, 1);
  int hits = 0, checked = 0;
  for (int i = 0; i < 4000; ++i) {
    // Rays from above the disk to points of its plane.
    const Vec3f target{2.2f * uniform(rng), 2.2f * uniform(rng), 1};
    const Vec3f origin{0.3f * uniform(rng), 0.3f * uniform(rng), 5};
    const float r = std::hypot(target.x, target.y);
    float phi = std::atan2(target.y, target.x);
    if (phi < 0) phi += 2 * kPi;
    const float phiMax = 300 * kPi / 180;
    // Points within the chords' deviation (or a rounding) of the rim may go either way.
    const float rimBand = float(2 * kRadialDeviation) + 1e-5f;
    if (std::fabs(r - 2) < 2 * rimBand || std::fabs(r - 0.5f) < rimBand ||
        std::fabs(phi - phiMax) < 1e-4f || phi < 1e-4f)
      continue;
    const bool inside = r > 0.5f && r < 2 && phi < phiMax;
    const Vec3f o = toWorld.point(origin), d = normalize(toWorld.vector(target - origin));
    RayHit hit;
    const bool found = accel.intersect(o, d, 100, &hit);
    ++checked;
    ASSERT_EQ(found, inside) << "r " << r << " phi " << phi;
    if (!found) continue;
    ++hits;
    EXPECT_NEAR(hit.t, length(target - origin), 1e-4f);
    const SurfaceInteraction si = accel.interaction(hit, o, d);
    const Vec3f n = toWorld.normal({0, 0, 1});
    EXPECT_NEAR(dot(si.n, n), 1, 1e-5f);  // pbrt-v4's disk faces +z
    EXPECT_NEAR(si.uv.x, phi / phiMax, 2e-3f);
    EXPECT_NEAR(si.uv.y, (2 - r) / 1.5f, 1e-3f);
  }
  EXPECT_GT(hits, 1000);
  EXPECT_GT(checked, 3500);
}

TEST(Shapes, RayHitsOnACylinderMatchTheClosedForm) {
  const Scene scene =
      sceneOf("Shape \"cylinder\" \"float radius\" 1.5 \"float zmin\" -1 \"float zmax\" 2\n");
  const Accel& accel = *scene.data().accel;
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> uniform(0, 1);
  for (int i = 0; i < 2000; ++i) {
    // Horizontal rays from outside, passing the axis within half the radius.
    const float angle = 2 * kPi * uniform(rng), b = 0.75f * (2 * uniform(rng) - 1);
    const float z = -1 + 3 * uniform(rng);
    if (z < -0.999f || z > 1.999f) continue;
    const Vec3f d{-std::cos(angle), -std::sin(angle), 0};
    const Vec3f side{-d.y, d.x, 0};
    const Vec3f o = Vec3f{5 * std::cos(angle), 5 * std::sin(angle), z} + side * b;
    RayHit hit;
    ASSERT_TRUE(accel.intersect(o, d, 100, &hit));
    // Closed form: |o + t d|^2 = r^2 in xy, nearest root t = 5 - sqrt(r^2 - b^2).
    const float tExact = 5 - std::sqrt(1.5f * 1.5f - b * b);
    // The chords lie up to r * kRadialDeviation inside; |cos| of incidence is at least 0.866.
    EXPECT_NEAR(hit.t, tExact, 1.5 * kRadialDeviation / 0.866 + 1e-5);
    const SurfaceInteraction si = accel.interaction(hit, o, d);
    const Vec3f radial = normalize(Vec3f{si.p.x, si.p.y, 0});
    EXPECT_GT(dot(si.n, radial), 0.999f);  // outward
    EXPECT_GT(dot(si.ns, radial), 0.99999f);
    EXPECT_NEAR(si.uv.y, (z + 1) / 3, 1e-4f);
  }
}

TEST(Shapes, ReverseOrientationFlipsDiskAndCylinderNormals) {
  const Scene scene = sceneOf(
      "ReverseOrientation\nShape \"disk\"\nShape \"cylinder\"\n"
      "AttributeBegin\nScale 1 1 -1\nShape \"disk\"\nAttributeEnd\n");
  const auto& shapes = scene.data().shapes;
  const Vec3f o{0.2f, 0.1f, 0}, d{0, 0, 1};
  SurfaceInteraction disk = shapes[0].interaction(0, 0.3f, 0.3f, o, d, 0);
  EXPECT_NEAR(disk.n.z, -1, 1e-6f);
  SurfaceInteraction cylinder = shapes[1].interaction(0, 0.3f, 0.3f, o, d, 0);
  const Vec3f radial = normalize(Vec3f{cylinder.p.x, cylinder.p.y, 0});
  EXPECT_LT(dot(cylinder.n, radial), -0.999f);
  EXPECT_LT(dot(cylinder.ns, radial), -0.999f);
  // A mirroring transform keeps the normal on the transformed +z side (pbrt-v4's
  // transformSwapsHandedness), and ReverseOrientation flips it from there.
  SurfaceInteraction mirrored = shapes[2].interaction(0, 0.3f, 0.3f, o, d, 0);
  EXPECT_NEAR(mirrored.n.z, 1, 1e-6f);
}

TEST(Shapes, VertexNormalsAreReversedAndKeptUnnormalizedAsInPbrtV4) {
  // pbrt-v4's TriangleMesh transforms "N" without normalizing it (interpolation weighs vertex
  // normals by their lengths) and negates it under ReverseOrientation.
  const std::string tri =
      "Shape \"trianglemesh\" \"point3 P\" [0 0 0  1 0 0  0 1 0] \"normal N\" [0 0 2  0 0 1  0 0 "
      "1]\n";
  const Scene scene =
      sceneOf(tri + "AttributeBegin\nReverseOrientation\n" + tri + "AttributeEnd\n");
  EXPECT_EQ(meshOf(scene, 0).n[0], Vec3f(0, 0, 2));
  EXPECT_EQ(meshOf(scene, 1).n[0], Vec3f(0, 0, -2));
  // The shading normal at a point: the normalized interpolation, here toward vertex 0's side.
  const SurfaceInteraction si = scene.data().shapes[1].interaction(0, 0.25f, 0.25f, {}, {}, 0);
  EXPECT_NEAR(si.ns.z, -1, 1e-6f);
  EXPECT_NEAR(si.n.z, -1, 1e-6f);  // the geometric normal follows the shading normal's side
}

TEST(Shapes, DiskLightPowerAndIrradianceMatchClosedForms) {
  // A disk of radius 1, facing down (ReverseOrientation) at height 2, L = 3.
  const std::string light =
      "AttributeBegin\nAreaLightSource \"diffuse\" \"rgb L\" [3 3 3]\nTranslate 0 0 2\n"
      "ReverseOrientation\nShape \"disk\"\nAttributeEnd\n";
  {
    const Scene scene = sceneOf(light);
    double phi = 0;
    for (const auto& l : scene.data().lights) phi += l->phi();
    const double expected = M_PI * M_PI * 3;  // pi * area * L
    EXPECT_LE(phi, expected * (1 + 1e-6));
    EXPECT_GE(phi, expected * (1 - kAreaShortfall - 1e-6));
  }
  // A narrow camera looks down at the origin of a diffuse plane (albedo 0.5), direct light only.
  const std::string scene =
      "LookAt 0.3 0 1  0 0 0  0 0 1\nCamera \"perspective\" \"float fov\" 0.5\n"
      "Film \"rgb\" \"integer xresolution\" 8 \"integer yresolution\" 8\n"
      "Sampler \"independent\" \"integer pixelsamples\" 64\nPixelFilter \"box\"\n"
      "Integrator \"path\" \"integer maxdepth\" 1\nWorldBegin\n" +
      light +
      "Material \"diffuse\" \"rgb reflectance\" [0.5 0.5 0.5]\n"
      "Shape \"trianglemesh\" \"integer indices\" [0 1 2 0 2 3]\n"
      "  \"point3 P\" [-10 -10 0  10 -10 0  10 10 0  -10 10 0]\n";
  RenderOptions options;
  options.quiet = true;
  Scene s = Scene::fromString(scene, "disk.pbrt");
  const test::SampleMoments m = test::channelMoments(render(s, options), 1);
  // On-axis irradiance of a disk: E = pi L r^2 / (h^2 + r^2); radiance = albedo/pi * E.
  const double expected = 0.5 / M_PI * (M_PI * 3 * 1 / (4 + 1));
  // 4 standard errors, plus 0.2% for the pixels' footprint around the point.
  EXPECT_NEAR(m.mean, expected, 4 * m.standardError + 2e-3 * expected);
}

TEST(Shapes, QuadricParametersAreChecked) {
  EXPECT_EQ(errorOf("Shape \"disk\" \"float radius\" 1 \"float innerradius\" 2\n"),
            "t.pbrt:3:14: Shape \"disk\": needs 0 <= innerradius < radius");
  EXPECT_EQ(errorOf("Shape \"cylinder\" \"float zmin\" 1 \"float zmax\" 1\n"),
            "t.pbrt:3:1: Shape \"cylinder\": needs zmin != zmax");
  EXPECT_EQ(errorOf("Shape \"cylinder\" \"float phimax\" -5\n"),
            "t.pbrt:3:18: Shape \"cylinder\": phimax must be > 0");
  EXPECT_EQ(errorOf("Shape \"disk\" \"float height\" 1 \"float zmin\" 0\n"),
            "t.pbrt:3:31: unsupported parameter \"float zmin\" for Shape \"disk\"; supported: "
            "radius, innerradius, height, phimax, alpha");
}

namespace {

// A regular icosahedron (12 vertices of valence 5), faces wound outward.
std::string icosahedron(int levels) {
  const double g = (1 + std::sqrt(5.0)) / 2;
  const double v[12][3] = {{-1, g, 0}, {1, g, 0}, {-1, -g, 0}, {1, -g, 0},
                           {0, -1, g}, {0, 1, g}, {0, -1, -g}, {0, 1, -g},
                           {g, 0, -1}, {g, 0, 1}, {-g, 0, -1}, {-g, 0, 1}};
  const int f[20][3] = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                        {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                        {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                        {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  std::string s =
      "Shape \"loopsubdiv\" \"integer levels\" " + std::to_string(levels) + " \"point3 P\" [";
  for (const auto& p : v)
    s += std::to_string(p[0]) + " " + std::to_string(p[1]) + " " + std::to_string(p[2]) + " ";
  s += "] \"integer indices\" [";
  for (const auto& t : f)
    s += std::to_string(t[0]) + " " + std::to_string(t[1]) + " " + std::to_string(t[2]) + " ";
  return s + "]\n";
}

const std::string kTetrahedron =
    " \"point3 P\" [1 1 1  1 -1 -1  -1 1 -1  -1 -1 1] \"integer indices\" [0 1 2  0 3 1  0 2 3  "
    "1 3 2]\n";

Vec3d faceNormal(const TriangleMesh& m, std::uint32_t t) {
  const Vec3d a(m.p[m.indices[3 * t]]), b(m.p[m.indices[3 * t + 1]]), c(m.p[m.indices[3 * t + 2]]);
  return cross(b - a, c - a);
}

double enclosedVolume(const TriangleMesh& m) {
  double v = 0;
  for (std::uint32_t t = 0; t < m.triangleCount(); ++t) {
    const Vec3d a(m.p[m.indices[3 * t]]), b(m.p[m.indices[3 * t + 1]]),
        c(m.p[m.indices[3 * t + 2]]);
    v += dot(a, cross(b, c)) / 6;
  }
  return v;
}

}  // namespace

TEST(LoopSubdivision, LimitPositionsStayFixedUnderFurtherSubdivision) {
  // A vertex's limit position is a point of the limit surface, so subdividing once more and
  // projecting again lands every vertex of the coarser mesh on the same point (each keeps its
  // index across levels). This holds only with pbrt-v4's limit weights matching its even rule.
  for (const std::string& text :
       {icosahedron(0), "Shape \"loopsubdiv\" \"integer levels\" 0" + kTetrahedron}) {
    std::vector<TriangleMesh> levels;
    for (int l = 0; l <= 4; ++l) {
      std::string t = text;
      t.replace(t.find("levels\" ") + 8, 1, std::to_string(l));
      levels.push_back(meshOf(sceneOf(t)));
    }
    for (int l = 0; l < 4; ++l) {
      ASSERT_EQ(levels[l + 1].triangleCount(), 4 * levels[l].triangleCount());
      for (std::size_t i = 0; i < levels[l].p.size(); ++i)
        EXPECT_NEAR(length(levels[l + 1].p[i] - levels[l].p[i]), 0, 2e-6) << l << " " << i;
    }
    // The meshes converge to the limit surface: past the first level, each level's volume
    // error shrinks about 4x.
    const double limit = enclosedVolume(levels[4]);
    for (int l = 1; l < 3; ++l) {
      const double e0 = std::fabs(enclosedVolume(levels[l]) - limit),
                   e1 = std::fabs(enclosedVolume(levels[l + 1]) - limit);
      EXPECT_LT(e1, e0 / 3) << l;
    }
  }
}

TEST(LoopSubdivision, LimitNormalsAreNormalToTheSurfaceOpposingTheWinding) {
  const TriangleMesh m = meshOf(sceneOf(icosahedron(3)));
  std::vector<Vec3d> around(m.p.size());
  for (std::uint32_t t = 0; t < m.triangleCount(); ++t)
    for (int k = 0; k < 3; ++k) around[m.indices[3 * t + k]] += faceNormal(m, t);
  for (std::size_t i = 0; i < m.p.size(); ++i) {
    // pbrt-v4's tangents S x T point against the faces' winding normal.
    EXPECT_LT(dot(normalize(Vec3d(m.n[i])), normalize(around[i])), -0.999) << i;
  }
}

TEST(LoopSubdivision, BoundaryRulesOfATriangle) {
  // Levels 0: each corner of a lone triangle goes to 3/5 of itself plus 1/5 of each neighbour.
  const std::string tri = " \"point3 P\" [0 0 0  5 0 0  0 5 0]\n";
  const TriangleMesh m0 = meshOf(sceneOf("Shape \"loopsubdiv\" \"integer levels\" 0" + tri));
  const Vec3f expected[3] = {{1, 1, 0}, {3, 1, 0}, {1, 3, 0}};
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(length(m0.p[i] - expected[i]), 0, 1e-5f) << i;
    EXPECT_NEAR(normalize(m0.n[i]).z, -1, 1e-6f) << i;  // against the +z winding normal
  }
  // Level 1: corners 3/4 v + 1/8 of each neighbour, edge points at midpoints, then the limit.
  const TriangleMesh m1 = meshOf(sceneOf("Shape \"loopsubdiv\" \"integer levels\" 1" + tri));
  ASSERT_EQ(m1.p.size(), 6u);
  // Corner 0 at (5/8, 5/8); its ring is the midpoints (2.5, 0) and (0, 2.5).
  EXPECT_NEAR(length(m1.p[0] - Vec3f{0.6f * 0.625f + 0.5f, 0.6f * 0.625f + 0.5f, 0}), 0, 1e-5f);
  for (std::size_t i = 0; i < m1.n.size(); ++i) EXPECT_NEAR(normalize(m1.n[i]).z, -1, 1e-6f);
}

TEST(LoopSubdivision, ErrorsNameTheFaultAndItsLine) {
  EXPECT_EQ(errorOf("Shape \"loopsubdiv\" \"point3 P\" [0 0 0 1 0 0 0 1 0 0 0 1 1 1 1] "
                    "\"integer indices\" [0 1 2  1 0 3  0 1 4]\n"),
            "t.pbrt:3:1: loopsubdiv: edge 0-1 is shared by three or more triangles (the mesh "
            "must be a manifold)");
  EXPECT_EQ(errorOf("Shape \"loopsubdiv\" \"point3 P\" [0 0 0 1 0 0 0 1 0 0 0 1] "
                    "\"integer indices\" [0 1 2  0 1 3]\n"),
            "t.pbrt:3:1: loopsubdiv: triangles 0 and 1 run edge 0-1 the same way (their "
            "orientations disagree)");
  EXPECT_EQ(errorOf("Shape \"loopsubdiv\" \"point3 P\" [0 0 0 1 0 0 0 1 0 -1 0 0 0 -1 0] "
                    "\"integer indices\" [0 1 2  0 3 4]\n"),
            "t.pbrt:3:1: loopsubdiv: vertex 0 joins separate fans of triangles (the mesh must be "
            "a manifold)");
  EXPECT_EQ(errorOf("Shape \"loopsubdiv\" \"integer levels\" -1" + kTetrahedron),
            "t.pbrt:3:20: Shape \"loopsubdiv\": levels must be >= 0");
  EXPECT_EQ(errorOf("Shape \"loopsubdiv\" \"integer levels\" 1000" + kTetrahedron),
            "t.pbrt:3:20: Shape \"loopsubdiv\": levels 1000 would make more than 2147483647 "
            "triangles (32-bit indices)");
  EXPECT_EQ(errorOf("Shape \"loopsubdiv\" \"point3 P\" [0 0 0 1 0 0 0 1 0] "
                    "\"integer indices\" [0 1 3]\n"),
            "t.pbrt:3:51: Shape \"loopsubdiv\": vertex index 3 is out of range (3 vertices)");
}
