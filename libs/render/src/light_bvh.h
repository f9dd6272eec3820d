#pragma once
// The "bvh" light sampler (pbrt-v4's BVHLightSampler, DESIGN §5): a tree over the bounds of all
// lights that have bounds (area lights, VolumeLight faces, point and spot lights), each child
// holding the union of its lights' LightBounds. Sampling descends from the root, choosing a
// child with probability proportional to its importance at the reference point; lights at
// infinity (distant, infinite) are chosen uniformly with a separate probability, as if they were
// one more child of the root. The pmf of a given light replays its descent from the child slots
// recorded at build time, so it is exact and MIS stays consistent.
//
// Unlike pbrt-v4's binary tree, a node has up to four children (subtrees or single lights)
// stored one array per quantity, so that one vectorised evaluation gives all four importances:
// half the levels of a binary tree, one importance evaluation per level instead of two.

#include <atomic>
#include <cstdint>
#include <vector>

#include "light_sampler.h"

namespace molten::render {

class BvhLightSampler final : public LightSampler {
 public:
  static constexpr int kLevelBits = 2;            // of a light's trail per level
  static constexpr int kWidth = 1 << kLevelBits;  // children per node: one SSE register

  // `lights` must outlive the sampler, and light->index must be its position in the scene's
  // list (as for the power sampler). Lights whose bounds have phi <= 0 are never chosen.
  explicit BvhLightSampler(std::vector<const Light*> lights);
  std::optional<SampledLight> sample(const LightSampleContext& ctx, float u) const override;
  float pmf(const LightSampleContext& ctx, const Light& light) const override;

  std::size_t nodeCount() const { return nodes_.size(); }
  std::size_t memoryBytes() const;

  // The bounds of a node's children as the importance reads them. They are rounded outward as
  // pbrt-v4's compact 16-bit node layout rounds them (so that a child's importance never falls
  // below its lights') but kept decoded: decoding at every visit cost a fifth of a sample + pmf
  // (docs/BENCHMARKS.md). Unused slots are all zero, so their importance is 0.
  struct alignas(64) Node {
    float centerX[kWidth], centerY[kWidth], centerZ[kWidth];  // of the box's bounding sphere
    float radius[kWidth];
    float wX[kWidth], wY[kWidth], wZ[kWidth];  // normal cone axis
    float phi[kWidth];                         // negative: two-sided emitters
    float cosThetaO[kWidth], sinThetaO[kWidth], cosThetaE[kWidth];
    std::uint32_t child[kWidth];  // a node index, or kLeaf | the light's index in lights_
  };
  static constexpr std::uint32_t kLeaf = std::uint32_t(1) << 31;
  struct BuildBounds;  // LightBounds while building (light_bvh.cpp)
  struct BuildItem;

 private:
  BuildBounds build(BuildItem* items, std::uint32_t count, std::uint32_t nodeIndex,
                    std::uint64_t trail, int depth, std::atomic<std::uint32_t>& nodesUsed);
  void setChild(Node& node, int slot, const BuildBounds& b, std::uint32_t child) const;
  float pInfinite() const;

  std::vector<const Light*> lights_;  // by the leaf's light index
  std::vector<const Light*> infinite_;
  std::vector<Node> nodes_;            // the root first
  std::vector<std::uint64_t> trails_;  // by Light::index: kLevelBits per level, the slot taken
  Bounds3f allBounds_;                 // the root's, for the 16-bit bounds
};

}  // namespace molten::render
