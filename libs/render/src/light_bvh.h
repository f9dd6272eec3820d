#pragma once
// The "bvh" light sampler (pbrt-v4's BVHLightSampler, DESIGN §5): a binary tree over the bounds
// of all lights that have bounds (area lights, VolumeLight faces, point and spot lights), each
// node holding the union of its lights' LightBounds. Sampling descends from the root, choosing a
// child with probability proportional to its importance at the reference point; lights at
// infinity (distant, infinite) are chosen uniformly with a separate probability, as if they were
// one more child of the root. The pmf of a given light replays its descent from a bit trail
// recorded at build time, so it is exact and MIS stays consistent.

#include <cstdint>
#include <vector>

#include "light_sampler.h"

namespace molten::render {

class BvhLightSampler final : public LightSampler {
 public:
  // `lights` must outlive the sampler, and light->index must be its position in the scene's
  // list (as for the power sampler). Lights whose bounds have phi <= 0 are never chosen.
  explicit BvhLightSampler(std::vector<const Light*> lights);
  std::optional<SampledLight> sample(const LightSampleContext& ctx, float u) const override;
  float pmf(const LightSampleContext& ctx, const Light& light) const override;

  std::size_t nodeCount() const { return nodes_.size(); }
  std::size_t memoryBytes() const;

  // A node's bounds as its importance reads them. They are rounded outward as pbrt-v4's compact
  // 16-bit node layout rounds them (so that sampling is what it was with that layout) but kept
  // decoded: decoding at every visit cost a fifth of a sample + pmf (docs/BENCHMARKS.md).
  struct NodeBounds {
    Vec3f center;  // of the bounding sphere of the box
    float radius2 = 0;
    Vec3f w{0, 0, 1};
    float phi = 0;
    float cosThetaO = 1, sinThetaO = 0, cosThetaE = 0;
    bool twoSided = false;

    // An upper bound of phi·cos θ'/d² · |cos θi| over the bounded emitters, seen from p (surface
    // normal n, or zero off surfaces): zero only where no bounded emitter can reach p.
    float importance(const Vec3f& p, const Vec3f& n) const;
  };
  struct Node {
    NodeBounds bounds;
    std::uint32_t childOrLight : 31;  // second child (the first follows the node) or the light
    std::uint32_t isLeaf : 1;
  };
  struct BuildBounds;  // LightBounds while building (light_bvh.cpp)

 private:
  struct BuildItem;
  BuildBounds build(BuildItem* items, std::uint32_t count, std::uint32_t nodeIndex,
                    std::uint64_t trail, int depth);
  NodeBounds rounded(const BuildBounds& b) const;
  float importance(const Node& node, const LightSampleContext& ctx) const;
  // Probability of descending to the first child of interior node `node`.
  float firstChildProbability(std::uint32_t node, const LightSampleContext& ctx) const;
  float pInfinite() const;

  std::vector<const Light*> lights_;      // by the node's light index
  std::vector<const Light*> infinite_;
  std::vector<Node> nodes_;               // depth first: a node's first child follows it
  std::vector<std::uint64_t> trails_;     // by Light::index: bit k = child taken at depth k
  Bounds3f allBounds_;                    // the root's, for the 16-bit node bounds
};

}  // namespace molten::render
