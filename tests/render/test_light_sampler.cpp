// Light samplers (DESIGN §5): the bvh sampler's pmf is a probability distribution over the
// lights, sample() draws from exactly that distribution and reports exactly what pmf() says
// (MIS needs both), and a light that can reach a point is never given probability 0 there.

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>

#include "light_bvh.h"
#include "molten/core/error.h"
#include "scene_data.h"
#include "scene_from_text.h"
#include "test_scenes.h"

using namespace molten;
using namespace molten::render;
using test::sceneFrom;

namespace {

// Every kind of light: point, spot, distant, infinite, a one-sided emitting sphere mesh
// (352 faces), a two-sided quad, an exact sphere, and a non-emissive floor.
std::string manyLightsScene(const std::string& sampler) {
  return "Integrator \"path\" \"string lightsampler\" \"" + sampler +
         "\"\nCamera \"perspective\"\nWorldBegin\n"
         "LightSource \"point\" \"point3 from\" [2 3 -1] \"rgb I\" [5 5 5]\n"
         "LightSource \"spot\" \"point3 from\" [-2 3 0] \"point3 to\" [-2 0 0] \"rgb I\" [9 9 9]\n"
         "LightSource \"distant\" \"point3 from\" [1 1 1] \"point3 to\" [0 0 0] \"rgb L\" [1 1 1]\n"
         "LightSource \"infinite\" \"rgb L\" [0.1 0.1 0.1]\n"
         "AttributeBegin\nAreaLightSource \"diffuse\" \"rgb L\" [3 2 1]\n" +
         test::sphereMesh(0, 1, 0, 0.5, 12, 16) +
         "AttributeEnd\n"
         "AttributeBegin\nAreaLightSource \"diffuse\" \"rgb L\" [1 1 1] \"bool twosided\" true\n"
         "Shape \"trianglemesh\" \"point3 P\" [-1 3 -1  1 3 -1  1 3 1  -1 3 1] "
         "\"integer indices\" [0 1 2  0 2 3]\nAttributeEnd\n"
         "AttributeBegin\nAreaLightSource \"diffuse\" \"rgb L\" [4 4 4]\nTranslate 2 0.5 1\n"
         "Shape \"sphere\" \"float radius\" 0.3\nAttributeEnd\n"
         "Shape \"trianglemesh\" \"point3 P\" [-4 0 -4  4 0 -4  4 0 4  -4 0 4] "
         "\"integer indices\" [0 2 1  0 3 2]\n";
}

// Reference points around the lights; half on a surface (random normal), half off surfaces.
std::vector<LightSampleContext> referencePoints(int n, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> x(-3, 3), y(-0.5f, 4), unit(-1, 1);
  std::vector<LightSampleContext> points;
  for (int i = 0; i < n; ++i) {
    LightSampleContext ctx{{x(rng), y(rng), x(rng)}, {0, 0, 0}};
    if (i % 2) ctx.n = normalize(Vec3f(unit(rng), unit(rng), unit(rng)));
    points.push_back(ctx);
  }
  return points;
}

TEST(BvhLightSampler, PmfSumsToOneWithTheDeadEnds) {
  // A descent can end at a node whose children both have importance 0 (each child's bound is
  // tighter than their union's): sample() then returns no light, which costs a shadow ray but
  // no bias, since no light below can reach p. So Σ pmf + P(no light) = 1, with P(no light)
  // measured by a stratified sweep of u (exact up to the sweep's resolution per dead end).
  const auto scene = sceneFrom(manyLightsScene("bvh"));
  ASSERT_EQ(scene->lights.size(), 4u + 352u + 2u + 1u);
  const int sweep = 1 << 18;
  for (const LightSampleContext& ctx : referencePoints(12, 1)) {
    double sum = 0;
    for (const auto& light : scene->lights) sum += scene->lightSampler->pmf(ctx, *light);
    int dead = 0;
    for (int i = 0; i < sweep; ++i) dead += !scene->lightSampler->sample(ctx, (i + 0.5f) / sweep);
    const double pDead = double(dead) / sweep;
    EXPECT_NEAR(sum + pDead, 1, 2e-4) << "at " << ctx.p.x << " " << ctx.p.y << " " << ctx.p.z;
    EXPECT_LT(pDead, 0.05) << "few samples wasted";
  }
}

TEST(BvhLightSampler, LightsAtInfinityShareOneChildOfTheRoot) {
  const auto scene = sceneFrom(manyLightsScene("bvh"));
  const LightSampleContext ctx{{0, 0.5f, -2}, {0, 1, 0}};
  // distant and infinite: each 1/3 (two lights at infinity plus the BVH as a third choice).
  EXPECT_FLOAT_EQ(scene->lightSampler->pmf(ctx, *scene->lights[2]), 1.f / 3);
  EXPECT_FLOAT_EQ(scene->lightSampler->pmf(ctx, *scene->lights[3]), 1.f / 3);
}

TEST(BvhLightSampler, SamplesFollowThePmfAndReportItExactly) {
  const auto scene = sceneFrom(manyLightsScene("bvh"));
  const LightSampler& sampler = *scene->lightSampler;
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> uniform(0, 1);
  const int n = 200000;
  for (const LightSampleContext& ctx : referencePoints(4, 2)) {
    std::map<std::uint32_t, int> counts;
    int mismatches = 0, failures = 0;
    double pSum = 0;
    for (const auto& light : scene->lights) pSum += sampler.pmf(ctx, *light);
    for (int i = 0; i < n; ++i) {
      const auto s = sampler.sample(ctx, uniform(rng));
      if (!s) {
        ++failures;
        continue;
      }
      ++counts[s->light->index];
      if (s->p != sampler.pmf(ctx, *s->light)) ++mismatches;
    }
    const double pDead = std::max(0.0, 1 - pSum);  // dead ends: see the test above
    EXPECT_NEAR(failures, n * pDead, 5 * std::sqrt(n * pDead * (1 - pDead)) + 1);
    EXPECT_EQ(mismatches, 0) << "sample() and pmf() must agree bit for bit (MIS)";
    // Pearson's χ² over the lights expected at least 20 times (the rest pooled in one bin):
    // its mean is the degrees of freedom k − 1, its standard deviation sqrt(2(k − 1)).
    double chi2 = 0, pooledExpected = 0, pooledObserved = 0;
    int bins = 0;
    for (const auto& light : scene->lights) {
      const double expected = n * double(sampler.pmf(ctx, *light));
      const double observed = counts.count(light->index) ? counts[light->index] : 0;
      if (expected == 0) {
        EXPECT_EQ(observed, 0) << "a light of pmf 0 was sampled";
      }
      if (expected < 20) {
        pooledExpected += expected, pooledObserved += observed;
        continue;
      }
      chi2 += (observed - expected) * (observed - expected) / expected;
      ++bins;
    }
    if (pooledExpected >= 20) {
      chi2 += (pooledObserved - pooledExpected) * (pooledObserved - pooledExpected) / pooledExpected;
      ++bins;
    }
    ASSERT_GT(bins, 5);
    const double dof = bins - 1;
    EXPECT_LT(chi2, dof + 5 * std::sqrt(2 * dof)) << bins << " bins";
  }
}

TEST(BvhLightSampler, AFaceThatCanReachThePointHasPositivePmf) {
  // Unbiasedness: wherever a one-sided face can send light to p (p on the emitting side of the
  // face's plane, which Shape::interaction orients, and not in the plane of p's surface), the
  // face's probability is > 0, however small. The second sphere has inward shading normals,
  // which turn its faces' emitting side inward; reference points also lie inside it.
  const auto scene =
      sceneFrom(manyLightsScene("bvh") + "AttributeBegin\nAreaLightSource \"diffuse\"\n" +
                test::sphereMesh(-1.5, 1.5, 1.5, 0.8, 6, 8, -1) + "AttributeEnd\n");
  const std::uint32_t inwardShape = std::uint32_t(scene->shapes.size()) - 1;
  std::vector<LightSampleContext> points = referencePoints(40, 3);
  for (const LightSampleContext& inside : referencePoints(10, 4))
    points.push_back({Vec3f(-1.5f, 1.5f, 1.5f) + inside.p * 0.1f, inside.n});
  int reachable = 0, unreachable = 0;
  for (const std::uint32_t s : {0u, inwardShape}) {
    const Shape& mesh = scene->shapes[s];
    ASSERT_TRUE(std::holds_alternative<TriangleMesh>(mesh.geometry));
    for (const LightSampleContext& ctx : points)
      for (std::uint32_t f = 0; f < mesh.primitiveCount(); ++f) {
        const SurfaceInteraction si = mesh.interaction(f, 1.f / 3, 1.f / 3, {}, {}, 0, false);
        const Vec3f toP = ctx.p - si.p;
        const float d = length(toP);
        const bool reaches = dot(si.n, toP) > 1e-4f * d &&
                             (lengthSquared(ctx.n) == 0 || absDot(ctx.n, toP) > 1e-4f * d);
        const float p = scene->lightSampler->pmf(ctx, *scene->areaLight(s, f));
        if (reaches) {
          ++reachable;
          EXPECT_GT(p, 0) << "shape " << s << ", face " << f;
        } else {
          unreachable += p == 0;
        }
      }
  }
  EXPECT_GT(reachable, 1000);
  EXPECT_GT(unreachable, 1000) << "faces turned away get probability 0";
}

TEST(BvhLightSampler, PrefersTheNearerOfTwoEqualLights) {
  const auto scene = sceneFrom(
      "Camera \"perspective\"\nWorldBegin\n"
      "LightSource \"point\" \"point3 from\" [0 0 0] \"rgb I\" [1 1 1]\n"
      "LightSource \"point\" \"point3 from\" [10 0 0] \"rgb I\" [1 1 1]\n");
  const LightSampleContext ctx{{1, 0, 0}, {0, 0, 0}};
  const float nearer = scene->lightSampler->pmf(ctx, *scene->lights[0]);
  const float farther = scene->lightSampler->pmf(ctx, *scene->lights[1]);
  EXPECT_NEAR(nearer / farther, 81, 1e-3 * 81) << "importance ∝ phi/d²";
}

TEST(BvhLightSampler, NonEmittingAndSingleLightsAndNoLights) {
  // A black area light has phi 0: it is never chosen; one light alone is chosen with pmf 1.
  const auto scene = sceneFrom(
      "Camera \"perspective\"\nWorldBegin\n"
      "LightSource \"point\" \"point3 from\" [0 2 0] \"rgb I\" [1 1 1]\n"
      "AreaLightSource \"diffuse\" \"rgb L\" [0 0 0]\n"
      "Shape \"trianglemesh\" \"point3 P\" [-1 0 -1  1 0 -1  1 0 1] \"integer indices\" [0 1 2]\n");
  const LightSampleContext ctx{{0, 1, 0}, {0, 0, 0}};
  EXPECT_EQ(scene->lightSampler->pmf(ctx, *scene->lights[1]), 0);
  EXPECT_EQ(scene->lightSampler->pmf(ctx, *scene->lights[0]), 1);
  const auto s = scene->lightSampler->sample(ctx, 0.7f);
  ASSERT_TRUE(s);
  EXPECT_EQ(s->light, scene->lights[0].get());
  EXPECT_EQ(s->p, 1);

  const auto empty = sceneFrom("Camera \"perspective\"\nWorldBegin\n");
  EXPECT_FALSE(empty->lightSampler->sample(ctx, 0.3f));
}

TEST(BvhLightSampler, IsTheDefaultWithFourChildrenPerNode) {
  const auto scene = sceneFrom(manyLightsScene("bvh"));
  const auto byDefault = sceneFrom("Camera \"perspective\"\nWorldBegin\n");
  EXPECT_EQ(byDefault->integrator.lightSampler, "bvh");
  const auto* bvh = dynamic_cast<const BvhLightSampler*>(scene->lightSampler.get());
  ASSERT_NE(bvh, nullptr);
  EXPECT_EQ(sizeof(BvhLightSampler::Node), 192u) << "four children's bounds in three cache lines";
  const std::size_t bounded = scene->lights.size() - 2;  // all but distant and infinite
  // A binary tree has bounded − 1 interior nodes, a full 4-wide one (bounded − 1) / 3.
  EXPECT_LT(bvh->nodeCount(), bounded / 2);
  // Less than a binary tree of 52-byte nodes: 2 × 52 bytes, a trail and a pointer per light.
  EXPECT_LT(bvh->memoryBytes(), bounded * 120);
  EXPECT_THROW(sceneFrom("Integrator \"path\" \"string lightsampler\" \"exhaustive\"\n"
                         "Camera \"perspective\"\nWorldBegin\n"),
               InputError);
}

TEST(BvhLightSampler, AnyNumberOfLightsFillsTheNodes) {
  // 1 to 9 point lights: a root with one to four children, partly filled nodes below it (the
  // unused slots must never be chosen). Point lights reach every point off their position, so
  // Σ pmf = 1 and a stratified sweep of u picks each light as often as its pmf says (up to one
  // sweep step per child boundary on its path).
  std::mt19937 rng(8);
  std::uniform_real_distribution<float> x(-3, 3);
  for (int n = 1; n <= 9; ++n) {
    std::string text = "Camera \"perspective\"\nWorldBegin\n";
    for (int i = 0; i < n; ++i)
      text += "LightSource \"point\" \"point3 from\" [" + std::to_string(x(rng)) + " " +
              std::to_string(x(rng)) + " " + std::to_string(x(rng)) + "] \"rgb I\" [" +
              std::to_string(i + 1) + " 1 1]\n";
    const auto scene = sceneFrom(text);
    const LightSampler& sampler = *scene->lightSampler;
    for (const LightSampleContext& ctx : referencePoints(3, 9)) {
      double sum = 0;
      for (const auto& light : scene->lights) sum += sampler.pmf(ctx, *light);
      EXPECT_NEAR(sum, 1, 1e-5) << n << " lights";
      const int sweep = 1 << 14;
      std::vector<int> counts(n);
      for (int i = 0; i < sweep; ++i) {
        const auto s = sampler.sample(ctx, (i + 0.5f) / sweep);
        ASSERT_TRUE(s) << n << " lights";
        ++counts[s->light->index];
        EXPECT_EQ(s->p, sampler.pmf(ctx, *s->light));
      }
      for (int i = 0; i < n; ++i)
        EXPECT_NEAR(double(counts[i]) / sweep, sampler.pmf(ctx, *scene->lights[i]), 8.0 / sweep)
            << n << " lights, light " << i;
    }
  }
}

TEST(BvhLightSampler, DeepTreeOverManyFacesStaysADistribution) {
  // 4,800 faces: six or more levels of four children, where rounding of the shares and of the
  // remapped u compounds. Σ pmf + P(no light) = 1 as above, and every sample reports its pmf.
  const auto scene = sceneFrom("Camera \"perspective\"\nWorldBegin\n"
                               "AreaLightSource \"diffuse\" \"rgb L\" [1 1 1]\n" +
                               test::sphereMesh(0, 1, 0, 1, 41, 60));
  ASSERT_EQ(scene->lights.size(), 4800u);
  const LightSampler& sampler = *scene->lightSampler;
  const int sweep = 1 << 17;
  for (const LightSampleContext& ctx : referencePoints(6, 10)) {
    double sum = 0;
    for (const auto& light : scene->lights) sum += sampler.pmf(ctx, *light);
    int dead = 0, mismatches = 0;
    for (int i = 0; i < sweep; ++i) {
      const auto s = sampler.sample(ctx, (i + 0.5f) / sweep);
      if (!s)
        ++dead;
      else if (s->p != sampler.pmf(ctx, *s->light))
        ++mismatches;
    }
    EXPECT_NEAR(sum + double(dead) / sweep, 1, 2e-4) << "at " << ctx.p.x << " " << ctx.p.y;
    EXPECT_EQ(mismatches, 0);
  }
}

TEST(LightSamplers, UniformAndPowerPmfsSumToOneAndMatchTheirSamples) {
  for (const char* name : {"uniform", "power"}) {
    const auto scene = sceneFrom(manyLightsScene(name));
    for (const LightSampleContext& ctx : referencePoints(4, 4)) {
      double sum = 0;
      for (const auto& light : scene->lights) sum += scene->lightSampler->pmf(ctx, *light);
      EXPECT_NEAR(sum, 1, 1e-5) << name;
      for (float u : {0.f, 0.25f, 0.5f, 0.9999f}) {
        const auto s = scene->lightSampler->sample(ctx, u);
        ASSERT_TRUE(s);
        EXPECT_EQ(s->p, scene->lightSampler->pmf(ctx, *s->light)) << name;
      }
    }
  }
}

}  // namespace
