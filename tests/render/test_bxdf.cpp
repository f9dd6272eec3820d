// BSDFs, lights and light samplers: sampling densities agree with the evaluated ones.

#include <gtest/gtest.h>

#include <filesystem>
#include <map>

#include "bxdf.h"
#include "environment_light.h"
#include "light_sampler.h"
#include "lights.h"
#include "molten/image/image.h"
#include "sampler.h"

using namespace molten::render;
using molten::Image;
using molten::Rgb;
using molten::Vec3f;
using molten::writeExr;

namespace {

struct Rng {
  std::uint64_t state;
  float next() { return bitsToFloat(std::uint32_t(mixBits(++state) >> 16)); }
  Vec2f next2() { return {next(), next()}; }
};

// For a non-specular BSDF, sample() must return f and pdf equal to f() and pdf() (what MIS uses).
void expectSamplingConsistent(const Bsdf& bsdf, const Vec3f& wo) {
  Rng rng{42};
  int checked = 0;
  for (int i = 0; i < 2000; ++i) {
    const auto s = bsdf.sample(wo, rng.next(), rng.next2());
    if (!s) continue;
    ++checked;
    EXPECT_NEAR(bsdf.pdf(wo, s->wi), s->pdf, 2e-3f * s->pdf + 1e-5f);
    const Rgb f = bsdf.f(wo, s->wi);
    EXPECT_NEAR(f.g, s->f.g, 2e-3f * s->f.g + 1e-5f);
  }
  EXPECT_GT(checked, 1000);
}

}  // namespace

TEST(Bxdf, FresnelClosedForms) {
  EXPECT_NEAR(frDielectric(1, 1.5f), 0.04f, 1e-6f);
  EXPECT_NEAR(frDielectric(-1, 1.5f), 0.04f, 1e-6f);
  EXPECT_FLOAT_EQ(frDielectric(-0.5f, 1.5f), 1);  // beyond the critical angle from inside
  const Rgb f = frConductor(1, Rgb(1.5f), Rgb(0));
  EXPECT_NEAR(f.r, 0.04f, 1e-6f);
}

TEST(Bxdf, RoughSamplingMatchesEvaluation) {
  const Vec3f n(0, 0, 1);
  const Vec3f wo = normalize(Vec3f(0.3f, -0.2f, 0.8f));
  DielectricBxdf glass{1.5f, TrowbridgeReitz(0.3f, 0.3f)};
  expectSamplingConsistent(Bsdf(glass, n), wo);
  expectSamplingConsistent(Bsdf(glass, n), -wo);  // from inside
  ConductorBxdf metal{Rgb(0.2f), Rgb(3.f), TrowbridgeReitz(0.2f, 0.4f)};
  expectSamplingConsistent(Bsdf(metal, n), wo);
  expectSamplingConsistent(Bsdf(DiffuseBxdf{Rgb(0.5f)}, n), wo);
}

TEST(Bxdf, RoughConductorConservesEnergy) {
  // A perfect reflector (k large) loses only the energy of multiple microfacet scattering.
  ConductorBxdf metal{Rgb(0), Rgb(1e4f), TrowbridgeReitz(0.1f, 0.1f)};
  const Bsdf bsdf(metal, {0, 0, 1});
  const Vec3f wo = normalize(Vec3f(0.5f, 0, 0.8f));
  Rng rng{7};
  double sum = 0;
  const int n = 20000;
  for (int i = 0; i < n; ++i)
    if (auto s = bsdf.sample(wo, rng.next(), rng.next2()))
      sum += s->f.g * std::fabs(s->wi.z) / s->pdf;
  EXPECT_LE(sum / n, 1.0 + 1e-3);
  EXPECT_GE(sum / n, 0.97);
}

TEST(Bxdf, SmoothDielectricCarriesRadianceScaling) {
  const Bsdf glass(DielectricBxdf{1.5f, {}}, {0, 0, 1});
  const Vec3f wo = normalize(Vec3f(0.3f, 0, 0.9f));
  const auto t = glass.sample(wo, 0.999f, {0.5f, 0.5f});  // uc near 1: transmission
  ASSERT_TRUE(t && t->transmission);
  EXPECT_NEAR(t->f.g * std::fabs(t->wi.z) / t->pdf, 1 / (1.5f * 1.5f), 1e-5f);
  const auto r = glass.sample(wo, 0.0f, {0.5f, 0.5f});
  ASSERT_TRUE(r && !r->transmission);
  EXPECT_NEAR(r->f.g * std::fabs(r->wi.z) / r->pdf, 1, 1e-5f);
}

TEST(Lights, TriangleLightPdfMatchesSamplingAndSolidAngle) {
  TriangleMesh mesh;
  mesh.p = {{-1, 1, -1}, {1, 1, -1}, {0, 1, 1}};  // pbrt orientation: normal -y, toward ctx
  mesh.indices = {0, 1, 2};
  Shape shape;
  shape.geometry = mesh;
  auto lights = createAreaLights({"diffuse", {}, {}}, shape);
  const TriangleMesh& m = std::get<TriangleMesh>(shape.geometry);
  const LightSampleContext ctx{{0.2f, 0, 0.1f}, {0, 1, 0}};
  Rng rng{3};
  double inversePdfSum = 0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    const auto s = lights[0]->sampleLi(ctx, rng.next2());
    ASSERT_TRUE(s);
    EXPECT_NEAR(lights[0]->pdfLi(ctx, s->wi, s->pLight, m.normal(0)), s->pdf, 1e-3f * s->pdf);
    inversePdfSum += 1 / s->pdf;
  }
  // E[1/pdf] is the triangle's solid angle (Van Oosterom and Strackee's closed form).
  const Vec3f a = m.p[0] - ctx.p, b = m.p[1] - ctx.p, c = m.p[2] - ctx.p;
  const double la = length(a), lb = length(b), lc = length(c);
  const double omega =
      2 * std::atan2(std::fabs(dot(a, cross(b, c))),
                     la * lb * lc + dot(a, b) * lc + dot(a, c) * lb + dot(b, c) * la);
  EXPECT_NEAR(inversePdfSum / n, omega, 0.01 * omega);
  // Seen from behind, a one-sided light gives nothing.
  EXPECT_FALSE(lights[0]->sampleLi({{0, 2, 0}, {0, -1, 0}}, {0.3f, 0.3f}));
}

TEST(Lights, SphereLightPdfMatchesSampling) {
  Shape shape;
  shape.geometry = Sphere{{0, 3, 0}, 1, false};
  auto lights = createAreaLights({"diffuse", {}, {}}, shape);
  Rng rng{5};
  for (const Vec3f p : {Vec3f(0, 0, 0), Vec3f(0, 3.5f, 0)}) {  // outside (cone) and inside (area)
    const LightSampleContext ctx{p, {}};
    for (int i = 0; i < 200; ++i) {
      const auto s = lights[0]->sampleLi(ctx, rng.next2());
      if (!s) continue;
      const Vec3f n = normalize(s->pLight - Vec3f(0, 3, 0));
      EXPECT_NEAR(lights[0]->pdfLi(ctx, s->wi, s->pLight, n), s->pdf, 1e-3f * s->pdf);
      EXPECT_NEAR(length(s->pLight - Vec3f(0, 3, 0)), 1, 1e-4f);
    }
  }
}

TEST(LightSamplers, ReturnedProbabilityEqualsPmf) {
  // pbrt-v4's PdfMethod test: the probability that comes with a sample is what pmf() says.
  std::vector<std::unique_ptr<Light>> owned;
  std::vector<const Light*> lights;
  for (int i = 0; i < 5; ++i) {
    ParamList params;
    Param I{"rgb", "I", {}, {double(i), double(i), double(i)}, {}, {}};
    params.add(I);
    owned.push_back(createLight("point", params, {}, Transform()));
    owned.back()->index = std::uint32_t(i);
    lights.push_back(owned.back().get());
  }
  for (const char* name : {"uniform", "power"}) {
    auto sampler = createLightSampler(name, lights, {});
    Rng rng{11};
    std::map<const Light*, int> counts;
    const int n = 40000;
    for (int i = 0; i < n; ++i) {
      const auto s = sampler->sample({}, rng.next());
      ASSERT_TRUE(s);
      EXPECT_FLOAT_EQ(s->p, sampler->pmf({}, *s->light)) << name;
      ++counts[s->light];
    }
    for (const Light* light : lights) {
      const double p = sampler->pmf({}, *light);
      EXPECT_NEAR(counts[light] / double(n), p, 4 * std::sqrt(p * (1 - p) / n) + 1e-9) << name;
    }
  }
  EXPECT_FLOAT_EQ(createLightSampler("power", lights, {})->pmf({}, *lights[0]), 0);  // I = 0
}

TEST(Lights, EqualAreaMappingRoundTrips) {
  Rng rng{17};
  for (int i = 0; i < 1000; ++i) {
    const Vec2f p = rng.next2();
    const Vec3f d = equalAreaSquareToSphere(p);
    EXPECT_NEAR(length(d), 1, 1e-5f);
    const Vec2f q = equalAreaSphereToSquare(d);
    EXPECT_NEAR(q.x, p.x, 1e-4f);
    EXPECT_NEAR(q.y, p.y, 1e-4f);
  }
}

TEST(Lights, EnvironmentMapSamplingMatchesItsDensityAndIntegral) {
  const auto file = std::filesystem::temp_directory_path() / "molten_env_test.exr";
  Image image(8, 8, {"R", "G", "B"});
  double sumLuminance = 0;
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 8; ++x) {
      const float v = (x == 2 && y == 5) ? 50.f : (y < 4 ? 1.f : 0.f);  // a sun and a bright half
      image.at(x, y, 0) = v;
      image.at(x, y, 1) = 0.5f * v;
      image.at(x, y, 2) = 0.25f * v;
      sumLuminance += Rgb(v, 0.5f * v, 0.25f * v).luminance();
    }
  writeExr(image, file);
  auto light = createEnvironmentLight(file, 2, Transform::rotate(30, {1, 1, 0}), {});
  std::filesystem::remove(file);
  light->preprocess({});
  Rng rng{23};
  double estimate = 0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    const auto s = light->sampleLi({}, rng.next2());
    ASSERT_TRUE(s);
    EXPECT_NEAR(light->pdfLi({}, s->wi, {}, {}), s->pdf, 1e-3f * s->pdf);
    EXPECT_EQ(light->Le(s->wi), s->L);
    estimate += s->L.luminance() / s->pdf;
  }
  // The integral of Le over the sphere: every texel covers 4 pi / 64 steradians.
  const double exact = 2 * sumLuminance * 4 * M_PI / 64;
  EXPECT_NEAR(estimate / n, exact, 1e-3 * exact);  // luminance-proportional: zero variance
}
