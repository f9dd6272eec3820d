#pragma once
// pbrt-v4's Shape "loopsubdiv": Loop subdivision of a triangle mesh with the rules pbrt-v4
// applies, then every vertex moved to its limit position with the limit surface's normal.
// (OpenMesh's LoopT weighs even vertices with Loop's original alpha(n), which differs from
// pbrt-v4's 3/(8n) at valences other than 3 and 6, and has no limit step: hence our own.)

#include <cstdint>
#include <vector>

#include "shapes.h"

namespace molten::render {

// Subdivides `levels` times in object space. Even vertices: (1 - n·beta) v + beta · ring with
// beta = 3/16 for valence 3, else 3/(8n); on the boundary 3/4 v + 1/8 of each boundary
// neighbour. Edge vertices: 3/8, 3/8, 1/8, 1/8; on the boundary the midpoint. Limit positions:
// gamma = 1/(n + 3/(8 beta)) inside, 3/5 v + 1/5 of each boundary neighbour on the boundary.
// Normals are the cross products of the limit tangents, in pbrt-v4's orientation (opposite to
// the faces' winding normal). Vertices no triangle uses stay where they are, with a zero
// normal. Throws InputError at `where` for a triangle that repeats a vertex, an edge of three or
// more triangles, two triangles that disagree on an edge's direction, or a vertex where separate
// fans of triangles meet.
TriangleMesh loopSubdivide(const std::vector<Vec3f>& p, const std::vector<std::uint32_t>& indices,
                           int levels, const FileLocation& where);

}  // namespace molten::render
