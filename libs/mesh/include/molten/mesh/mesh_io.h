#pragma once
// Reading and writing triangle meshes through OpenMesh: PLY, OBJ, OFF and STL, ASCII or binary.

#include <filesystem>

#include "molten/mesh/triangle_mesh.h"

namespace molten {

// Reads every vertex and polygon as stored, so that defects survive for checkMesh(): faces are
// not merged, dropped or repaired. Polygons with more than three corners are triangulated as
// fans. An unreadable file, an unknown format or a file without faces is an InputError.
TriangleMesh readMesh(const std::filesystem::path& file);

// Writes `mesh` atomically: binary little-endian PLY for .ply, ASCII for .obj, .off and .stl;
// its vertex normals too when it has them (PLY nx/ny/nz, OBJ vn; OFF and STL go without).
void writeMesh(const std::filesystem::path& file, const TriangleMesh& mesh);

}  // namespace molten
