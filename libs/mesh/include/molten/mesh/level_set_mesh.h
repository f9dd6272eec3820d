#pragma once
// The zero crossing of an OpenVDB level set as a triangle mesh whose vertex normals are those of
// the implicit surface, so that a renderer shades it smooth instead of facet by facet.

#include <cstddef>

#include "molten/grid/vdb_fwd.h"
#include "molten/mesh/triangle_mesh.h"

namespace molten {

struct LevelSetMesh {
  TriangleMesh mesh;  // wound outward, with a unit normal per vertex
  // Vertices given the area-weighted normal because the gradient there pointed away from one of
  // their triangles' normals (a facet off the implicit surface, on features a voxel or two thick).
  std::size_t areaWeightedNormals = 0;
};

// Meshes the zero crossing of `levelSet` (an OpenVDB FloatGrid, negative inside) with OpenVDB's
// volumeToMesh (quads split in two) and gives each vertex the outward normal of the implicit
// surface: the normalised gradient of the level set's trilinear interpolant by central
// differences one voxel apart (equal to the trilinear interpolation of the grid's
// central-difference gradients, so it varies continuously over the surface). Triangles are wound
// so that their normals point out, like the gradient. A vertex normal must make an angle below
// 90° with the normal of each of its triangles, so that a normal interpolated across a triangle
// stays on the triangle's outer side (a renderer turns the geometric normal toward it): where the
// gradient does not, the area-weighted normal of vertexNormals stands in (which does, unless the
// surface folds by more than 90° at the vertex). Throws std::invalid_argument for a grid that is
// not a float level set.
LevelSetMesh meshLevelSet(const openvdb::GridBase& levelSet);

}  // namespace molten
