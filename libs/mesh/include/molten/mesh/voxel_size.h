#pragma once
// How coarse the voxels may be: given directly, as a resolution across the mesh's largest extent,
// or from a pbrt-v4 camera's pixel footprint at the point of the mesh nearest to it.

#include <filesystem>
#include <vector>

#include "molten/core/matrix4.h"
#include "molten/core/vec.h"
#include "molten/mesh/triangle_mesh.h"

namespace molten {

double voxelSizeForResolution(const TriangleMesh& mesh, int voxelsAcross);

struct PbrtCamera {
  Vec3d position;          // in world space
  double fovDegrees = 90;  // pbrt-v4: on the shorter image axis
  int xResolution = 1280, yResolution = 720;
  // The transforms (world from object) in force at each Shape "plymesh" that names the mesh
  // given to readPbrtCamera; just the identity when none was given.
  std::vector<Matrix4> meshPlacements{identityMatrix()};
};

// Deliberately minimal (the renderer has the full scene parser): reads the transform directives
// LookAt, Transform, ConcatTransform, Translate, Scale, Rotate and Identity, `Camera
// "perspective"` with "float fov", and `Film` with "integer xresolution/yresolution"; other
// directives are skipped with their parameters. Without `mesh` reading stops at WorldBegin. With
// it, the world block is read too (AttributeBegin/End, TransformBegin/End, CoordinateSystem and
// CoordSysTransform), and every Shape "plymesh" whose file is `mesh` (relative names resolved
// against the scene's folder) adds the transform in force there to meshPlacements. InputErrors:
// Include, Import, ActiveTransform, a camera other than perspective, the mesh inside
// ObjectBegin/End or no Shape naming it, each with the scene's file (and line).
PbrtCamera readPbrtCamera(const std::filesystem::path& scene,
                          const std::filesystem::path& mesh = {});

// World-space width of one pixel at `distance` from the camera (at the image centre).
double pixelFootprint(const PbrtCamera& camera, double distance);

// A voxel, in the mesh's own units, that the camera sees `pixelsPerVoxel` pixels wide at the
// mesh vertex nearest to it, for each of camera.meshPlacements (the smallest of them): the
// world footprint there divided by the largest stretch of the placement's axes.
double voxelSizeForCamera(const PbrtCamera& camera, const TriangleMesh& mesh, double pixelsPerVoxel);

}  // namespace molten
