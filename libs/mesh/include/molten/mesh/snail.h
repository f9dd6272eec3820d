#pragma once
// A procedural glass snail: a shell swept along a logarithmic spiral plus a foot, neck, head and
// eye stalks, all unioned as one OpenVDB level set and meshed with volumeToMesh, so the result is
// a single closed, manifold, outward-oriented triangle mesh without interpenetrating parts, with
// the implicit surface's normals at its vertices (meshLevelSet).

#include <cstddef>

#include "molten/grid/vdb_fwd.h"
#include "molten/mesh/triangle_mesh.h"

namespace molten {

struct SnailOptions {
  double length = 1.0;                  // tail to eye tips along +x; y is up
  double turns = 3.0;                   // whorls of the shell
  std::size_t targetTriangles = 120000;
};

struct Snail {
  TriangleMesh mesh;     // with vertex normals
  double voxelSize = 0;  // of the level set it was meshed from
  GridPtr levelSet;      // that level set (an OpenVDB FloatGrid, negative inside)
  std::size_t areaWeightedNormals = 0;  // normals not the gradient's (see LevelSetMesh)
};

// The voxel size is searched so the triangle count lands within a few percent of the target.
// Throws std::invalid_argument for parameters out of range.
Snail makeSnail(const SnailOptions& options);

}  // namespace molten
