#include "light_bvh.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <experimental/simd>
#include <limits>

namespace molten::render {
namespace {

constexpr std::uint64_t kInfiniteLight = ~std::uint64_t(0);  // trails_ entries that are no trail
constexpr std::uint64_t kNotSampled = ~std::uint64_t(0) - 1;
constexpr int kBuckets = 12;
// Levels of SAH splits; below them, median splits, which quarter the lights at every level:
// at most 32 levels, so 64 bits of trail, for up to 2^24 lights.
constexpr int kMaxSahDepth = 20;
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
  const float mOmega =
      2 * kPi * (1 - cosThetaO) + kPi / 2 *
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

struct BvhLightSampler::BuildItem {
  BuildBounds bounds;
  Vec3f centroid;
  std::uint32_t light;  // in lights_
};

namespace {

using BuildItem = BvhLightSampler::BuildItem;
using Node = BvhLightSampler::Node;
constexpr int kWidth = BvhLightSampler::kWidth;

// Splits items in two (pbrt-v4's split: the cheapest of kBuckets − 1 planes along each axis, a
// surface area and orientation heuristic; median splits deep down or when every centroid
// coincides) and returns the size of the first part, 0 < size < count.
std::uint32_t split(BuildItem* items, std::uint32_t count, int depth) {
  Bounds3f bounds, centroids;
  for (std::uint32_t i = 0; i < count; ++i) {
    bounds.extend(items[i].bounds.bounds);
    centroids.extend(items[i].centroid);
  }
  std::uint32_t mid = count / 2;
  int bestDim = -1, bestSplit = 0;
  const Vec3f extent = centroids.hi - centroids.lo;
  if (depth < kMaxSahDepth) {
    float bestCost = std::numeric_limits<float>::infinity();
    for (int dim = 0; dim < 3; ++dim) {
      if (!(extent[dim] > 0)) continue;
      BuildBounds buckets[kBuckets];
      for (std::uint32_t i = 0; i < count; ++i) {
        const int b =
            std::min(kBuckets - 1,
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
      for (int plane = 1; plane < kBuckets; ++plane) {
        extend(below, buckets[plane - 1]);
        if (!(below.phi > 0 && above[plane].phi > 0)) continue;  // one side empty
        const float cost =
            evaluateCost(below, bounds, dim) + evaluateCost(above[plane], bounds, dim);
        if (cost > 0 && cost < bestCost) bestCost = cost, bestDim = dim, bestSplit = plane;
      }
    }
  }
  if (bestDim >= 0) {
    BuildItem* middle = std::partition(items, items + count, [&](const BuildItem& item) {
      const int b = std::min(
          kBuckets - 1,
          int(kBuckets * ((item.centroid[bestDim] - centroids.lo[bestDim]) / extent[bestDim])));
      return b < bestSplit;
    });
    mid = std::uint32_t(middle - items);
  }
  if (bestDim < 0 || mid == 0 || mid == count) {
    mid = count / 2;
    const int dim = extent.x >= extent.y && extent.x >= extent.z ? 0 : extent.y >= extent.z ? 1 : 2;
    std::nth_element(
        items, items + mid, items + count,
        [&](const BuildItem& a, const BuildItem& b) { return a.centroid[dim] < b.centroid[dim]; });
  }
  return mid;
}

namespace stdx = std::experimental;
using Lanes = stdx::simd<float, stdx::simd_abi::deduce_t<float, kWidth>>;  // one per child

inline Lanes load(const float* values) { return Lanes(values, stdx::vector_aligned); }

// cos(max(0, θa − θb)) and sin(max(0, θa − θb)) from the angles' sines and cosines.
// (inline: GCC at -O2 otherwise calls them, a twentieth of a sample + pmf)
inline Lanes cosSubClamped(const Lanes& sinA, const Lanes& cosA, const Lanes& sinB,
                           const Lanes& cosB) {
  Lanes c = cosA * cosB + sinA * sinB;
  stdx::where(cosA > cosB, c) = 1.f;
  return c;
}
inline Lanes sinSubClamped(const Lanes& sinA, const Lanes& cosA, const Lanes& sinB,
                           const Lanes& cosB) {
  Lanes s = sinA * cosB - cosA * sinB;
  stdx::where(cosA > cosB, s) = 0.f;
  return s;
}
inline Lanes sinFromCos(const Lanes& c) { return stdx::sqrt(stdx::max(Lanes(0.f), 1.f - c * c)); }

// Per child of `node`, an upper bound of phi·cos θ'/d² · |cos θi| over its emitters seen from
// p (surface normal n, or zero off surfaces): zero only where none of them can reach p. Returns
// the sum, in double so that children with the clamped importance of a point inside their
// bounds do not add up to infinity.
double childImportances(const Node& node, const LightSampleContext& ctx, float* importance) {
  const Lanes dx = ctx.p.x - load(node.centerX), dy = ctx.p.y - load(node.centerY),
              dz = ctx.p.z - load(node.centerZ);
  const Lanes d2 = dx * dx + dy * dy + dz * dz;
  const Lanes invD = 1.f / stdx::sqrt(d2);
  const Lanes wiX = dx * invD, wiY = dy * invD, wiZ = dz * invD;
  const Lanes signedPhi = load(node.phi), phi = stdx::abs(signedPhi);
  Lanes cosThetaW = load(node.wX) * wiX + load(node.wY) * wiY + load(node.wZ) * wiZ;
  stdx::where(signedPhi < 0.f, cosThetaW) = stdx::abs(cosThetaW);  // two-sided
  const Lanes sinThetaW = sinFromCos(cosThetaW);
  // The cone of directions from the centre that the bounds subtend around p: half angle θb.
  const Lanes radius = load(node.radius);
  const Lanes sinThetaB = radius * invD, cosThetaB = sinFromCos(sinThetaB);
  // θ' = max(0, θw − θo − θb): the smallest angle between an emitter normal and p.
  const Lanes cosThetaO = load(node.cosThetaO), sinThetaO = load(node.sinThetaO);
  const Lanes cosThetaX = cosSubClamped(sinThetaW, cosThetaW, sinThetaO, cosThetaO);
  const Lanes sinThetaX = sinSubClamped(sinThetaW, cosThetaW, sinThetaO, cosThetaO);
  const Lanes cosThetaP = cosSubClamped(sinThetaX, cosThetaX, sinThetaB, cosThetaB);
  Lanes result = phi * cosThetaP * (invD * invD);
  if (ctx.n.x != 0 || ctx.n.y != 0 || ctx.n.z != 0) {  // on a surface: the largest |cos θi| too
    const Lanes cosThetaI = stdx::abs(wiX * ctx.n.x + wiY * ctx.n.y + wiZ * ctx.n.z);
    result *= cosSubClamped(sinFromCos(cosThetaI), cosThetaI, sinThetaB, cosThetaB);
  }
  result = stdx::max(result, Lanes(0.f));
  stdx::where(cosThetaP <= load(node.cosThetaE), result) = 0.f;
  // Inside the bounding sphere every direction and distance down to 0 is possible; the
  // distance is clamped to the radius (pbrt-v4 clamps too), so importance stays finite. The
  // lanes computed above are meaningless (NaN where p is the centre) and replaced.
  const Lanes radius2 = radius * radius;
  const auto inside = d2 <= radius2;
  if (stdx::any_of(inside))
    stdx::where(inside, result) =
        stdx::min(phi / stdx::max(radius2, Lanes(std::numeric_limits<float>::min())),
                  Lanes(std::numeric_limits<float>::max()));
  result.copy_to(importance, stdx::vector_aligned);
  double total = 0;
  for (int k = 0; k < kWidth; ++k) total += importance[k];
  return total;
}

// The probability of descending to child `k` (sample() and pmf() share it bit for bit).
float share(const float* importance, int k, double total) {
  return float(double(importance[k]) / total);
}

}  // namespace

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
      const BuildBounds bb{b->bounds,  b->phi, b->w, safeAcos(b->cosThetaO), safeAcos(b->cosThetaE),
                           b->twoSided};
      items.push_back({bb, (b->bounds.lo + b->bounds.hi) * 0.5f, std::uint32_t(lights_.size())});
      lights_.push_back(light);
      allBounds_.extend(b->bounds);
    }
  }
  if (items.empty()) return;
  // Every node has at least two children, except a root over a single light. Node indices come
  // from a shared counter, so their order depends on the parallel build's scheduling; the tree,
  // and so every probability, does not.
  nodes_.resize(std::max<std::size_t>(1, items.size() - 1));
  std::atomic<std::uint32_t> nodesUsed = 1;
  build(items.data(), std::uint32_t(items.size()), 0, 0, 0, nodesUsed);
  nodes_.resize(nodesUsed);
  nodes_.shrink_to_fit();
}

BvhLightSampler::BuildBounds BvhLightSampler::build(BuildItem* items, std::uint32_t count,
                                                    std::uint32_t nodeIndex, std::uint64_t trail,
                                                    int depth,
                                                    std::atomic<std::uint32_t>& nodesUsed) {
  // Up to kWidth children: binary splits of the part with the most lights until there are
  // kWidth parts or only single lights (a binary tree collapsed by expanding its largest
  // children). Part k is items [begin[k], begin[k + 1]).
  std::uint32_t begin[kWidth + 1] = {0, count};
  int parts = 1;
  while (parts < kWidth) {
    int largest = 0;
    for (int k = 1; k < parts; ++k)
      if (begin[k + 1] - begin[k] > begin[largest + 1] - begin[largest]) largest = k;
    const std::uint32_t size = begin[largest + 1] - begin[largest];
    if (size < 2) break;
    std::copy_backward(begin + largest + 1, begin + parts + 1, begin + parts + 2);
    begin[largest + 1] = begin[largest] + split(items + begin[largest], size, depth);
    ++parts;
  }
  std::uint32_t child[kWidth] = {};
  for (int k = 0; k < parts; ++k)
    child[k] = begin[k + 1] - begin[k] == 1 ? kLeaf | items[begin[k]].light : nodesUsed++;
  BuildBounds bounds[kWidth];
  auto buildPart = [&](int k) {
    const std::uint64_t slotTrail = trail | (std::uint64_t(k) << (depth * kLevelBits));
    if (child[k] & kLeaf) {
      bounds[k] = items[begin[k]].bounds;
      trails_[lights_[items[begin[k]].light]->index] = slotTrail;
    } else {
      bounds[k] = build(items + begin[k], begin[k + 1] - begin[k], child[k], slotTrail, depth + 1,
                        nodesUsed);
    }
  };
  if (count >= kParallelBuild)
    tbb::parallel_for(0, parts, buildPart);
  else
    for (int k = 0; k < parts; ++k) buildPart(k);
  BuildBounds all;
  for (int k = 0; k < parts; ++k) {
    setChild(nodes_[nodeIndex], k, bounds[k], child[k]);
    extend(all, bounds[k]);
  }
  return all;
}

void BvhLightSampler::setChild(Node& node, int slot, const BuildBounds& b,
                               std::uint32_t child) const {
  // pbrt-v4's node layout: 16-bit bounds relative to the root's, an octahedral axis and 15-bit
  // cosines, all rounded outward so that a child's importance never drops below its lights'.
  std::uint16_t w[2];
  encodeOctahedral(b.w, w);
  const Vec3f axis = decodeOctahedral(w);
  // Widen the normal cone by the angle the axis moved in quantization.
  const float thetaO = b.thetaO + angleBetween(b.w, axis) + kConeMargin;
  const float cosThetaO = dequantizeCos(quantizeCosDown(thetaO >= kPi ? -1.f : std::cos(thetaO)));
  Bounds3f box;
  for (int i = 0; i < 3; ++i) {
    const float extent = allBounds_.hi[i] - allBounds_.lo[i];
    if (!(extent > 0)) {  // every coordinate is lo = hi
      box.lo[i] = box.hi[i] = allBounds_.lo[i];
      continue;
    }
    const float lo = (b.bounds.lo[i] - allBounds_.lo[i]) / extent * 65535;
    const float hi = (b.bounds.hi[i] - allBounds_.lo[i]) / extent * 65535;
    box.lo[i] = dequantizeBound(std::uint16_t(std::clamp(std::floor(lo) - 1, 0.f, 65535.f)),
                                allBounds_.lo[i], allBounds_.hi[i]);
    box.hi[i] = dequantizeBound(std::uint16_t(std::clamp(std::ceil(hi) + 1, 0.f, 65535.f)),
                                allBounds_.lo[i], allBounds_.hi[i]);
  }
  const Vec3f center = (box.lo + box.hi) * 0.5f;
  node.centerX[slot] = center.x, node.centerY[slot] = center.y, node.centerZ[slot] = center.z;
  node.radius[slot] = length(box.hi - box.lo) / 2;
  node.wX[slot] = axis.x, node.wY[slot] = axis.y, node.wZ[slot] = axis.z;
  node.phi[slot] = b.twoSided ? -b.phi : b.phi;
  node.cosThetaO[slot] = cosThetaO;
  node.sinThetaO[slot] = safeSqrt(1 - sqr(cosThetaO));
  node.cosThetaE[slot] =
      dequantizeCos(quantizeCosDown(b.thetaE >= kPi ? -1.f : std::cos(b.thetaE)));
  node.child[slot] = child;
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
  constexpr double kBelowOne = 0x1.fffffffffffffp-1;
  double v = std::min(double(u - pInf) / (1 - pInf), kBelowOne);  // remapped at every level
  float pmf = 1 - pInf;
  std::uint32_t node = 0;
  for (;;) {
    alignas(64) float importance[kWidth];
    const double total = childImportances(nodes_[node], ctx, importance);
    if (!(total > 0)) return std::nullopt;  // no light below reaches ctx
    // The child whose share of [0, total) holds v·total (the last reachable one if rounding
    // puts v·total past them all).
    const double target = v * total;
    double below = 0;
    int chosen = 0;
    for (int k = 0; k < kWidth; ++k) {
      if (!(importance[k] > 0)) continue;
      chosen = k;
      if (target < below + importance[k]) break;
      below += importance[k];
    }
    pmf *= share(importance, chosen, total);
    const std::uint32_t child = nodes_[node].child[chosen];
    if (child & kLeaf) return SampledLight{lights_[child & ~kLeaf], pmf};
    v = std::clamp((target - below) / importance[chosen], 0.0, kBelowOne);
    node = child;
  }
}

float BvhLightSampler::pmf(const LightSampleContext& ctx, const Light& light) const {
  if (light.index >= trails_.size()) return 0;
  std::uint64_t trail = trails_[light.index];
  if (trail == kInfiniteLight) return pInfinite() / float(infinite_.size());
  if (trail == kNotSampled) return 0;
  float pmf = 1 - pInfinite();
  std::uint32_t node = 0;
  for (;;) {
    alignas(64) float importance[kWidth];
    const double total = childImportances(nodes_[node], ctx, importance);
    const int k = int(trail & (kWidth - 1));
    if (!(importance[k] > 0)) return 0;
    pmf *= share(importance, k, total);
    const std::uint32_t child = nodes_[node].child[k];
    if (child & kLeaf) return pmf;
    node = child;
    trail >>= kLevelBits;
  }
}

std::size_t BvhLightSampler::memoryBytes() const {
  return nodes_.capacity() * sizeof(Node) + trails_.capacity() * sizeof(std::uint64_t) +
         (lights_.capacity() + infinite_.capacity()) * sizeof(const Light*);
}

}  // namespace molten::render
