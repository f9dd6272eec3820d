#pragma once
// A closed mesh's interior as a sparse OpenVDB grid: a narrow band of exact signed distance just
// inside the surface (as deep as the emission rules need) and constant tiles for the deep interior.

#include <cstdint>

#include "molten/grid/vdb_fwd.h"
#include "molten/mesh/triangle_mesh.h"

namespace molten {

struct VoxelizeOptions {
  double voxelSize = 0;  // world units (the mesh's object space)
  // Depth below the surface, in world units, down to which the exact signed distance is kept;
  // deeper voxels hold -depth. At least two voxels are always kept for the sign.
  double exactDepth = 0;
  // Inside test by generalized winding number instead of OpenVDB's sign flood fill: slower, but
  // well defined for open or non-manifold meshes (voxels with a winding number near 1/2 count as
  // ambiguous).
  bool windingNumber = false;
  bool quiet = false;  // no progress bar
  // > 0: voxelizeInterior refuses (InputError with the estimate) before it starts when
  // voxelizeMemoryEstimate exceeds this many bytes.
  std::uint64_t maxMemoryBytes = 0;
  int emissionFloats = 1;  // floats a voxel of the emission grid made from the interior (1 or 3)
};

// Peak bytes of voxelizeInterior and of the emission grid made from it, from the mesh's area,
// volume and bounds: the exact band (depth + 2 voxels thick) fills about area / (8 h)^2 leaves of
// 8^3 voxels per 8 voxels of thickness, each held in the distance, index, mask and interior
// grids (the deep interior is tiles there); the emission grid has a voxel for every interior
// voxel (volume / h^3, the bounding box's for the winding-number test, which also queries
// every 8^3 block of it), plus each grid's internal nodes over the bounds. Infinite when the
// bounds span more than 2^30 voxels.
double voxelizeMemoryEstimate(const TriangleMesh& mesh, const VoxelizeOptions& options);

struct Interior {
  // FloatGrid "distance": active exactly at the voxels whose centres lie inside the mesh, value =
  // signed distance to the surface (negative) clamped at -depth; deep interior as active tiles.
  GridPtr distance;
  double depth = 0;                  // the clamp, world units
  std::uint64_t ambiguousVoxels = 0; // winding-number test only: 1/4 < w < 3/4
};

// Throws InputError when no voxel centre falls inside the mesh (voxel too coarse or flat mesh).
Interior voxelizeInterior(const TriangleMesh& mesh, const VoxelizeOptions& options);

}  // namespace molten
