#pragma once
// How coarse the voxels may be: given directly, as a resolution across the mesh's largest extent,
// or from a pbrt-v4 camera's pixel footprint at the point of the mesh nearest to it.

#include <filesystem>

#include "molten/core/vec.h"
#include "molten/mesh/triangle_mesh.h"

namespace molten {

double voxelSizeForResolution(const TriangleMesh& mesh, int voxelsAcross);

struct PbrtCamera {
  Vec3d position;          // in world space
  double fovDegrees = 90;  // pbrt-v4: on the shorter image axis
  int xResolution = 1280, yResolution = 720;
};

// Deliberately minimal (the renderer has the full scene parser): reads, before WorldBegin, the
// transform directives LookAt, Transform, ConcatTransform, Translate, Scale, Rotate and Identity,
// `Camera "perspective"` with "float fov", and `Film` with "integer xresolution/yresolution";
// every other directive before WorldBegin is skipped with its parameters, and reading stops at
// WorldBegin. Include, Import and the named coordinate-system directives are InputErrors, as is a
// camera other than perspective.
PbrtCamera readPbrtCamera(const std::filesystem::path& scene);

// World-space width of one pixel at `distance` from the camera (at the image centre).
double pixelFootprint(const PbrtCamera& camera, double distance);

// A voxel as wide as `pixelsPerVoxel` pixels at the mesh vertex nearest to the camera, with the
// mesh in the scene's world space as it is (no object transform).
double voxelSizeForCamera(const PbrtCamera& camera, const TriangleMesh& mesh, double pixelsPerVoxel);

}  // namespace molten
