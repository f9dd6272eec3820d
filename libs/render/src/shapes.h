#pragma once
// Shapes in world space (or in an object's space, accel.h): triangle meshes (from trianglemesh, plymesh, bilinearmesh, loopsubdiv,
// and finely tessellated disks and cylinders) and exact spheres, and the surface point a ray hit
// on them.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <variant>
#include <vector>

#include "geometry.h"
#include "memory_budget.h"
#include "params.h"

namespace molten::render {

class Material;
class VolumeEmitter;
template <class T>
class Texture;

struct TriangleMesh {
  std::vector<Vec3f> p;
  std::vector<Vec3f> n;   // per-vertex shading normals, or empty
  std::vector<Vec2f> uv;  // per-vertex texture coordinates, or empty
  std::vector<std::uint32_t> indices;
  bool flipNormals = false;  // ReverseOrientation xor a handedness-swapping transform

  std::size_t triangleCount() const { return indices.size() / 3; }
  float area(std::uint32_t tri) const;
  // Texture coordinates at barycentrics (b1, b2) of a triangle (pbrt-v4's default (0,0), (1,0),
  // (1,1) without "uv").
  Vec2f uvAt(std::uint32_t tri, float b1, float b2) const;
  // Geometric normal of a triangle, oriented as pbrt-v4 orients it.
  Vec3f normal(std::uint32_t tri) const;
};

struct Sphere {
  Vec3f center;
  float radius = 1;
  bool reverseOrientation = false;
  float area() const { return 4 * kPi * radius * radius; }
  // pbrt-v4's sphere uv at the point in unit direction `d` from the centre.
  static Vec2f uvAt(const Vec3f& d);
};

// A surface point: position with its rounding-error bound, geometric and shading normals.
struct SurfaceInteraction {
  Vec3f p, pError;
  Vec3f n, ns;  // unit; n is the oriented geometric normal
  Vec2f uv;
  Vec3f spawnOrigin(const Vec3f& w) const { return offsetRayOrigin(p, pError, n, w); }
};

// The partial derivatives at a surface point that bump and normal mapping need, as pbrt-v4
// defines them: of the (u, v) parametrisation, and of the shading geometry (for meshes with
// vertex normals the shading dp/du lies in the shading normal's tangent plane and dp/dv is
// their cross product, so their lengths are both |dp/du| sin θ).
struct SurfacePartials {
  Vec3f dpdu, dpdv;
  Vec3f dpdus, dpdvs, dndus, dndvs;
};

// pbrt-v4's stochastic alpha test: whether a surface point of alpha `a` is there, for a random
// decision `hash` (its top 24 bits a uniform number u: there when u <= a).
inline bool alphaKeeps(float a, std::uint64_t hash) {
  if (a >= 1) return true;
  if (a <= 0) return false;
  return float(hash >> 40) * 0x1p-24f <= a;
}

struct Shape {
  std::variant<TriangleMesh, Sphere> geometry;
  const Material* material = nullptr;     // nullptr: "interface", no surface scattering
  // pbrt-v4's "alpha": where it is below 1 rays pass through (stochastically, see Accel);
  // nullptr when the shape is opaque.
  std::shared_ptr<const Texture<float>> alpha;
  std::int64_t firstLight = -1;           // index of the light of primitive 0, if emissive
  const VolumeEmitter* volume = nullptr;  // the emission inside, for AreaLightSource "volume"
  FileLocation where;

  std::size_t primitiveCount() const;
  float area(std::uint32_t prim) const;
  Bounds3f bounds() const;
  // The hit point; texture coordinates only when `withUv` (a sphere's cost two arc functions).
  SurfaceInteraction interaction(std::uint32_t prim, float u, float v, const Vec3f& rayOrigin,
                                 const Vec3f& rayDir, float t, bool withUv = true) const;
  // The partial derivatives at `si`, a point on primitive `prim` (from interaction()).
  SurfacePartials partials(std::uint32_t prim, const SurfaceInteraction& si) const;
};

// Builds a shape from a Shape directive; `transform` maps object to world space and
// `reverseOrientation` is the graphics state's flag. Relative file names resolve against `dir`.
Shape createShape(const std::string& type, const ParamList& params, const FileLocation& where,
                  const Transform& transform, bool reverseOrientation,
                  const std::filesystem::path& dir, MemoryBudget* memory = nullptr);

// Reads a PLY mesh (ASCII or binary, triangles and quads) into object space.
TriangleMesh readPly(const std::filesystem::path& file, const FileLocation& where);
// The bytes readPly's mesh will need (triangleMeshBytes), from the header's element counts.
double plyMemoryEstimate(const std::filesystem::path& file, const FileLocation& where);

}  // namespace molten::render
