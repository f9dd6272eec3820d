#pragma once
// Up-front memory checks: the scene's big parts (grids, meshes) are estimated from file headers
// before they are read, the film from its resolution, and a render whose total would exceed the
// limit is refused with the estimate instead of being started and killed.

#include <cstdint>
#include <string>

#include "molten/core/error.h"

namespace molten::render {

class MemoryBudget {
 public:
  explicit MemoryBudget(std::uint64_t limitBytes = 0) : limit_(limitBytes) {}  // 0: no limit

  // Add what `what` will need; throw InputError at `where` when the total exceeds the limit.
  void addGrid(double bytes, const FileLocation& where, const std::string& what);
  void addGeometry(double bytes, const FileLocation& where, const std::string& what);
  // Throws InputError when `filmBytes` on top of the grids and geometry exceed `limitBytes`.
  void requireFilm(double filmBytes, std::uint64_t limitBytes, const std::string& what) const;

  double gridBytes() const { return grids_; }
  double geometryBytes() const { return geometry_; }

 private:
  void check(const FileLocation& where, const std::string& what, double film,
             std::uint64_t limit) const;
  std::uint64_t limit_;
  double grids_ = 0, geometry_ = 0;
};

// Bytes of a triangle mesh with its share of the BVH and lights (a rough upper estimate).
double triangleMeshBytes(std::size_t vertices, std::size_t triangles);
// Bytes of one ObjectInstance: its record (two 4x4 matrices), Embree's instance and its share
// of the top-level BVH; the object's own geometry is counted once, at its shapes.
double objectInstanceBytes();

}  // namespace molten::render
