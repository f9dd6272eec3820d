// pbrt-v4's diffusetransmission, thindielectric, mix, coateddiffuse and coatedconductor
// materials: closed forms, sampling against evaluation, reciprocity, and white furnaces (a
// non-absorbing material inside a uniform environment renders the environment's radiance).

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "materials.h"
#include "molten/core/error.h"
#include "molten/render/renderer.h"
#include "molten/render/scene.h"
#include "sample_moments.h"
#include "scene_data.h"
#include "scene_from_text.h"

using namespace molten::render;
using molten::Rgb;
using molten::Vec3f;

namespace {

const char* kHeader = "Camera \"perspective\"\nWorldBegin\n";

std::string errorOf(const std::string& worldText) {
  try {
    Scene::fromString(std::string(kHeader) + worldText, "t.pbrt");
  } catch (const molten::InputError& e) {
    return e.what();
  }
  return "(no error)";
}

// A unit sphere of `material` seen whole by a 16x16 camera inside a uniform environment of
// radiance 1; returns the mean and the standard error of the pixels' green channel.
test::SampleMoments furnace(const std::string& material) {
  const std::string text =
      "LookAt 0 0 -5  0 0 0  0 1 0\nCamera \"perspective\" \"float fov\" 30\n"
      "Film \"rgb\" \"integer xresolution\" 16 \"integer yresolution\" 16\n"
      "Sampler \"independent\" \"integer pixelsamples\" 16\nPixelFilter \"box\"\n"
      "Integrator \"path\" \"integer maxdepth\" 100\nWorldBegin\n"
      "LightSource \"infinite\" \"rgb L\" [1 1 1]\n" +
      material + "\nShape \"sphere\" \"float radius\" 1\n";
  RenderOptions options;
  options.quiet = true;
  Scene scene = Scene::fromString(text, "furnace.pbrt");
  return test::channelMoments(render(scene, options), 1);
}

Vec3f randomDirection(std::mt19937& rng) {
  std::uniform_real_distribution<float> u(0, 1);
  return sampleUniformSphere({u(rng), u(rng)});
}

}  // namespace

TEST(Materials, DiffuseTransmissionSamplesMatchEvaluationAndConserveEnergy) {
  const DiffuseTransmissionBxdf bxdf{Rgb(0.2f, 0.3f, 0.1f), Rgb(0.5f, 0.6f, 0.8f)};
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(0, 1);
  const Vec3f wo = normalize(Vec3f{0.3f, -0.2f, 0.8f});
  Rgb reflected, transmitted;
  const int n = 100000;
  for (int i = 0; i < n; ++i) {
    const auto s = bxdf.sample(wo, u(rng), {u(rng), u(rng)});
    ASSERT_TRUE(s);
    EXPECT_NEAR(s->pdf, bxdf.pdf(wo, s->wi), 1e-6f);
    EXPECT_EQ(s->f, bxdf.f(wo, s->wi));
    EXPECT_EQ(s->transmission, s->wi.z < 0);
    (s->transmission ? transmitted : reflected) += s->f * (std::fabs(s->wi.z) / s->pdf);
  }
  // Each sample's weight is R (pr + pt) / pr or T (pr + pt) / pt: the side is a Bernoulli draw
  // of p = pr / (pr + pt) = 0.3 / 1.1, so the estimate's relative error is sqrt((1 - p)/(p n)).
  const float p = 0.3f / 1.1f;
  const float tolerance = 4 * std::sqrt((1 - p) / (p * n));
  EXPECT_NEAR(reflected.r / n, 0.2f, 0.2f * tolerance);
  EXPECT_NEAR(reflected.g / n, 0.3f, 0.3f * tolerance);
  EXPECT_NEAR(transmitted.b / n, 0.8f, 0.8f * tolerance);
  // Reciprocity.
  for (int i = 0; i < 100; ++i) {
    const Vec3f a = randomDirection(rng), b = randomDirection(rng);
    EXPECT_EQ(bxdf.f(a, b), bxdf.f(b, a));
  }
}

TEST(Materials, ThinDielectricReflectsTheSlabsClosedForm) {
  const ThinDielectricBxdf bxdf{1.5f};
  for (float cosTheta : {1.f, 0.7f, 0.3f, 0.05f}) {
    const Vec3f wo{std::sqrt(1 - cosTheta * cosTheta), 0, cosTheta};
    // Two faces with single-interface reflectance R and every internal bounce: 2R / (1 + R).
    const float R = frDielectric(cosTheta, 1.5f), expected = 2 * R / (1 + R);
    const auto reflect = bxdf.sample(wo, 0, {});
    ASSERT_TRUE(reflect);
    EXPECT_FALSE(reflect->transmission);
    EXPECT_NEAR(reflect->pdf, expected, 1e-6f);
    EXPECT_NEAR(reflect->f.g * cosTheta, expected, 1e-6f);
    EXPECT_NEAR(reflect->wi.x, -wo.x, 1e-7f);
    const auto transmit = bxdf.sample(wo, 0.99999f, {});
    ASSERT_TRUE(transmit);
    EXPECT_TRUE(transmit->transmission);
    EXPECT_NEAR(transmit->pdf, 1 - expected, 1e-6f);
    EXPECT_NEAR(transmit->f.g * cosTheta, 1 - expected, 1e-6f);
    EXPECT_EQ(transmit->wi, -wo);  // undeviated
    EXPECT_EQ(transmit->etap, 1);  // no radiance scaling: it leaves into the same medium
  }
  EXPECT_NEAR(bxdf.sample({0, 0, 1}, 0, {})->pdf, 0.08f / 1.04f, 1e-6f);  // normal incidence
}

TEST(Materials, NonAbsorbingMaterialsRenderTheWhiteFurnace) {
  const char* materials[] = {
      "Material \"diffusetransmission\" \"rgb reflectance\" [0.3 0.3 0.3] "
      "\"rgb transmittance\" [0.7 0.7 0.7]",
      "Material \"diffusetransmission\" \"rgb reflectance\" [0.4 0.4 0.4] "
      "\"rgb transmittance\" [0.6 0.6 0.6] \"float scale\" 1",
      "Material \"thindielectric\" \"float eta\" 1.7",
      "MakeNamedMaterial \"thin\" \"string type\" \"thindielectric\"\n"
      "MakeNamedMaterial \"glass\" \"string type\" \"dielectric\"\n"
      "Material \"mix\" \"string materials\" [\"thin\" \"glass\"] \"float amount\" 0.4",
  };
  for (const char* material : materials) {
    const auto [mean, stderror] = furnace(material);
    EXPECT_NEAR(mean, 1, 4 * stderror + 1e-4) << material;
  }
  // An absorbing one does not: diffuse transmission with R + T = 0.5 renders less than 1.
  EXPECT_LT(furnace("Material \"diffusetransmission\" \"float scale\" 1").mean, 0.9);
}

TEST(Materials, MixChoosesBySeededHashWithTheAmountsProbability) {
  const std::string names =
      "MakeNamedMaterial \"red\" \"string type\" \"diffuse\" \"rgb reflectance\" [1 0 0]\n"
      "MakeNamedMaterial \"blue\" \"string type\" \"diffuse\" \"rgb reflectance\" [0 0 1]\n";
  for (float amount : {0.f, 0.3f, 1.f}) {
    const Scene scene = Scene::fromString(std::string(kHeader) + names +
                                              "Material \"mix\" \"string materials\" [\"red\" "
                                              "\"blue\"] \"float amount\" " +
                                              std::to_string(amount) + "\nShape \"sphere\"\n",
                                          "t.pbrt");
    const Material& mix = *scene.data().shapes[0].material;
    std::mt19937 rng(5);
    std::uniform_real_distribution<float> u(-1, 1);
    const int n = 20000;
    int blue = 0;
    for (int i = 0; i < n; ++i) {
      const MaterialContext ctx{{}, {u(rng), u(rng), u(rng)}, randomDirection(rng)};
      const Rgb R = std::get<DiffuseBxdf>(mix.bxdf(ctx)).R;
      EXPECT_EQ(std::get<DiffuseBxdf>(mix.bxdf(ctx)).R, R);  // the same hit, the same choice
      blue += R.b > 0;
    }
    // pbrt-v4 picks the second material with probability amount; 4 binomial deviations.
    EXPECT_NEAR(double(blue) / n, amount, 4 * std::sqrt(amount * (1 - amount) / n) + 1e-9);
  }
}

TEST(Materials, MixNeedsTwoNamedSurfaceMaterials) {
  EXPECT_EQ(errorOf("Material \"mix\" \"string materials\" [\"a\"]\n"),
            "t.pbrt:3:16: mix needs \"string materials\" naming two named materials");
  EXPECT_EQ(errorOf("Material \"mix\" \"string materials\" [\"a\" \"b\"]\n"),
            "t.pbrt:3:16: mix: undefined named material (got 'a')");
  EXPECT_EQ(errorOf("MakeNamedMaterial \"a\" \"string type\" \"interface\"\n"
                    "MakeNamedMaterial \"b\" \"string type\" \"diffuse\"\n"
                    "Material \"mix\" \"string materials\" [\"a\" \"b\"]\n"),
            "t.pbrt:5:16: mix: an \"interface\" cannot be mixed (got 'a')");
  EXPECT_EQ(errorOf("Material \"thindielectric\" \"float eta\" 0\n"),
            "t.pbrt:3:27: thindielectric eta must be > 0");
}

namespace {

CoatedDiffuseBxdf coated(float roughness, Rgb reflectance) {
  CoatedDiffuseBxdf b;
  const float alpha = TrowbridgeReitz::roughnessToAlpha(roughness);
  b.top.distribution = TrowbridgeReitz(alpha, alpha);
  b.bottom.R = reflectance;
  return b;
}

// The directional albedo (green) from the walks that sample() takes: E[f cos / pdf].
template <class Layered>
test::SampleMoments albedoBySampling(const Layered& b, const Vec3f& wo, int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0, 1);
  return test::momentsOf(n, [&](int) {
    const auto s = b.sample(wo, u(rng), {u(rng), u(rng)});
    return s ? double(s->f.g) * std::fabs(s->wi.z) / s->pdf : 0.0;
  });
}

// The same albedo from f() alone, with wi uniform on the hemisphere: E[f cos * 2 pi].
template <class Layered>
test::SampleMoments albedoByEvaluation(const Layered& b, const Vec3f& wo, int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0, 1);
  return test::momentsOf(n, [&](int) {
    Vec3f wi = sampleUniformSphere({u(rng), u(rng)});
    wi.z = std::fabs(wi.z) * (wo.z < 0 ? -1 : 1);
    return double(b.f(wo, wi).g) * std::fabs(wi.z) * 2 * M_PI;
  });
}

}  // namespace

TEST(Materials, CoatedDiffuseSamplingAndEvaluationAgreeOnTheAlbedo) {
  // A smooth coat, from above and (two-sided) below: f() has no MIS then (pbrt-v4's weights for
  // a rough coat favour f(), see CoatedDiffuseBxdf::f), and must agree with sample()'s walks
  // less the mirror lobe, a delta that f() leaves out.
  const CoatedDiffuseBxdf b = coated(0, Rgb(0.4f, 0.5f, 0.4f));
  for (const Vec3f& wo : {normalize(Vec3f{0.3f, 0.1f, 0.9f}), normalize(Vec3f{0.8f, 0, 0.3f}),
                          normalize(Vec3f{0.2f, 0.4f, -0.6f})}) {
    const test::SampleMoments sampled = albedoBySampling(b, wo, 40000, 1);
    const test::SampleMoments evaluated = albedoByEvaluation(b, wo, 40000, 2);
    const float F = frDielectric(std::fabs(wo.z), 1.5f);
    EXPECT_NEAR(sampled.mean - F, evaluated.mean,
                4 * std::hypot(sampled.standardError, evaluated.standardError))
        << wo.z;
  }
  // A rough coat (the killeroo's 0.15): both estimates below 1, and each call repeats exactly
  // (the walks' random numbers come from the directions).
  const CoatedDiffuseBxdf rough = coated(0.15f, Rgb(0.4f, 0.5f, 0.4f));
  const Vec3f wo = normalize(Vec3f{0.3f, 0.1f, 0.9f}), wi = normalize(Vec3f{-0.2f, 0.3f, 0.7f});
  EXPECT_LT(albedoBySampling(rough, wo, 20000, 1).mean, 1);
  EXPECT_LT(albedoByEvaluation(rough, wo, 20000, 2).mean, 1);
  EXPECT_EQ(rough.f(wo, wi), rough.f(wo, wi));
  EXPECT_EQ(rough.pdf(wo, wi), rough.pdf(wo, wi));
}

TEST(Materials, CoatedDiffuseOverAWhiteBaseConservesEnergy) {
  // No absorption anywhere (white base, smooth coat, a thin clear or white-scattering slab,
  // walks long enough to end): all light comes back out, so the directional albedo is 1.
  for (const Rgb& albedo : {Rgb(0), Rgb(1)}) {
    CoatedDiffuseBxdf b = coated(0, Rgb(1));
    b.thickness = 1e-5f;
    b.albedo = albedo;
    b.g = 0.5f;
    b.maxDepth = 200;
    const Vec3f wo = normalize(Vec3f{0.4f, 0.1f, 0.7f});
    const test::SampleMoments a = albedoBySampling(b, wo, 20000, 3);
    EXPECT_NEAR(a.mean, 1, 4 * a.standardError + 2e-3) << albedo.g;
  }
  // The default thickness 0.01 absorbs a little, and maxdepth 10 cuts the longest walks; a
  // rough coat loses more (a single-scattering microfacet interface, as in pbrt-v4).
  const Vec3f wo = normalize(Vec3f{0.4f, 0.1f, 0.7f});
  const test::SampleMoments smooth = albedoBySampling(coated(0, Rgb(1)), wo, 20000, 4);
  EXPECT_LT(smooth.mean, 1 - 4 * smooth.standardError);
  EXPECT_GT(smooth.mean, 0.8);
  const test::SampleMoments rough = albedoBySampling(coated(0.15f, Rgb(1)), wo, 20000, 4);
  EXPECT_LT(rough.mean, smooth.mean);
}

namespace {

// f(wo, wi) = f(wi, wo) in expectation: averaged over many walks (directions jittered by 1e-4,
// which changes the walks' random numbers but not f).
template <class Layered>
void expectReciprocal(const Layered& b, unsigned seed) {
  const Vec3f a = normalize(Vec3f{0.6f, 0.1f, 0.5f}), c = normalize(Vec3f{-0.1f, 0.3f, 0.9f});
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> jitter(-1e-4f, 1e-4f);
  auto jittered = [&](const Vec3f& w) {
    return normalize(w + Vec3f{jitter(rng), jitter(rng), jitter(rng)});
  };
  const test::SampleMoments forward =
      test::momentsOf(40000, [&](int) { return b.f(jittered(a), jittered(c)).g; });
  const test::SampleMoments backward =
      test::momentsOf(40000, [&](int) { return b.f(jittered(c), jittered(a)).g; });
  EXPECT_NEAR(forward.mean, backward.mean,
              4 * std::hypot(forward.standardError, backward.standardError));
}

}  // namespace

TEST(Materials, CoatedDiffuseIsReciprocal) {
  expectReciprocal(coated(0, Rgb(0.4f, 0.5f, 0.4f)), 8);  // smooth coat: see above
}

TEST(Materials, CoatedDiffuseRendersTheWhiteFurnace) {
  const auto [mean, stderror] = furnace(
      "Material \"coateddiffuse\" \"rgb reflectance\" [1 1 1] "
      "\"float thickness\" 0.00001 \"integer maxdepth\" 200");
  EXPECT_NEAR(mean, 1, 4 * stderror + 2e-3);
  EXPECT_EQ(errorOf("Material \"coateddiffuse\" \"float g\" 1\n"),
            "t.pbrt:3:26: coateddiffuse: g must be in (-1, 1)");
}

namespace {

// A smooth or rough coat of index 1.5 over a conductor of index eta + ik relative to it.
CoatedConductorBxdf coatedConductor(float coatRoughness, float baseRoughness, Rgb eta, Rgb k) {
  CoatedConductorBxdf b;
  const float coatAlpha = TrowbridgeReitz::roughnessToAlpha(coatRoughness);
  const float baseAlpha = TrowbridgeReitz::roughnessToAlpha(baseRoughness);
  b.top.distribution = TrowbridgeReitz(coatAlpha, coatAlpha);
  b.bottom.eta = eta;
  b.bottom.k = k;
  b.bottom.distribution = TrowbridgeReitz(baseAlpha, baseAlpha);
  return b;
}

// A conductor that reflects everything: the Fresnel reflectance of k = 1e4 is 1 to 1e-4.
CoatedConductorBxdf coatedMirror(float coatRoughness, float baseRoughness) {
  return coatedConductor(coatRoughness, baseRoughness, Rgb(1), Rgb(1e4f));
}

const Rgb kGoldish{0.2f, 0.4f, 1.1f}, kGoldishK{2.4f, 1.8f, 1.4f};

}  // namespace

TEST(Materials, CoatedConductorWithSmoothLayersIsTheMirrorSeries) {
  // Smooth coat, smooth base, clear slab: a pure mirror, every walk specular. What it reflects
  // is the coat's R plus the light that enters, bounces between base (Rc) and coat (R from
  // inside) through the slab (tau per round trip) and leaves: R + T^2 Rc tau / (1 - R Rc tau).
  CoatedConductorBxdf b = coatedConductor(0, 0, kGoldish, kGoldishK);
  b.thickness = 0.1f;
  b.maxDepth = 100;
  EXPECT_TRUE(b.isSpecular());
  for (const Vec3f& wo : {normalize(Vec3f{0.3f, 0.1f, 0.9f}), normalize(Vec3f{0.8f, -0.2f, 0.3f}),
                          normalize(Vec3f{0.2f, 0.4f, -0.6f})}) {
    const float cosOut = std::fabs(wo.z);
    const float cosIn = std::sqrt(1 - (1 - cosOut * cosOut) / (1.5f * 1.5f));
    const float R = frDielectric(cosOut, 1.5f), T = 1 - R;
    const float Rc = frConductor(cosIn, kGoldish.g, kGoldishK.g);
    const float tau = std::exp(-2 * b.thickness / cosIn);
    const double expected = R + T * T * Rc * tau / (1 - R * Rc * tau);
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> u(0, 1);
    const test::SampleMoments a = test::momentsOf(20000, [&](int) {
      const auto s = b.sample(wo, u(rng), {u(rng), u(rng)});
      if (!s) return 0.0;
      EXPECT_TRUE(s->specular);
      EXPECT_NEAR(s->wi.x, -wo.x, 1e-5f);
      EXPECT_NEAR(s->wi.z, wo.z, 1e-5f);
      return double(s->f.g) * std::fabs(s->wi.z) / s->pdf;
    });
    EXPECT_NEAR(a.mean, expected, 4 * a.standardError + 1e-4) << wo.z;
    EXPECT_EQ(b.f(wo, Vec3f(-wo.x, -wo.y, wo.z)), Rgb());  // a delta: f() has none of it
  }
}

TEST(Materials, CoatedConductorOverAPerfectMirrorConservesEnergy) {
  // No absorption anywhere (a perfect mirror base, a thin clear slab or a thick white-scattering
  // one, walks long enough to end): all light comes back out.
  const Vec3f wo = normalize(Vec3f{0.4f, 0.1f, 0.7f});
  for (const Rgb& albedo : {Rgb(0), Rgb(1)}) {
    CoatedConductorBxdf b = coatedMirror(0, 0);
    b.thickness = albedo.isBlack() ? 1e-5f : 0.5f;
    b.albedo = albedo;
    b.g = 0.5f;
    b.maxDepth = 500;
    const test::SampleMoments a = albedoBySampling(b, wo, 20000, 3);
    EXPECT_NEAR(a.mean, 1, 4 * a.standardError + 1e-3) << albedo.g;
  }
  // A rough base or coat loses what its single-scattering microfacets send below it, at every
  // bounce of the light that total internal reflection keeps in the slab: the albedo stays
  // below 1 (0.46 and 0.68 here; pbrt-v4 renders the same, see data/pbrt-v4/furnace.pbrt).
  for (const auto& [coat, base] : {std::pair{0.f, 0.3f}, std::pair{0.2f, 0.f}}) {
    CoatedConductorBxdf b = coatedMirror(coat, base);
    b.thickness = 1e-5f;
    b.maxDepth = 500;
    const test::SampleMoments a = albedoBySampling(b, wo, 20000, 4);
    EXPECT_LT(a.mean, 1 - 4 * a.standardError) << coat << " " << base;
  }
}

TEST(Materials, CoatedConductorSamplingAndEvaluationAgreeOnTheAlbedo) {
  // A smooth coat over a rough conductor, with a clear and with a scattering slab: f() (light
  // sampling) and sample()'s walks (less the coat's mirror lobe) must give the same albedo.
  for (const Rgb& albedo : {Rgb(0), Rgb(0.7f)}) {
    CoatedConductorBxdf b = coatedConductor(0, 0.3f, kGoldish, kGoldishK);
    b.albedo = albedo;
    b.thickness = 0.2f;
    b.g = 0.3f;
    EXPECT_FALSE(b.isSpecular());
    for (const Vec3f& wo :
         {normalize(Vec3f{0.3f, 0.1f, 0.9f}), normalize(Vec3f{0.7f, 0.2f, -0.4f})}) {
      const test::SampleMoments sampled = albedoBySampling(b, wo, 40000, 5);
      const test::SampleMoments evaluated = albedoByEvaluation(b, wo, 40000, 6);
      const float F = frDielectric(std::fabs(wo.z), 1.5f);
      EXPECT_NEAR(sampled.mean - F, evaluated.mean,
                  4 * std::hypot(sampled.standardError, evaluated.standardError))
          << albedo.g << " " << wo.z;
    }
  }
}

TEST(Materials, CoatedConductorIsReciprocal) {
  expectReciprocal(coatedConductor(0, 0.3f, kGoldish, kGoldishK), 9);
}

TEST(Materials, CoatedConductorSamplesAreForMisThroughPdf) {
  // The walks' densities are only proportional (pdfIsProportional), so MIS asks pdf(): it must
  // be positive and finite wherever a walk leads, and repeat exactly for the same directions.
  const CoatedConductorBxdf b = coatedConductor(0.2f, 0.3f, kGoldish, kGoldishK);
  const Vec3f wo = normalize(Vec3f{0.3f, -0.2f, 0.8f});
  std::mt19937 rng(10);
  std::uniform_real_distribution<float> u(0, 1);
  int samples = 0;
  for (int i = 0; i < 2000; ++i) {
    const auto s = b.sample(wo, u(rng), {u(rng), u(rng)});
    if (!s) continue;
    ++samples;
    EXPECT_TRUE(s->pdfIsProportional);
    EXPECT_FALSE(s->specular);
    const float pdf = b.pdf(wo, s->wi);
    EXPECT_TRUE(std::isfinite(pdf) && pdf >= 0.1f / (4 * M_PI)) << pdf;
    EXPECT_EQ(b.pdf(wo, s->wi), pdf);
    EXPECT_TRUE(std::isfinite(b.f(wo, s->wi).g));
  }
  EXPECT_GT(samples, 500);  // the rest absorbed (Russian roulette) or lost below a microfacet
}

TEST(Materials, CoatedConductorLightSamplingBsdfSamplingAndMisAgree) {
  // A smooth coat over a rough gold-like conductor under a small spherical light: the three
  // strategies estimate the same image (f(), sample() and pdf() consistent with one another).
  const std::string text =
      "LookAt 0 0 -5  0 0 0  0 1 0\nCamera \"perspective\" \"float fov\" 30\n"
      "Film \"rgb\" \"integer xresolution\" 16 \"integer yresolution\" 16\n"
      "Sampler \"independent\" \"integer pixelsamples\" 16\nIntegrator \"path\"\nWorldBegin\n"
      "AttributeBegin\nAreaLightSource \"diffuse\" \"rgb L\" [20 20 20]\nTranslate -2 2 -3\n"
      "Shape \"sphere\" \"float radius\" 0.4\nAttributeEnd\n"
      "Material \"coatedconductor\" \"float conductor.roughness\" 0.3 "
      "\"rgb conductor.eta\" [0.3 0.6 1.6] \"rgb conductor.k\" [3.6 2.7 2.1]\n"
      "Shape \"sphere\" \"float radius\" 1\n";
  std::vector<test::SampleMoments> results;
  for (LightStrategy strategy :
       {LightStrategy::Mis, LightStrategy::LightSamplingOnly, LightStrategy::BsdfSamplingOnly}) {
    const test::SampleMoments m = test::momentsOf(6, [&](int seed) {
      RenderOptions options;
      options.quiet = true;
      options.strategy = strategy;
      options.seed = std::uint64_t(seed + 1);
      Scene scene = Scene::fromString(text, "mis.pbrt");
      return test::channelMoments(render(scene, options), 1).mean;
    });
    results.push_back(m);
  }
  for (std::size_t i = 0; i < results.size(); ++i)
    for (std::size_t j = i + 1; j < results.size(); ++j)
      EXPECT_NEAR(results[i].mean, results[j].mean,
                  5 * std::hypot(results[i].standardError, results[j].standardError))
          << "strategies " << i << " and " << j;
}

TEST(Materials, CoatedConductorReadsPbrtV4sParameters) {
  auto bxdfOf = [](const std::string& material, Vec2f uv = {}) {
    const Scene scene =
        Scene::fromString(std::string(kHeader) + material + "\nShape \"sphere\"\n", "t.pbrt");
    return std::get<CoatedConductorBxdf>(scene.data().shapes[0].material->bxdf({uv, {}, {}}));
  };
  const Vec3f wm = normalize(Vec3f{0.3f, 0.2f, 0.9f});
  // pbrt-v4 divides the conductor's eta and k by the coat's index; remaproughness applies to
  // both interfaces.
  const CoatedConductorBxdf b = bxdfOf(
      "Material \"coatedconductor\" \"float interface.eta\" 1.6 \"rgb conductor.eta\" [0.2 0.4 "
      "1.6] \"rgb conductor.k\" [3.2 2.4 1.6] \"float conductor.roughness\" 0.09 "
      "\"float interface.uroughness\" 0.04 \"float interface.vroughness\" 0.16 "
      "\"bool remaproughness\" false \"float thickness\" 0.05 \"rgb albedo\" [0.5 0.5 0.5] "
      "\"float g\" 0.2 \"integer maxdepth\" 7 \"integer nsamples\" 3");
  EXPECT_EQ(b.top.eta, 1.6f);
  EXPECT_EQ(b.top.distribution.D(wm), TrowbridgeReitz(0.04f, 0.16f).D(wm));
  EXPECT_EQ(b.bottom.distribution.D(wm), TrowbridgeReitz(0.09f, 0.09f).D(wm));
  test::expectRgbNear(b.bottom.eta, Rgb(0.125f, 0.25f, 1), 1e-6f);
  test::expectRgbNear(b.bottom.k, Rgb(2, 1.5f, 1), 1e-6f);
  EXPECT_EQ(b.thickness, 0.05f);
  EXPECT_EQ(b.albedo, Rgb(0.5f));
  EXPECT_EQ(b.g, 0.2f);
  EXPECT_EQ(b.maxDepth, 7);
  EXPECT_EQ(b.nSamples, 3);
  // "reflectance" r: eta = 1 and k = 2 sqrt(r) / sqrt(1 - r), both over the coat's 1.5.
  const CoatedConductorBxdf r =
      bxdfOf("Material \"coatedconductor\" \"rgb reflectance\" [0.5 0.5 0.5]");
  test::expectRgbNear(r.bottom.eta, Rgb(1 / 1.5f), 1e-6f);
  test::expectRgbNear(r.bottom.k, Rgb(2 / 1.5f), 1e-5f);
  // Spectra: the pair fitted to the spectral Fresnel reflectance under the coat, which for
  // constant spectra 0.3 + 3i is the relative 0.2 + 2i itself.
  const CoatedConductorBxdf s = bxdfOf(
      "Material \"coatedconductor\" \"spectrum conductor.eta\" [300 0.3 900 0.3] "
      "\"spectrum conductor.k\" [300 3 900 3]");
  test::expectRgbNear(s.bottom.eta, Rgb(0.2f), 5e-3f);
  test::expectRgbNear(s.bottom.k, Rgb(2), 5e-3f);
  // The default: copper under a smooth coat of 1.5.
  const CoatedConductorBxdf copper = bxdfOf("Material \"coatedconductor\"");
  test::expectRgbNear(copper.bottom.eta, *namedMetalSpectrum("metal-Cu-eta") / 1.5f, 1e-6f);
  EXPECT_TRUE(copper.top.isSpecular() && copper.bottom.isSpecular());
  // Roughness as a float texture: rough where the checkerboard is 1.
  const std::string textured =
      "Texture \"rough\" \"float\" \"checkerboard\" \"float tex1\" 0 \"float tex2\" 0.25\n"
      "Material \"coatedconductor\" \"texture interface.roughness\" \"rough\"";
  EXPECT_TRUE(bxdfOf(textured, {0.5f, 0.5f}).top.isSpecular());
  EXPECT_EQ(bxdfOf(textured, {1.5f, 0.5f}).top.distribution.D(wm),
            TrowbridgeReitz(0.5f, 0.5f).D(wm));
  EXPECT_EQ(errorOf("Material \"coatedconductor\" \"rgb reflectance\" [0.5 0.5 0.5] "
                    "\"rgb conductor.eta\" [1 1 1]\n"),
            "t.pbrt:3:1: conductor: give \"reflectance\" or \"conductor.eta\" and "
            "\"conductor.k\", not both");
  EXPECT_EQ(errorOf("Material \"coatedconductor\" \"float interface.eta\" 0\n"),
            "t.pbrt:3:28: coatedconductor interface.eta must be > 0");
  EXPECT_EQ(errorOf("Material \"coatedconductor\" \"float conductor.roughness\" -1\n"),
            "t.pbrt:3:28: conductor.roughness must not be negative");
}

TEST(Materials, CoatedConductorRendersTheWhiteFurnace) {
  const auto [mean, stderror] = furnace(
      "Material \"coatedconductor\" \"rgb conductor.eta\" [1 1 1] "
      "\"rgb conductor.k\" [10000 10000 10000] \"float thickness\" 0.00001 "
      "\"integer maxdepth\" 200");
  EXPECT_NEAR(mean, 1, 4 * stderror + 2e-3);
}
