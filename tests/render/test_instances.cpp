// ObjectBegin/ObjectInstance as Embree instances: hits, images and errors against the same scene
// with every instance spelled out as a copy of its shapes (which molten traces as world-space
// geometry), and against closed forms where a copy cannot say it (a sphere seen through a
// non-uniform scale).

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "molten/image/image.h"
#include "molten/render/renderer.h"
#include "scene_from_text.h"

using namespace molten::render;
using molten::diffImages;
using molten::Image;
using molten::Vec3f;
using molten::render::test::loadError;
using molten::render::test::sceneFrom;

namespace {

// An object definition's lines and where its instances go, to be written either as
// ObjectBegin/ObjectInstance or as copies of those lines under each instance's transformation.
struct Object {
  std::string name;
  std::string placement;  // the transformation in force at ObjectBegin (inside an Attribute)
  std::string body;       // its shapes and materials
  std::vector<std::string> instances;  // the transformation of each ObjectInstance
};

std::string instanced(const std::vector<Object>& objects) {
  std::string s;
  for (const Object& o : objects)
    s += "AttributeBegin\n" + o.placement + "ObjectBegin \"" + o.name + "\"\n" + o.body +
         "ObjectEnd\nAttributeEnd\n";
  for (const Object& o : objects)
    for (const std::string& t : o.instances)
      s += "AttributeBegin\n" + t + "ObjectInstance \"" + o.name + "\"\nAttributeEnd\n";
  return s;
}

std::string spelledOut(const std::vector<Object>& objects) {
  std::string s;
  for (const Object& o : objects)
    for (const std::string& t : o.instances)
      s += "AttributeBegin\n" + t + o.placement + o.body + "AttributeEnd\n";
  return s;
}

// A box [-h, h]^3 as 12 triangles without normals.
std::string box(float h) {
  std::string p;
  for (int i = 0; i < 8; ++i)
    p += std::to_string(i & 1 ? h : -h) + " " + std::to_string(i & 2 ? h : -h) + " " +
         std::to_string(i & 4 ? h : -h) + "  ";
  return "Shape \"trianglemesh\" \"point3 P\" [" + p +
         "] \"integer indices\" [0 2 1 1 2 3  4 5 6 5 7 6  0 1 4 1 5 4  2 6 3 3 6 7  0 4 2 2 4 6"
         "  1 3 5 3 7 5]\n";
}

// Two objects of several shapes and materials: a red box under a sphere (glass, or diffuse),
// defined inside a transformation (which pbrt-v4 keeps as part of the object), and a checkered
// quad with uv and tilted shading normals beside a rough metal one; instances rotated,
// uniformly and non-uniformly scaled and mirrored.
std::vector<Object> props(bool glass = true) {
  return {
      {"prop", "Translate 0 0.25 0\n",
       "Material \"diffuse\" \"rgb reflectance\" [0.8 0.3 0.2]\n" + box(0.25f) +
           (glass ? "Material \"dielectric\" \"float eta\" 1.5\n"
                  : "Material \"diffuse\" \"rgb reflectance\" [0.3 0.7 0.3]\n") +
           "Translate 0 0.5 0\nShape \"sphere\" \"float radius\" 0.25\n",
       {"Translate -0.9 0 0\n", "Translate 0.7 0 0.2\nRotate 35 0 1 0\nScale 1.3 1.3 1.3\n",
        "Translate 0 0 1.4\nRotate -60 0 1 0\nScale 0.8 0.8 0.8\n"}},
      {"panel", "",
       "NamedMaterial \"checks\"\n"
       "Shape \"trianglemesh\" \"point3 P\" [-0.5 0 0  0.5 0 0  0.5 1 0  -0.5 1 0]\n"
       "  \"integer indices\" [0 1 2 0 2 3] \"point2 uv\" [0 0 1 0 1 1 0 1]\n"
       "  \"normal N\" [-0.3 0 -1  0.3 0 -1  0.3 0.2 -1  -0.3 0.2 -1]\n"
       "Material \"conductor\" \"rgb reflectance\" [0.9 0.8 0.5] \"float roughness\" 0.2\n"
       "Shape \"trianglemesh\" \"point3 P\" [-0.5 0 0.01  -0.5 1 0.01  0.5 1 0.01  0.5 0 0.01]\n"
       "  \"integer indices\" [0 1 2 0 2 3]\n",
       {"Translate -0.2 0 2.2\nRotate 20 0 1 0\nScale 2 1.2 0.5\n",
        "Translate 1.6 0 1.2\nRotate -40 0 1 0\nScale -1 0.9 1\n"}},
  };
}

// A floor, a square light above that the instances shadow, and an emitting sphere behind them
// that the camera sees through the glass spheres.
std::string world(const std::string& shapes) {
  return "LookAt 0 1.6 -4  0.2 0.5 0.8  0 1 0\nCamera \"perspective\" \"float fov\" 45\n"
         "Film \"rgb\" \"integer xresolution\" 48 \"integer yresolution\" 48\n"
         "Sampler \"zsobol\" \"integer pixelsamples\" 16\n"
         "WorldBegin\n"
         "Texture \"checkerboard\" \"spectrum\" \"checkerboard\" \"float uscale\" 4 \"float "
         "vscale\" 4 \"rgb tex1\" [0.9 0.9 0.9] \"rgb tex2\" [0.1 0.1 0.5]\n"
         "MakeNamedMaterial \"checks\" \"string type\" \"diffuse\" \"texture reflectance\" "
         "\"checkerboard\"\n"
         "Texture \"ripple\" \"float\" \"bilerp\" \"float v00\" 0 \"float v01\" 0.05 "
         "\"float v10\" 0.1 \"float v11\" 0.02\n"
         "AttributeBegin\n"
         "  AreaLightSource \"diffuse\" \"rgb L\" [1 1 1] \"float scale\" 6\n"
         "  Shape \"trianglemesh\" \"integer indices\" [0 1 2 0 2 3]\n"
         "    \"point3 P\" [-1 3 -1  1 3 -1  1 3 1  -1 3 1]\n"
         "AttributeEnd\n"
         "AttributeBegin\n"
         "  AreaLightSource \"diffuse\" \"rgb L\" [1 0.6 0.3] \"float scale\" 4\n"
         "  Translate -0.4 0.8 3.5\n  Shape \"sphere\" \"float radius\" 0.4\n"
         "AttributeEnd\n"
         "Material \"diffuse\" \"rgb reflectance\" [0.5 0.5 0.5]\n"
         "Shape \"trianglemesh\" \"integer indices\" [0 1 2 0 2 3]\n"
         "  \"point3 P\" [-10 0 -10  10 0 -10  10 0 10  -10 0 10]\n" +
         shapes;
}

Image renderOf(const std::string& text, std::uint64_t seed) {
  RenderOptions options;
  options.seed = seed;
  options.quiet = true;
  return render(Scene::fromString(text, "test.pbrt"), options);
}

float maxDifference(const Vec3f& a, const Vec3f& b) {
  return std::max({std::fabs(a.x - b.x), std::fabs(a.y - b.y), std::fabs(a.z - b.z)});
}

}  // namespace

// Every ray hits an instance where it hits the spelled-out copy: distance, point, both normals,
// uv and the material there agree to float round-off (the instance intersects an object-space
// ray; the copy's vertices were transformed once).
TEST(Instances, HitsAgreeWithSpelledOutCopies) {
  const auto a = sceneFrom(world(instanced(props())));
  const auto b = sceneFrom(world(spelledOut(props())));
  ASSERT_EQ(a->instances.size(), 5u);
  ASSERT_EQ(a->objects.size(), 2u);
  ASSERT_EQ(b->instances.size(), 0u);
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> uniform(-1, 1);
  int instanceHits = 0, disagreements = 0;
  const int rays = 20000;
  for (int i = 0; i < rays; ++i) {
    const Vec3f o{3 * uniform(rng), 1.5f + 1.4f * uniform(rng), -3 + uniform(rng)};
    const Vec3f target{1.5f * uniform(rng), 0.6f + 0.6f * uniform(rng), 1 + 1.3f * uniform(rng)};
    const Vec3f d = normalize(target - o);
    RayHit ha, hb;
    const bool fa = a->accel->intersect(o, d, 100, &ha), fb = b->accel->intersect(o, d, 100, &hb);
    if (!fa || !fb) {
      disagreements += fa != fb;
      continue;
    }
    if (ha.instance == kNoInstance) continue;  // the floor and lights are the same shapes
    ++instanceHits;
    const SurfaceInteraction sa = a->accel->interaction(ha, o, d);
    const SurfaceInteraction sb = b->accel->interaction(hb, o, d);
    const Material* ma = a->accel->shape(ha).material;
    const Material* mb = b->accel->shape(hb).material;
    const MaterialContext ctx{sa.uv, sa.p, -d};
    const Bxdf ba = ma->bxdf(ctx), bb = mb->bxdf({sb.uv, sb.p, -d});
    const bool sameMaterial = ba.index() == bb.index() &&
                              (!std::holds_alternative<DiffuseBxdf>(ba) ||
                               std::get<DiffuseBxdf>(ba).R == std::get<DiffuseBxdf>(bb).R);
    // A ray through an edge may take either face; anything else must agree. A sphere's uv is
    // not compared: in an instance it follows the object's axes, as pbrt-v4's does, while a
    // world-space sphere's ignores its rotation.
    const bool mesh = std::holds_alternative<TriangleMesh>(a->accel->shape(ha).geometry);
    const bool agree = std::fabs(ha.t - hb.t) < 1e-5f * hb.t &&
                       maxDifference(sa.p, sb.p) < 1e-5f && dot(sa.n, sb.n) > 0.99999f &&
                       dot(sa.ns, sb.ns) > 0.99999f &&
                       (!mesh || std::fabs(sa.uv.x - sb.uv.x) + std::fabs(sa.uv.y - sb.uv.y) < 1e-4f) &&
                       sameMaterial;
    disagreements += !agree;
    // Along the normal, where rays spawned at a hit are offset by its rounding bound, that
    // bound covers the distance between the two points.
    if (!agree) continue;
    EXPECT_LE(std::fabs(dot(sa.p - sb.p, sa.n)), dot(abs(sa.n), sa.pError + sb.pError)) << i;
  }
  EXPECT_GT(instanceHits, 5000);
  EXPECT_LE(disagreements, rays / 2000) << "of " << instanceHits << " instance hits";
}

// The same sample values give the same paths unless round-off changes one of their discrete
// decisions, so the images of the instances and of their copies differ in few paths: their mean
// squared difference over that of two seeds estimates the fraction of paths that went
// differently. A wrong normal, uv or material changes most paths that meet an instance and gives
// a ratio near 1 (or above).
double divergence(const std::vector<Object>& objects, const std::vector<Object>& copies) {
  const Image a = renderOf(world(instanced(objects)), 1);
  const Image b = renderOf(world(spelledOut(copies)), 1);
  const double noise = diffImages(b, renderOf(world(spelledOut(copies)), 2)).mse;
  EXPECT_GT(noise, 0);
  double meanA = 0, meanB = 0;
  for (std::size_t i = 0; i < a.pixels.size(); ++i) {
    meanA += a.pixels[i];
    meanB += b.pixels[i];
  }
  EXPECT_GT(meanB, 0.05 * double(a.pixels.size()));
  EXPECT_NEAR(meanA / meanB, 1, 0.005);
  return diffImages(a, b).mse / noise;
}

// Without refraction the paths stay the same: the images agree to float round-off.
TEST(Instances, RenderTheSameImageAsSpelledOutCopies) {
  EXPECT_LT(divergence(props(false), props(false)), 1e-6);
}

// A bump-mapped quad (a smooth displacement: a discontinuous one would turn round-off into
// other normals): its partial derivatives must be carried from the object's space to the
// world's as the hit is, or rotated and scaled instances shade as if unrotated.
TEST(Instances, BumpMappedInstancesShadeAsSpelledOutCopies) {
  const std::vector<Object> bumpy = {
      {"bumpy", "",
       "Material \"diffuse\" \"rgb reflectance\" [0.7 0.7 0.7] \"texture displacement\" "
       "\"ripple\"\n"
       "Shape \"trianglemesh\" \"point3 P\" [-0.5 0 0  0.5 0 0  0.5 1 0  -0.5 1 0]\n"
       "  \"integer indices\" [0 1 2 0 2 3] \"point2 uv\" [0 0 1 0 1 1 0 1]\n",
       {"Translate -0.6 0 1\nRotate 50 0 1 0\nScale 1.3 1.3 1.3\n",
        "Translate 0.9 0 1.5\nRotate -70 1 1 0\n"}}};
  EXPECT_LT(divergence(bumpy, bumpy), 1e-6);
}

// Chains of refractions in the glass spheres amplify round-off until some paths take other ways
// (about 3-10 % here): the instances' image may differ from the copies' as much as the copies'
// own image does when they are moved by a few ulps (3e-7), whose divergence is measured too.
TEST(Instances, RenderThroughGlassAsSpelledOutCopiesDo) {
  std::vector<Object> nudged = props();
  for (Object& o : nudged)
    for (std::string& t : o.instances) t = "Translate 0.0000003 0.0000002 0\n" + t;
  const double roundOff = divergence(props(), nudged);
  EXPECT_GT(roundOff, 1e-3);
  EXPECT_LT(divergence(props(), props()), 2 * roundOff);
}

// A sphere in an instance with a non-uniform scale is an ellipsoid, as in pbrt-v4 (its
// transformation is applied to the ray, not to the sphere): hits lie on it with the implicit
// surface's normal, and a ray spawned from a hit does not hit the same surface again.
TEST(Instances, SphereUnderNonUniformScaleIsAnEllipsoid) {
  const auto scene = sceneFrom(
      "Camera \"perspective\"\nWorldBegin\nObjectBegin \"ball\"\nShape \"sphere\"\nObjectEnd\n"
      "Translate 1 2 3\nScale 1 2 3\nObjectInstance \"ball\"\n");
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> uniform(-1, 1);
  const Vec3f c{1, 2, 3};
  int hits = 0;
  for (int i = 0; i < 2000; ++i) {
    const Vec3f o = c + Vec3f{8 * uniform(rng), 8 * uniform(rng), -10};
    // Toward a point of the ellipsoid's cross-section x^2 + y^2/4 < 1 at its centre.
    const Vec3f d = normalize(c + Vec3f{0.6f * uniform(rng), 1.2f * uniform(rng), 0} - o);
    RayHit hit;
    ASSERT_TRUE(scene->accel->intersect(o, d, 100, &hit));
    ++hits;
    const SurfaceInteraction si = scene->accel->interaction(hit, o, d);
    const Vec3f q = si.p - c;
    EXPECT_NEAR(q.x * q.x + q.y * q.y / 4 + q.z * q.z / 9, 1, 1e-5f);
    const Vec3f gradient = normalize(Vec3f{q.x, q.y / 4, q.z / 9});
    EXPECT_GT(dot(si.n, gradient), 0.99999f);
    // Outward from the hit: nothing; inward: the far side, not the same point.
    RayHit again;
    EXPECT_FALSE(scene->accel->intersect(si.spawnOrigin(si.n), si.n, 100, &again));
    ASSERT_TRUE(scene->accel->intersect(si.spawnOrigin(d), d, 100, &again));
    EXPECT_GT(again.t, 1e-3f);
  }
  EXPECT_EQ(hits, 2000);
}

// pbrt-v4 resolves instance names after the last line: an instance may precede its object.
// An object's geometry is stored once (triangles) however often it is shown.
TEST(Instances, MayPrecedeTheirObjectAndAreStoredOnce) {
  const std::string tri = "Shape \"trianglemesh\" \"point3 P\" [0 0 0  1 0 0  0 1 0]\n";
  Scene scene = Scene::fromString(
      "Camera \"perspective\"\nWorldBegin\nObjectInstance \"tri\"\n"
      "AttributeBegin\nTranslate 0 0 5\nObjectInstance \"tri\"\nAttributeEnd\n"
      "ObjectBegin \"tri\"\n" + tri + tri + "ObjectEnd\n"
      "ObjectBegin \"empty\"\nObjectEnd\nObjectInstance \"empty\"\n",
      "t.pbrt");
  const SceneData& data = scene.data();
  EXPECT_TRUE(data.shapes.empty());
  ASSERT_EQ(data.instances.size(), 3u);
  EXPECT_EQ(data.instances[1].worldFromObject.point({0, 0, 0}), Vec3f(0, 0, 5));
  const SceneSummary summary = scene.summary();
  EXPECT_EQ(summary.triangles, 2u);
  EXPECT_EQ(summary.instances, 3u);
  EXPECT_EQ(summary.instancedTriangles, 4u);
  RayHit hit;
  ASSERT_TRUE(data.accel->intersect({0.2f, 0.2f, -1}, {0, 0, 1}, 100, &hit));
  EXPECT_EQ(hit.instance, 0u);
  EXPECT_NEAR(hit.t, 1, 1e-6f);
  ASSERT_TRUE(data.accel->intersect({0.2f, 0.2f, 4}, {0, 0, 1}, 100, &hit));
  EXPECT_EQ(hit.instance, 1u);
  EXPECT_NEAR(hit.t, 1, 1e-6f);
}

TEST(Instances, ErrorsNameTheLineAndTheNesting) {
  const std::string head = "Camera \"perspective\"\nWorldBegin\n";
  EXPECT_EQ(loadError(head + "ObjectBegin \"a\"\nObjectEnd\nObjectInstance \"b\"\n"),
            "t.pbrt:5:1: ObjectInstance of an undefined object (got 'b')");
  EXPECT_EQ(loadError(head + "ObjectBegin \"a\"\nObjectInstance \"a\"\nObjectEnd\n"),
            "t.pbrt:4:1: ObjectInstance inside the definition of object \"a\" (ObjectBegin at "
            "t.pbrt:3:1): objects cannot be nested (got 'a')");
  EXPECT_EQ(loadError(head + "ObjectBegin \"a\"\nObjectBegin \"b\"\n"),
            "t.pbrt:4:1: ObjectBegin inside the definition of object \"a\" (ObjectBegin at "
            "t.pbrt:3:1): objects cannot be nested (got 'b')");
  EXPECT_EQ(loadError(head + "ObjectBegin \"a\"\nObjectEnd\nObjectBegin \"a\"\nObjectEnd\n"),
            "t.pbrt:5:1: object defined twice (first at t.pbrt:3:1) (got 'a')");
  EXPECT_EQ(loadError(head + "AttributeBegin\nObjectBegin \"a\"\nAttributeEnd\nObjectEnd\n"),
            "t.pbrt:5:1: 'AttributeEnd' while the ObjectBegin at t.pbrt:4:1 is open "
            "(mismatched nesting)");
  EXPECT_EQ(loadError(head + "ObjectBegin \"a\"\nTransformBegin\nObjectEnd\n"),
            "t.pbrt:5:1: 'ObjectEnd' while the TransformBegin at t.pbrt:4:1 is open "
            "(mismatched nesting)");
  EXPECT_EQ(loadError(head + "ObjectEnd\n"), "t.pbrt:3:1: ObjectEnd without ObjectBegin");
  EXPECT_EQ(loadError(head + "ObjectBegin \"a\"\n"),
            "t.pbrt:3:1: ObjectBegin without a matching ObjectEnd");
  EXPECT_EQ(loadError(head + "ObjectBegin \"a\"\nObjectEnd\nTransform [1 0 0 0  0 1 0 0  0 0 1 "
                             "0.5  0 0 0 1]\nObjectInstance \"a\"\n"),
            "t.pbrt:6:1: ObjectInstance: an instance needs an affine transformation (got 'a')");
}

// pbrt-v4 warns about area lights inside objects and renders their shapes without emission;
// a LightSource there is one light where it is defined.
TEST(Instances, LightsInsideObjectsAreWarnedAboutAsInPbrtV4) {
  std::vector<std::string> warnings;
  SceneLoadOptions options;
  options.warn = [&](const std::string& w) { warnings.push_back(w); };
  Scene scene = Scene::fromString(
      "Camera \"perspective\"\nWorldBegin\nObjectBegin \"lamp\"\n"
      "AreaLightSource \"diffuse\" \"rgb L\" [1 1 1]\nShape \"sphere\"\nShape \"sphere\"\n"
      "LightSource \"point\" \"rgb I\" [1 1 1]\nObjectEnd\n"
      "ObjectInstance \"lamp\"\nTranslate 3 0 0\nObjectInstance \"lamp\"\n",
      "t.pbrt", ".", options);
  ASSERT_EQ(warnings.size(), 2u);
  EXPECT_EQ(warnings[0],
            "t.pbrt:5:1: warning: the AreaLightSource at t.pbrt:4:1 is ignored inside "
            "ObjectBegin/ObjectEnd (object \"lamp\"): shapes inside objects are not lights, as "
            "in pbrt-v4");
  EXPECT_EQ(warnings[1].rfind("t.pbrt:7:1: warning: a LightSource inside ObjectBegin/ObjectEnd "
                              "is one light",
                              0),
            0u);
  EXPECT_EQ(scene.data().lights.size(), 1u);
  RayHit hit;
  ASSERT_TRUE(scene.data().accel->intersect({0, 0, -5}, {0, 0, 1}, 100, &hit));
  EXPECT_EQ(scene.data().areaLight(hit), nullptr);
}
