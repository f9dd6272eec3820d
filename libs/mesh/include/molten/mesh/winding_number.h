#pragma once
// The generalized winding number (Jacobson et al. 2013): 1 inside a closed outward mesh, 0
// outside, a smooth value in between near holes - an inside test that open meshes still answer.

#include <cstdint>
#include <memory>

#include "molten/mesh/triangle_mesh.h"

namespace molten {

// Exact: the sum of all triangles' signed solid angles seen from p, O(triangles).
double windingNumber(const TriangleMesh& mesh, const Vec3d& p);

// Fast (Barill et al. 2018, first order): a tree over the triangles; a cluster farther than
// `accuracy` times its radius counts as one dipole, nearer ones are summed exactly.
// O(log triangles) per query away from the surface. Keeps a reference to `mesh`.
class FastWindingNumber {
 public:
  explicit FastWindingNumber(const TriangleMesh& mesh, double accuracy = 3.0);
  ~FastWindingNumber();
  FastWindingNumber(const FastWindingNumber&) = delete;
  FastWindingNumber& operator=(const FastWindingNumber&) = delete;

  double operator()(const Vec3d& p) const;

 private:
  struct Tree;
  std::unique_ptr<Tree> tree_;
};

}  // namespace molten
