#include "light_bvh.h"

#include <tbb/parallel_invoke.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace molten::render {
namespace {

constexpr std::uint64_t kInfiniteLight = ~std::uint64_t(0);  // trails_ entries that are no trail
constexpr std::uint64_t kNotSampled = ~std::uint64_t(0) - 1;
constexpr int kBuckets = 12;
constexpr int kMaxSahDepth = 40;  // below it, median splits: depth < 64 bits of trail for 2^24 lights
constexpr std::uint32_t kParallelBuild = 4096;  // subtrees at least this large build in parallel
// Extra angle (radians) added to a compact node's normal cone beyond the axis' quantization
// error, for the rounding of the cone unions computed in float during the build.
constexpr float kConeMargin = 1e-4f;

float safeAcos(float c) { return std::acos(std::clamp(c, -1.f, 1.f)); }

// Angle between unit vectors, accurate also when they are nearly parallel (pbrt-v4).
float angleBetween(const Vec3f& a, const Vec3f& b) {
  if (dot(a, b) < 0) return kPi - 2 * std::asin(std::min(1.f, length(a + b) / 2));
  return 2 * std::asin(std::min(1.f, length(b - a) / 2));
}

// cos(max(0, θa − θb)) and sin(max(0, θa − θb)) from the angles' sines and cosines.
float cosSubClamped(float sinA, float cosA, float sinB, float cosB) {
  return cosA > cosB ? 1 : cosA * cosB + sinA * sinB;
}
float sinSubClamped(float sinA, float cosA, float sinB, float cosB) {
  return cosA > cosB ? 0 : sinA * cosB - cosA * sinB;
}

// The smallest cone around two cones of directions given by axis and half angle (pbrt-v4's
// DirectionCone Union, with angles instead of cosines: no arc cosines in the build's loops).
void coneUnion(const Vec3f& wa, float thetaA, const Vec3f& wb, float thetaB, Vec3f* w,
               float* thetaO) {
  const float thetaD = angleBetween(wa, wb);
  if (std::min(thetaD + thetaB, kPi) <= thetaA) {
    *w = wa, *thetaO = thetaA;
    return;
  }
  if (std::min(thetaD + thetaA, kPi) <= thetaB) {
    *w = wb, *thetaO = thetaB;
    return;
  }
  const float theta = (thetaA + thetaD + thetaB) / 2;
  const Vec3f axis = cross(wa, wb);
  if (theta >= kPi || lengthSquared(axis) == 0) {
    *w = wa, *thetaO = kPi;
    return;
  }
  // Rotate wa toward wb by θ − θa (Rodrigues; the axis is perpendicular to wa).
  const float thetaR = theta - thetaA;
  const Vec3f k = normalize(axis);
  *w = normalize(wa * std::cos(thetaR) + cross(k, wa) * std::sin(thetaR));
  *thetaO = theta;
}

float surfaceArea(const Bounds3f& b) {
  const Vec3f d = b.hi - b.lo;
  return 2 * (d.x * d.y + d.y * d.z + d.z * d.x);
}

}  // namespace

// LightBounds during the build: the cone's half angles rather than their cosines.
struct BvhLightSampler::BuildBounds {
  Bounds3f bounds;
  float phi = 0;
  Vec3f w{0, 0, 1};
  float thetaO = 0, thetaE = kPi / 2;
  bool twoSided = false;
};

namespace {

using BuildBounds = BvhLightSampler::BuildBounds;

// a ∪= b.
void extend(BuildBounds& a, const BuildBounds& b) {
  if (!(b.phi > 0)) return;
  if (!(a.phi > 0)) {
    a = b;
    return;
  }
  a.bounds.extend(b.bounds);
  a.phi += b.phi;
  coneUnion(a.w, a.thetaO, b.w, b.thetaO, &a.w, &a.thetaO);
  a.thetaE = std::max(a.thetaE, b.thetaE);
  a.twoSided = a.twoSided || b.twoSided;
}

// pbrt-v4's cost of a node: power × the solid angle its emission may reach × surface area,
// with the bounds' aspect ratio along the split axis.
float evaluateCost(const BuildBounds& b, const Bounds3f& nodeBounds, int dim) {
  if (!(b.phi > 0)) return 0;  // no lights
  const float cosThetaO = std::cos(b.thetaO), sinThetaO = std::sin(b.thetaO);
  const float thetaW = std::min(b.thetaO + b.thetaE, kPi);
  const float mOmega = 2 * kPi * (1 - cosThetaO) +
                       kPi / 2 *
                           (2 * thetaW * sinThetaO - std::cos(b.thetaO - 2 * thetaW) -
                            2 * b.thetaO * sinThetaO + cosThetaO);
  const Vec3f d = nodeBounds.hi - nodeBounds.lo;
  const float kr = d[dim] > 0 ? maxComponent(d) / d[dim] : 1;
  return b.phi * mOmega * kr * surfaceArea(b.bounds);
}

// Octahedral encoding of a unit vector in 2 × 16 bits.
std::uint16_t quantizeSigned(float f) {
  return std::uint16_t(std::lround(std::clamp((f + 1) / 2, 0.f, 1.f) * 65535));
}
float dequantizeSigned(std::uint16_t q) { return -1 + float(q) * (2.f / 65535); }
void encodeOctahedral(Vec3f v, std::uint16_t out[2]) {
  v = v / (std::fabs(v.x) + std::fabs(v.y) + std::fabs(v.z));
  if (v.z >= 0) {
    out[0] = quantizeSigned(v.x), out[1] = quantizeSigned(v.y);
  } else {
    out[0] = quantizeSigned((1 - std::fabs(v.y)) * std::copysign(1.f, v.x));
    out[1] = quantizeSigned((1 - std::fabs(v.x)) * std::copysign(1.f, v.y));
  }
}
Vec3f decodeOctahedral(const std::uint16_t q[2]) {
  Vec3f v(dequantizeSigned(q[0]), dequantizeSigned(q[1]), 0);
  v.z = 1 - std::fabs(v.x) - std::fabs(v.y);
  if (v.z < 0) {
    const float x = v.x;
    v.x = (1 - std::fabs(v.y)) * std::copysign(1.f, x);
    v.y = (1 - std::fabs(x)) * std::copysign(1.f, v.y);
  }
  return normalize(v);
}

// Cosines in 15 bits, rounded down (a wider cone, a farther emission reach).
std::uint16_t quantizeCosDown(float c) {
  const float q = std::floor(std::clamp((c + 1) / 2, 0.f, 1.f) * 32767) - 1;
  return std::uint16_t(std::max(0.f, q));
}
float dequantizeCos(std::uint16_t q) { return q == 0 ? -1.f : float(q) * (2.f / 32767) - 1; }

// A 16-bit coordinate between the root's bounds lo and hi (exactly lo and hi at the ends).
float dequantizeBound(std::uint16_t q, float lo, float hi) {
  if (q == 65535) return hi;
  const float t = float(q) * (1.f / 65535);
  return (1 - t) * lo + t * hi;
}

}  // namespace

float BvhLightSampler::NodeBounds::importance(const Vec3f& p, const Vec3f& n) const {
  const float d2 = lengthSquared(p - center);
  // Inside the bounding sphere every direction and distance down to 0 is possible; the
  // distance is clamped to the radius (pbrt-v4 clamps too), so importance stays finite.
  if (d2 <= radius2) return std::min(phi / std::max(radius2, std::numeric_limits<float>::min()),
                                     std::numeric_limits<float>::max());
  const Vec3f wi = (p - center) / std::sqrt(d2);
  float cosThetaW = dot(w, wi);
  if (twoSided) cosThetaW = std::fabs(cosThetaW);
  const float sinThetaW = safeSqrt(1 - sqr(cosThetaW));
  // The cone of directions from the centre that the bounds subtend around p: half angle θb.
  const float cosThetaB = safeSqrt(1 - radius2 / d2), sinThetaB = std::sqrt(radius2 / d2);
  // θ' = max(0, θw − θo − θb): the smallest angle between an emitter normal and p.
  const float cosThetaX = cosSubClamped(sinThetaW, cosThetaW, sinThetaO, cosThetaO);
  const float sinThetaX = sinSubClamped(sinThetaW, cosThetaW, sinThetaO, cosThetaO);
  const float cosThetaP = cosSubClamped(sinThetaX, cosThetaX, sinThetaB, cosThetaB);
  if (cosThetaP <= cosThetaE) return 0;
  float result = phi * cosThetaP / d2;
  if (n.x != 0 || n.y != 0 || n.z != 0) {  // on a surface: the largest |cos θi| too
    const float cosThetaI = absDot(wi, n);
    const float sinThetaI = safeSqrt(1 - sqr(cosThetaI));
    result *= cosSubClamped(sinThetaI, cosThetaI, sinThetaB, cosThetaB);
  }
  return std::max(result, 0.f);
}

struct BvhLightSampler::BuildItem {
  BuildBounds bounds;
  Vec3f centroid;
  std::uint32_t light;  // in lights_
};

BvhLightSampler::BvhLightSampler(std::vector<const Light*> lights) {
  std::size_t maxIndex = 0;
  for (const Light* light : lights) maxIndex = std::max<std::size_t>(maxIndex, light->index);
  trails_.assign(lights.empty() ? 0 : maxIndex + 1, kNotSampled);
  std::vector<BuildItem> items;
  items.reserve(lights.size());
  for (const Light* light : lights) {
    const std::optional<LightBounds> b = light->bounds();
    if (!b) {
      infinite_.push_back(light);
      trails_[light->index] = kInfiniteLight;
    } else if (b->phi > 0) {
      const BuildBounds bb{b->bounds, b->phi, b->w, safeAcos(b->cosThetaO), safeAcos(b->cosThetaE),
                           b->twoSided};
      items.push_back({bb, (b->bounds.lo + b->bounds.hi) * 0.5f, std::uint32_t(lights_.size())});
      lights_.push_back(light);
      allBounds_.extend(b->bounds);
    }
  }
  if (items.empty()) return;
  nodes_.resize(2 * items.size() - 1);
  build(items.data(), std::uint32_t(items.size()), 0, 0, 0);
}

BvhLightSampler::BuildBounds BvhLightSampler::build(BuildItem* items, std::uint32_t count, std::uint32_t nodeIndex,
                                   std::uint64_t trail, int depth) {
  if (count == 1) {
    nodes_[nodeIndex] = {rounded(items[0].bounds), items[0].light, 1};
    trails_[lights_[items[0].light]->index] = trail;
    return items[0].bounds;
  }
  Bounds3f bounds, centroids;
  for (std::uint32_t i = 0; i < count; ++i) {
    bounds.extend(items[i].bounds.bounds);
    centroids.extend(items[i].centroid);
  }
  // pbrt-v4's split: the cheapest of kBuckets − 1 planes along each axis (a surface area and
  // orientation heuristic); median splits deep down or when every centroid coincides.
  std::uint32_t mid = count / 2;
  int bestDim = -1, bestSplit = 0;
  const Vec3f extent = centroids.hi - centroids.lo;
  if (depth < kMaxSahDepth) {
    float bestCost = std::numeric_limits<float>::infinity();
    for (int dim = 0; dim < 3; ++dim) {
      if (!(extent[dim] > 0)) continue;
      BuildBounds buckets[kBuckets];
      for (std::uint32_t i = 0; i < count; ++i) {
        const int b = std::min(
            kBuckets - 1,
            int(kBuckets * ((items[i].centroid[dim] - centroids.lo[dim]) / extent[dim])));
        extend(buckets[b], items[i].bounds);
      }
      BuildBounds above[kBuckets];  // above[k]: union of buckets k..
      above[kBuckets - 1] = buckets[kBuckets - 1];
      for (int k = kBuckets - 2; k >= 0; --k) {
        above[k] = buckets[k];
        extend(above[k], above[k + 1]);
      }
      BuildBounds below;
      for (int split = 1; split < kBuckets; ++split) {
        extend(below, buckets[split - 1]);
        if (!(below.phi > 0 && above[split].phi > 0)) continue;  // one side empty
        const float cost = evaluateCost(below, bounds, dim) + evaluateCost(above[split], bounds, dim);
        if (cost > 0 && cost < bestCost) bestCost = cost, bestDim = dim, bestSplit = split;
      }
    }
  }
  if (bestDim >= 0) {
    BuildItem* middle = std::partition(items, items + count, [&](const BuildItem& item) {
      const int b = std::min(
          kBuckets - 1, int(kBuckets * ((item.centroid[bestDim] - centroids.lo[bestDim]) /
                                        extent[bestDim])));
      return b < bestSplit;
    });
    mid = std::uint32_t(middle - items);
  }
  if (bestDim < 0 || mid == 0 || mid == count) {
    mid = count / 2;
    const int dim = extent.x >= extent.y && extent.x >= extent.z ? 0 : extent.y >= extent.z ? 1 : 2;
    std::nth_element(items, items + mid, items + count, [&](const BuildItem& a, const BuildItem& b) {
      return a.centroid[dim] < b.centroid[dim];
    });
  }
  // A subtree of m lights has 2m − 1 nodes, so the second child's index is known up front.
  const std::uint32_t second = nodeIndex + 2 * mid;
  BuildBounds left, right;
  auto buildLeft = [&] { left = build(items, mid, nodeIndex + 1, trail, depth + 1); };
  auto buildRight = [&] {
    right = build(items + mid, count - mid, second, trail | (std::uint64_t(1) << depth), depth + 1);
  };
  if (count >= kParallelBuild)
    tbb::parallel_invoke(buildLeft, buildRight);
  else
    buildLeft(), buildRight();
  extend(left, right);
  nodes_[nodeIndex] = {rounded(left), second, 0};
  return left;
}

BvhLightSampler::NodeBounds BvhLightSampler::rounded(const BuildBounds& b) const {
  // pbrt-v4's node layout: 16-bit bounds relative to the root's, an octahedral axis and 15-bit
  // cosines, all rounded outward so that a node's importance never drops below its lights'.
  struct {
    float phi = 0;
    std::uint16_t w[2] = {0, 0};
    std::uint16_t cosThetaO = 0, cosThetaE = 0;  // top bit of cosThetaO: two-sided
    std::uint16_t lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
  } c;
  c.phi = b.phi;
  encodeOctahedral(b.w, c.w);
  // Widen the normal cone by the angle the axis moved in quantization.
  const float thetaO = b.thetaO + angleBetween(b.w, decodeOctahedral(c.w)) + kConeMargin;
  c.cosThetaO = std::uint16_t(quantizeCosDown(thetaO >= kPi ? -1.f : std::cos(thetaO)) |
                              (b.twoSided ? 0x8000 : 0));
  c.cosThetaE = quantizeCosDown(b.thetaE >= kPi ? -1.f : std::cos(b.thetaE));
  for (int i = 0; i < 3; ++i) {
    const float extent = allBounds_.hi[i] - allBounds_.lo[i];
    if (!(extent > 0)) continue;  // every coordinate is lo = hi
    const float lo = (b.bounds.lo[i] - allBounds_.lo[i]) / extent * 65535;
    const float hi = (b.bounds.hi[i] - allBounds_.lo[i]) / extent * 65535;
    c.lo[i] = std::uint16_t(std::clamp(std::floor(lo) - 1, 0.f, 65535.f));
    c.hi[i] = std::uint16_t(std::clamp(std::ceil(hi) + 1, 0.f, 65535.f));
  }
  Bounds3f box;
  for (int i = 0; i < 3; ++i) {
    box.lo[i] = dequantizeBound(c.lo[i], allBounds_.lo[i], allBounds_.hi[i]);
    box.hi[i] = dequantizeBound(c.hi[i], allBounds_.lo[i], allBounds_.hi[i]);
  }
  NodeBounds n;
  n.center = (box.lo + box.hi) * 0.5f;
  n.radius2 = lengthSquared(box.hi - box.lo) / 4;
  n.w = decodeOctahedral(c.w);
  n.phi = c.phi;
  n.cosThetaO = dequantizeCos(c.cosThetaO & 0x7fff);
  n.sinThetaO = safeSqrt(1 - sqr(n.cosThetaO));
  n.cosThetaE = dequantizeCos(c.cosThetaE);
  n.twoSided = (c.cosThetaO & 0x8000) != 0;
  return n;
}

float BvhLightSampler::importance(const Node& node, const LightSampleContext& ctx) const {
  return node.bounds.importance(ctx.p, ctx.n);
}

float BvhLightSampler::firstChildProbability(std::uint32_t node,
                                             const LightSampleContext& ctx) const {
  const double i0 = importance(nodes_[node + 1], ctx);
  const double i1 = importance(nodes_[nodes_[node].childOrLight], ctx);
  return i0 + i1 > 0 ? float(i0 / (i0 + i1)) : -1.f;  // −1: neither child reaches ctx
}

float BvhLightSampler::pInfinite() const {
  return float(infinite_.size()) / float(infinite_.size() + (nodes_.empty() ? 0 : 1));
}

std::optional<SampledLight> BvhLightSampler::sample(const LightSampleContext& ctx, float u) const {
  const float pInf = pInfinite();
  if (u < pInf) {
    const std::size_t i =
        std::min(std::size_t(u / pInf * float(infinite_.size())), infinite_.size() - 1);
    return SampledLight{infinite_[i], pInf / float(infinite_.size())};
  }
  if (nodes_.empty()) return std::nullopt;
  u = std::min((u - pInf) / (1 - pInf), kOneMinusEpsilon);
  float pmf = 1 - pInf;
  std::uint32_t node = 0;
  if (nodes_[0].isLeaf) {
    if (!(importance(nodes_[0], ctx) > 0)) return std::nullopt;
  }
  while (!nodes_[node].isLeaf) {
    const float p0 = firstChildProbability(node, ctx);
    if (p0 < 0) return std::nullopt;
    if (u < p0) {
      u = std::min(u / p0, kOneMinusEpsilon);
      pmf *= p0;
      node = node + 1;
    } else {
      u = std::min((u - p0) / (1 - p0), kOneMinusEpsilon);
      pmf *= 1 - p0;
      node = nodes_[node].childOrLight;
    }
  }
  return SampledLight{lights_[nodes_[node].childOrLight], pmf};
}

float BvhLightSampler::pmf(const LightSampleContext& ctx, const Light& light) const {
  if (light.index >= trails_.size()) return 0;
  std::uint64_t trail = trails_[light.index];
  if (trail == kInfiniteLight) return pInfinite() / float(infinite_.size());
  if (trail == kNotSampled) return 0;
  float pmf = 1 - pInfinite();
  std::uint32_t node = 0;
  if (nodes_[0].isLeaf) return importance(nodes_[0], ctx) > 0 ? pmf : 0;
  while (!nodes_[node].isLeaf) {
    const float p0 = firstChildProbability(node, ctx);
    if (p0 < 0) return 0;
    if ((trail & 1) == 0) {
      pmf *= p0;
      node = node + 1;
    } else {
      pmf *= 1 - p0;
      node = nodes_[node].childOrLight;
    }
    trail >>= 1;
  }
  return pmf;
}

std::size_t BvhLightSampler::memoryBytes() const {
  return nodes_.capacity() * sizeof(Node) + trails_.capacity() * sizeof(std::uint64_t) +
         (lights_.capacity() + infinite_.capacity()) * sizeof(const Light*);
}

}  // namespace molten::render
