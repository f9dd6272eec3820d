#pragma once
// Shapes in world space (or in an object's space, accel.h): triangle meshes (from trianglemesh, plymesh, bilinearmesh, loopsubdiv,
// and finely tessellated disks and cylinders) and exact spheres, and the surface point a ray hit
// on them.

#include <cstdint>
#include <filesystem>
#include <variant>
#include <vector>

#include "geometry.h"
#include "memory_budget.h"
#include "params.h"

namespace molten::render {

class Material;
class VolumeEmitter;

struct TriangleMesh {
  std::vector<Vec3f> p;
  std::vector<Vec3f> n;   // per-vertex shading normals, or empty
  std::vector<Vec2f> uv;  // per-vertex texture coordinates, or empty
  std::vector<std::uint32_t> indices;
  bool flipNormals = false;  // ReverseOrientation xor a handedness-swapping transform

  std::size_t triangleCount() const { return indices.size() / 3; }
  float area(std::uint32_t tri) const;
  // Geometric normal of a triangle, oriented as pbrt-v4 orients it.
  Vec3f normal(std::uint32_t tri) const;
};

struct Sphere {
  Vec3f center;
  float radius = 1;
  bool reverseOrientation = false;
  float area() const { return 4 * kPi * radius * radius; }
};

// A surface point: position with its rounding-error bound, geometric and shading normals.
struct SurfaceInteraction {
  Vec3f p, pError;
  Vec3f n, ns;  // unit; n is the oriented geometric normal
  Vec2f uv;
  Vec3f spawnOrigin(const Vec3f& w) const { return offsetRayOrigin(p, pError, n, w); }
};

struct Shape {
  std::variant<TriangleMesh, Sphere> geometry;
  const Material* material = nullptr;     // nullptr: "interface", no surface scattering
  std::int64_t firstLight = -1;           // index of the light of primitive 0, if emissive
  const VolumeEmitter* volume = nullptr;  // the emission inside, for AreaLightSource "volume"
  FileLocation where;

  std::size_t primitiveCount() const;
  float area(std::uint32_t prim) const;
  Bounds3f bounds() const;
  // The hit point; texture coordinates only when `withUv` (a sphere's cost two arc functions).
  SurfaceInteraction interaction(std::uint32_t prim, float u, float v, const Vec3f& rayOrigin,
                                 const Vec3f& rayDir, float t, bool withUv = true) const;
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
