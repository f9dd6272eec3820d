#include "memory_budget.h"

#include "molten/core/peak_memory.h"

namespace molten::render {

void MemoryBudget::addGrid(double bytes, const FileLocation& where, const std::string& what) {
  grids_ += bytes;
  check(where, what, 0, limit_);
}

void MemoryBudget::addGeometry(double bytes, const FileLocation& where, const std::string& what) {
  geometry_ += bytes;
  check(where, what, 0, limit_);
}

void MemoryBudget::requireFilm(double filmBytes, std::uint64_t limitBytes,
                               const std::string& what) const {
  check(FileLocation{}, what, filmBytes, limitBytes);
}

void MemoryBudget::check(const FileLocation& where, const std::string& what, double film,
                         std::uint64_t limit) const {
  const double total = grids_ + geometry_ + film;
  if (limit == 0 || total <= double(limit)) return;
  const std::string message = what + " would bring the render to about " + formatBytes(total) +
                              " (grids " + formatBytes(grids_) + ", geometry " +
                              formatBytes(geometry_) + ", film " + formatBytes(film) +
                              "), more than the memory limit of " + formatBytes(double(limit)) +
                              " (--max-memory; default: the available memory)";
  if (where.file.empty()) throw InputError(message);
  throw InputError(where, message);
}

double triangleMeshBytes(std::size_t vertices, std::size_t triangles) {
  // Vertices: position, normal, uv, Embree's copy. Triangles: indices, Embree's copy, BVH nodes
  // (Embree's high-quality BVH4 takes about 40-60 bytes a triangle), an area light when emissive.
  return double(vertices) * 48 + double(triangles) * 160;
}

double objectInstanceBytes() { return 1024; }

}  // namespace molten::render
