// Scene parser: pbrt-v4 conventions and error locations.

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>

#include "camera.h"
#include "molten/core/error.h"
#include "molten/image/image.h"
#include "molten/render/scene.h"
#include "scene_data.h"

using namespace molten::render;
using molten::Image;
using molten::Vec3f;
using molten::writeExr;

namespace {

const char* kHeader = "Camera \"perspective\"\nWorldBegin\n";

std::string errorOf(const std::string& text, const SceneLoadOptions& options = {}) {
  try {
    Scene::fromString(text, "t.pbrt", ".", options);
  } catch (const molten::InputError& e) {
    return e.what();
  }
  return "(no error)";
}

const TriangleMesh& meshOf(const Scene& scene, std::size_t i = 0) {
  return std::get<TriangleMesh>(scene.data().shapes.at(i).geometry);
}

std::filesystem::path tempDir(const char* name) {
  auto dir = std::filesystem::temp_directory_path() / (std::string("molten_parser_") + name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir / "sub");
  return dir;
}

void expectNear(const Vec3f& a, const Vec3f& b) {
  EXPECT_NEAR(a.x, b.x, 1e-5f);
  EXPECT_NEAR(a.y, b.y, 1e-5f);
  EXPECT_NEAR(a.z, b.z, 1e-5f);
}

}  // namespace

// The "supported" list of an unknown directive's error is the parser's table: each name in it is
// read as a directive (whatever else it then finds wrong), and the list is sorted.
TEST(Parser, UnsupportedDirectiveListsWhatTheParserReads) {
  const std::string prefix = "t.pbrt:1:1: unsupported directive; supported: ";
  const std::string message = errorOf("Foo\n");
  ASSERT_EQ(message.rfind(prefix, 0), 0u) << message;
  const std::string list = message.substr(prefix.size(), message.find(" (got") - prefix.size());
  std::vector<std::string> names;
  for (std::size_t start = 0; start <= list.size();) {
    const std::size_t comma = std::min(list.find(", ", start), list.size());
    names.push_back(list.substr(start, comma - start));
    start = comma + 2;
  }
  EXPECT_TRUE(std::is_sorted(names.begin(), names.end())) << list;
  for (const char* name : {"Include", "Shape", "TransformEnd", "WorldBegin"})
    EXPECT_NE(std::find(names.begin(), names.end(), name), names.end()) << name << ": " << list;
  for (const std::string& name : names) {
    for (const std::string& text : {name + "\n", std::string(kHeader) + name + "\n"})
      EXPECT_EQ(errorOf(text).find("unsupported directive"), std::string::npos)
          << name << ": " << errorOf(text);
  }
}

TEST(Parser, ErrorsReportFileLineAndColumn) {
  EXPECT_EQ(
      errorOf("WorldBegin\n  Foo 1 2\n").rfind("t.pbrt:2:3: unsupported directive; supported: ", 0),
      0u)
      << errorOf("WorldBegin\n  Foo 1 2\n");
  const std::string unused =
      errorOf(std::string(kHeader) + "Shape \"sphere\" \"float radius\" 1 \"float zmin\" -0.5\n");
  EXPECT_EQ(unused.rfind("t.pbrt:3:33: unsupported parameter \"float zmin\" for Shape \"sphere\"; "
                         "supported: radius",
                         0),
            0u)
      << unused;
  EXPECT_EQ(errorOf(std::string(kHeader) + "Material \"plastic\"\n")
                .rfind("t.pbrt:3:1: unsupported material type", 0),
            0u);
  EXPECT_EQ(errorOf("Translate 1 x 2\n").rfind("t.pbrt:1:13: expected a number (got 'x')", 0), 0u)
      << errorOf("Translate 1 x 2\n");
  EXPECT_EQ(errorOf("WorldBegin\nShape \"sphere\n").rfind("t.pbrt:2:7: unterminated string", 0),
            0u);
  EXPECT_EQ(errorOf("WorldBegin\nAttributeEnd\n").rfind("t.pbrt:2:1: 'AttributeEnd' without", 0),
            0u);
  EXPECT_EQ(errorOf("Shape \"sphere\"\n")
                .rfind("t.pbrt:1:1: 'Shape' is only allowed after WorldBegin", 0),
            0u);
  EXPECT_EQ(errorOf(std::string(kHeader) + "NamedMaterial \"glass\"\n")
                .rfind("t.pbrt:3:15: undefined named material", 0),
            0u);
  EXPECT_NE(errorOf("Camera \"perspective\"\n").find("no WorldBegin"), std::string::npos);
  EXPECT_EQ(errorOf(std::string(kHeader) + "Shape \"sphere\" \"colour c\" [1]\n")
                .rfind("t.pbrt:3:16: unknown parameter type", 0),
            0u);
}

TEST(Parser, LenientTurnsUnsupportedParametersIntoWarnings) {
  std::vector<std::string> warnings;
  SceneLoadOptions options;
  options.lenient = true;
  options.warn = [&](const std::string& w) { warnings.push_back(w); };
  Scene scene = Scene::fromString(std::string(kHeader) + "Shape \"sphere\" \"float zmin\" -0.5\n",
                                  "t.pbrt", ".", options);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_EQ(warnings[0].rfind("t.pbrt:3:16: warning: unsupported parameter \"float zmin\"", 0), 0u)
      << warnings[0];
  // Unsupported types stay errors.
  EXPECT_NE(
      errorOf(std::string(kHeader) + "Shape \"cone\"\n", options).find("unsupported shape type"),
      std::string::npos);
}

TEST(Parser, IncludeResolvesPathsAgainstTheIncludingFile) {
  const auto dir = tempDir("include");
  {
    std::ofstream(dir / "main.pbrt")
        << "Camera \"perspective\"\nWorldBegin\nInclude \"sub/part.pbrt\"\n";
    std::ofstream(dir / "sub" / "part.pbrt")
        << "# a comment\nShape \"plymesh\" \"string filename\" \"quad.ply\"\n";
    std::ofstream(dir / "sub" / "quad.ply")
        << "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
           "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
           "0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n";
  }
  Scene scene = Scene::load(dir / "main.pbrt");
  ASSERT_EQ(scene.data().shapes.size(), 1u);
  EXPECT_EQ(meshOf(scene).triangleCount(), 2u);
  expectNear(meshOf(scene).normal(0), {0, 0, 1});

  std::ofstream(dir / "sub" / "part.pbrt") << "\n  Shape \"cone\"\n";
  try {
    Scene::load(dir / "main.pbrt");
    FAIL() << "expected an error";
  } catch (const molten::InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(
                  (dir / "sub" / "part.pbrt").string() + ":2:3: unsupported shape type", 0),
              0u)
        << e.what();
  }
  std::filesystem::remove_all(dir);
}

TEST(Parser, BinaryPlyMatchesAscii) {
  const auto dir = tempDir("ply");
  {
    std::ofstream out(dir / "tri.ply", std::ios::binary);
    out << "ply\nformat binary_little_endian 1.0\ncomment test\nelement vertex 3\nproperty float "
           "x\n"
           "property float y\nproperty float z\nproperty float u\nproperty float v\n"
           "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
    const float v[] = {0, 0, 0, 0, 0, 2, 0, 0, 1, 0, 0, 3, 0, 0, 1};
    out.write(reinterpret_cast<const char*>(v), sizeof v);
    const unsigned char n = 3;
    const int idx[] = {0, 1, 2};
    out.write(reinterpret_cast<const char*>(&n), 1);
    out.write(reinterpret_cast<const char*>(idx), sizeof idx);
  }
  Scene scene = Scene::fromString(
      std::string(kHeader) + "Shape \"plymesh\" \"string filename\" \"tri.ply\"\n", "t.pbrt", dir);
  const TriangleMesh& mesh = meshOf(scene);
  ASSERT_EQ(mesh.p.size(), 3u);
  expectNear(mesh.p[1], {2, 0, 0});
  expectNear(mesh.p[2], {0, 3, 0});
  ASSERT_EQ(mesh.uv.size(), 3u);
  EXPECT_FLOAT_EQ(mesh.uv[2].y, 1);
  std::filesystem::remove_all(dir);
}

TEST(Parser, TransformsComposeAsInPbrt) {
  Scene scene = Scene::fromString(
      std::string(kHeader) +
          "AttributeBegin\nTranslate 1 0 0\nScale 2 2 2\n"
          "Shape \"trianglemesh\" \"point3 P\" [0 0 0  1 0 0  0 1 0]\nAttributeEnd\n"
          "Transform [1 0 0 0  0 1 0 0  0 0 1 0  5 6 7 1]\n"
          "Shape \"trianglemesh\" \"point3 P\" [0 0 0  1 0 0  0 1 0]\n"
          "Identity\nRotate 90 0 0 1\nShape \"trianglemesh\" \"point3 P\" [0 0 0  1 0 0  0 1 0]\n",
      "t.pbrt");
  expectNear(meshOf(scene, 0).p[1], {3, 0, 0});
  expectNear(meshOf(scene, 0).p[2], {1, 2, 0});
  expectNear(meshOf(scene, 1).p[0], {5, 6, 7});
  expectNear(meshOf(scene, 2).p[1], {0, 1, 0});
}

TEST(Parser, OrientationFollowsReverseOrientationAndHandedness) {
  const std::string tri = "Shape \"trianglemesh\" \"point3 P\" [0 0 0  1 0 0  0 1 0]\n";
  Scene scene = Scene::fromString(
      std::string(kHeader) + tri + "AttributeBegin\nReverseOrientation\n" + tri + "AttributeEnd\n" +
          "AttributeBegin\nScale 1 1 -1\n" + tri + "AttributeEnd\n" +
          "AttributeBegin\nReverseOrientation\nScale 1 1 -1\n" + tri + "AttributeEnd\n",
      "t.pbrt");
  expectNear(meshOf(scene, 0).normal(0), {0, 0, 1});
  expectNear(meshOf(scene, 1).normal(0), {0, 0, -1});
  // A mirror maps the object-space normal +z to -z (pbrt flips the world-space cross product).
  expectNear(meshOf(scene, 2).normal(0), {0, 0, -1});
  expectNear(meshOf(scene, 3).normal(0), {0, 0, 1});
}

TEST(Parser, SpheresNeedUniformScale) {
  EXPECT_NE(errorOf(std::string(kHeader) + "Scale 1 2 1\nShape \"sphere\"\n")
                .find("t.pbrt:4:1: sphere: only rotations"),
            std::string::npos);
  Scene scene = Scene::fromString(std::string(kHeader) +
                                      "Translate 0 1 0\nScale 3 3 3\nAttribute \"shape\" \"float "
                                      "radius\" 2\nShape \"sphere\"\n",
                                  "t.pbrt");
  const auto& s = std::get<Sphere>(scene.data().shapes[0].geometry);
  EXPECT_FLOAT_EQ(s.radius, 6);
  expectNear(s.center, {0, 1, 0});
}

TEST(Parser, CameraFollowsPbrtConventions) {
  // Looking down +x with +y up, pbrt's left-handed camera has +x_camera = up x dir = -z_world:
  // the right edge of the image sees -z. Raster y grows downward. fov spans the shorter axis.
  Scene scene = Scene::fromString(
      "LookAt 0 0 0  1 0 0  0 1 0\nCamera \"perspective\" \"float fov\" 90\nWorldBegin\n",
      "t.pbrt");
  const PerspectiveCamera camera(scene.data().camera, 200, 100);
  Vec3f o, d;
  camera.generateRay({200, 50}, {0.5f, 0.5f}, &o, &d);
  EXPECT_NEAR(d.z / d.x, -2, 1e-5);  // right edge: screen x = aspect 2, tan(45 deg) = 1
  camera.generateRay({100, 0}, {0.5f, 0.5f}, &o, &d);
  EXPECT_NEAR(d.y / d.x, 1, 1e-5);  // top edge of the shorter (vertical) axis
  camera.generateRay({0, 100}, {0.5f, 0.5f}, &o, &d);
  EXPECT_GT(d.z, 0);  // bottom-left sees +z and down
  EXPECT_LT(d.y, 0);
}

TEST(Parser, MaterialsTexturesAndNamedMaterials) {
  Scene scene = Scene::fromString(
      std::string(kHeader) +
          "Texture \"checks\" \"spectrum\" \"checkerboard\" \"float uscale\" 2 \"float vscale\" 2\n"
          "  \"rgb tex1\" [1 0 0] \"rgb tex2\" [0 0 1]\n"
          "MakeNamedMaterial \"red\" \"string type\" \"diffuse\" \"texture reflectance\" "
          "\"checks\"\n"
          "NamedMaterial \"red\"\nShape \"sphere\"\n"
          "Material \"interface\"\nShape \"sphere\"\n",
      "t.pbrt");
  const Material* m = scene.data().shapes[0].material;
  ASSERT_NE(m, nullptr);
  EXPECT_EQ(std::get<DiffuseBxdf>(m->bxdf({{0.1f, 0.1f}, {}, {}})).R, molten::Rgb(1, 0, 0));
  EXPECT_EQ(std::get<DiffuseBxdf>(m->bxdf({{0.6f, 0.1f}, {}, {}})).R, molten::Rgb(0, 0, 1));
  EXPECT_EQ(scene.data().shapes[1].material, nullptr);
  Scene glass = Scene::fromString(
      std::string(kHeader) +
          "Material \"dielectric\" \"spectrum eta\" \"glass-BK7\"\nShape \"sphere\"\n",
      "t.pbrt");
  EXPECT_FLOAT_EQ(std::get<DielectricBxdf>(glass.data().shapes[0].material->bxdf({})).eta, 1.5168f);
  EXPECT_NE(errorOf(std::string(kHeader) + "Material \"dielectric\" \"spectrum eta\" \"glass-X\"\n")
                .find("nor a named spectrum (glass-{BK7,"),
            std::string::npos);
  const std::string undefined =
      errorOf(std::string(kHeader) + "Material \"diffuse\" \"texture reflectance\" \"nope\"\n");
  EXPECT_EQ(undefined.rfind("t.pbrt:3:20: undefined spectrum texture", 0), 0u) << undefined;
}

TEST(Parser, AreaLightsAreOnePerPrimitive) {
  Scene scene = Scene::fromString(std::string(kHeader) +
                                      "AreaLightSource \"diffuse\" \"rgb L\" [1 1 1]\n"
                                      "Shape \"trianglemesh\" \"integer indices\" [0 1 2 0 2 3] "
                                      "\"point3 P\" [0 0 0 1 0 0 1 1 0 0 1 0]\n"
                                      "LightSource \"point\" \"rgb I\" [1 1 1]\n",
                                  "t.pbrt");
  EXPECT_EQ(scene.summary().lights, 3u);
  EXPECT_NE(scene.data().areaLight(0, 1), nullptr);
  EXPECT_NE(
      errorOf(std::string(kHeader) + "AreaLightSource \"goniometric\"\n")
          .find("supported: diffuse, volume"),
      std::string::npos);
}

TEST(Parser, ImageMapTextureReadsExrBilinearlyWithTFlipped) {
  const auto dir = tempDir("imagemap");
  Image image(2, 2, {"R", "G", "B"});
  // Top row (y = 0) red, bottom row blue.
  for (int x = 0; x < 2; ++x) {
    image.at(x, 0, 0) = 1;
    image.at(x, 1, 2) = 1;
  }
  writeExr(image, dir / "sub" / "tex.exr");
  Scene scene = Scene::fromString(
      std::string(kHeader) +
          "Texture \"t\" \"spectrum\" \"imagemap\" \"string filename\" \"sub/tex.exr\" \"string "
          "wrap\" \"clamp\"\n"
          "Material \"diffuse\" \"texture reflectance\" \"t\"\nShape \"sphere\"\n",
      "t.pbrt", dir);
  const Material* m = scene.data().shapes[0].material;
  EXPECT_TRUE(m->usesUv());
  // v high: top
  EXPECT_EQ(std::get<DiffuseBxdf>(m->bxdf({{0.5f, 0.9f}, {}, {}})).R, molten::Rgb(1, 0, 0));
  EXPECT_EQ(std::get<DiffuseBxdf>(m->bxdf({{0.5f, 0.1f}, {}, {}})).R, molten::Rgb(0, 0, 1));
  const molten::Rgb mid = std::get<DiffuseBxdf>(m->bxdf({{0.5f, 0.5f}, {}, {}})).R;
  EXPECT_NEAR(mid.r, 0.5f, 1e-6f);
  EXPECT_NEAR(mid.b, 0.5f, 1e-6f);
  EXPECT_NE(errorOf(std::string(kHeader) +
                    "Texture \"t\" \"spectrum\" \"imagemap\" \"string filename\" \"missing.exr\"\n")
                .find("t.pbrt:3:35: "),
            std::string::npos);
  std::filesystem::remove_all(dir);
}

TEST(Parser, UnsupportedFeaturesAreErrorsThatNameThem) {
  const std::string tail = " is not supported by molten (";
  const std::string hint = "); --lenient renders the scene without it";
  struct Case {
    std::string line, where, what, feature;
  };
  const Case cases[] = {
      {"MakeNamedMedium \"fog\" \"string type\" \"homogeneous\"", "3:1", "MakeNamedMedium",
       "participating media"},
      {"MediumInterface \"\" \"fog\"", "3:1", "MediumInterface", "participating media"},
      {"ActiveTransform EndTime", "3:1", "ActiveTransform EndTime", "motion blur"},
      {"  Material \"hair\"", "3:3", "Material \"hair\"", "hair"},
      {"Shape \"curve\" \"point3 P\" [0 0 0 1 0 0 1 1 0 0 1 0]", "3:1", "Shape \"curve\"", "hair"},
      {"MakeNamedMaterial \"skin\" \"string type\" \"subsurface\"", "3:1",
       "Material \"subsurface\"", "subsurface scattering"},
      {"Material \"measured\" \"string filename\" \"x.bsdf\"", "3:1", "Material \"measured\"",
       "measured BSDFs"},
  };
  for (const Case& c : cases)
    EXPECT_EQ(errorOf(kHeader + c.line + "\n"),
              "t.pbrt:" + c.where + ": " + c.what + tail + c.feature + hint);
  for (const auto& [type, name] : {std::pair{"bdpt", "bidirectional path tracing"},
                                   {"mlt", "Metropolis light transport"},
                                   {"sppm", "stochastic progressive photon mapping"}})
    EXPECT_EQ(errorOf(std::string("Integrator \"") + type + "\" \"integer maxdepth\" 8\n" +
                      kHeader),
              std::string("t.pbrt:1:1: Integrator \"") + type + "\"" + tail + name + hint);
  // What names no medium, and ActiveTransform All, change nothing.
  EXPECT_EQ(errorOf(std::string(kHeader) + "MediumInterface \"\" \"\"\nActiveTransform All\n"),
            "(no error)");
}

TEST(Parser, LenientRendersWithoutUnsupportedFeaturesWarningOncePerKind) {
  std::vector<std::string> warnings;
  SceneLoadOptions options;
  options.lenient = true;
  options.warn = [&](const std::string& w) { warnings.push_back(w); };
  Scene scene = Scene::fromString(
      "Integrator \"mlt\" \"integer mutationsperpixel\" 4\n"  // 1
      "Camera \"perspective\"\n"
      "WorldBegin\n"
      "MakeNamedMedium \"fog\" \"string type\" \"homogeneous\"\n"  // 4
      "MediumInterface \"fog\" \"\"\n"
      "ActiveTransform EndTime\n"  // 6
      "Translate 5 0 0\n"
      "ActiveTransform All\n"
      "Material \"hair\"\n"  // 9
      "Shape \"curve\" \"point3 P\" [0 0 0 1 0 0 1 1 0 0 1 0]\n"
      "Material \"subsurface\"\n"  // 11
      "Translate 0 2 0\n"
      "Shape \"sphere\"\n",
      "t.pbrt", ".", options);
  const std::vector<std::string> expected = {
      "t.pbrt:1:1: warning: Integrator \"mlt\" is not supported by molten (Metropolis light "
      "transport): rendered with the path integrator",
      "t.pbrt:4:1: warning: MakeNamedMedium is not supported by molten (participating media): "
      "rendered without participating media",
      "t.pbrt:6:1: warning: ActiveTransform EndTime is not supported by molten (motion blur): "
      "rendered at the start time, without motion blur",
      "t.pbrt:9:1: warning: Material \"hair\" is not supported by molten (hair): rendered with "
      "the default diffuse material",
      "t.pbrt:11:1: warning: Material \"subsurface\" is not supported by molten (subsurface "
      "scattering): rendered with the default diffuse material"};
  EXPECT_EQ(warnings, expected);
  // The curve is left out; the sphere has the start-time transform and the default material.
  const SceneData& data = scene.data();
  ASSERT_EQ(data.shapes.size(), 1u);
  expectNear(std::get<Sphere>(data.shapes[0].geometry).center, {0, 2, 0});
  EXPECT_EQ(data.shapes[0].material, data.materials.front().get());
  EXPECT_EQ(data.integrator.maxDepth, 5);
}

TEST(Parser, VolpathIsThePathIntegratorWithANote) {
  std::vector<std::string> notes;
  SceneLoadOptions options;
  options.warn = [&](const std::string& w) { notes.push_back(w); };
  Scene scene = Scene::fromString(
      "Integrator \"volpath\" \"integer maxdepth\" 7 \"string lightsampler\" \"power\"\n" +
          std::string(kHeader),
      "t.pbrt", ".", options);
  EXPECT_EQ(scene.data().integrator.maxDepth, 7);
  EXPECT_EQ(scene.data().integrator.lightSampler, "power");
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_EQ(notes[0],
            "t.pbrt:1:1: note: Integrator \"volpath\" is rendered by the path integrator (no "
            "participating media)");
  EXPECT_EQ(errorOf("Integrator \"ambientocclusion\"\n" + std::string(kHeader)),
            "t.pbrt:1:1: unsupported integrator; supported: path, volpath (got "
            "'ambientocclusion')");
}

TEST(Parser, Samplers) {
  // No Sampler line: pbrt-v4's default, zsobol with 16 samples.
  Scene none = Scene::fromString(kHeader, "t.pbrt");
  EXPECT_EQ(none.data().sampler.kind, SamplerKind::ZSobol);
  EXPECT_EQ(none.data().sampler.samplesPerPixel, 16);
  Scene stratified = Scene::fromString(
      "Sampler \"stratified\" \"integer xsamples\" 3 \"integer ysamples\" 5 \"bool jitter\" "
      "false\n" + std::string(kHeader),
      "t.pbrt");
  EXPECT_EQ(stratified.data().sampler.samplesPerPixel, 15);
  EXPECT_FALSE(stratified.data().sampler.jitter);
  Scene halton = Scene::fromString("Sampler \"halton\"\n" + std::string(kHeader), "t.pbrt");
  EXPECT_EQ(halton.data().sampler.randomization, Randomization::PermuteDigits);
  Scene sobol = Scene::fromString(
      "Sampler \"sobol\" \"string randomization\" \"owen\" \"integer pixelsamples\" 4\n" +
          std::string(kHeader),
      "t.pbrt");
  EXPECT_EQ(sobol.data().sampler.randomization, Randomization::Owen);
  EXPECT_EQ(sobol.data().sampler.samplesPerPixel, 4);
  EXPECT_EQ(errorOf("Sampler \"halton\" \"string randomization\" \"fastowen\"\n" +
                    std::string(kHeader)),
            "t.pbrt:1:18: halton: unsupported randomization; supported: none, permutedigits, owen "
            "(got 'fastowen')");
  EXPECT_EQ(errorOf("Sampler \"lowdiscrepancy\"\n" + std::string(kHeader)),
            "t.pbrt:1:1: unsupported sampler; supported: halton, independent, paddedsobol, "
            "pmj02bn, sobol, stratified, zsobol (got 'lowdiscrepancy')");
  EXPECT_EQ(errorOf("Sampler \"stratified\" \"integer pixelsamples\" 4\n" + std::string(kHeader))
                .rfind("t.pbrt:1:22: unsupported parameter \"integer pixelsamples\" for Sampler "
                       "\"stratified\"",
                       0),
            0u);
}
