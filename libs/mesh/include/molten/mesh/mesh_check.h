#pragma once
// What is wrong with a mesh, before it is voxelized: `molten-voxelize --check` prints this.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "molten/mesh/triangle_mesh.h"

namespace molten {

struct MeshEdge {
  std::uint32_t a = 0, b = 0;  // vertex indices, a < b
  std::uint32_t faces = 0;     // how many triangles use the edge
};

struct MeshReport {
  std::size_t vertices = 0, triangles = 0;
  Bounds3d bounds;
  std::size_t components = 0;          // connected through shared vertices
  std::size_t boundaryEdges = 0;       // used by one triangle: the mesh is open
  std::size_t nonManifoldEdges = 0;    // used by three or more triangles
  std::size_t nonManifoldVertices = 0; // whose triangles form more than one fan
  std::size_t misorientedEdges = 0;    // two triangles traverse the edge the same way
  std::size_t degenerateTriangles = 0; // a repeated vertex or zero area
  std::size_t duplicateTriangles = 0;  // the same three vertices as an earlier triangle
  std::size_t unreferencedVertices = 0;
  std::size_t nonFiniteVertices = 0;   // NaN or Inf coordinates
  std::vector<double> componentVolumes;  // signed (positive when outward), per component
  double volume = 0;                     // signed total
  std::optional<MeshEdge> firstBoundaryEdge, firstNonManifoldEdge;

  // Closed, edge- and vertex-manifold, consistently oriented, finite: what voxelization needs.
  bool closedManifold() const;
  bool insideOut() const { return volume < 0; }
};

MeshReport checkMesh(const TriangleMesh& mesh);

// The report as `--check` prints it, naming offending edges by index and position.
std::string formatReport(const MeshReport& report, const TriangleMesh& mesh);

// Throws InputError (naming `source`) when the mesh cannot be voxelized: non-finite coordinates,
// zero volume, or - unless `allowOpen` - boundary, non-manifold or misoriented edges, with their
// counts and the first offending edge.
void requireVoxelizable(const MeshReport& report, const TriangleMesh& mesh,
                        const std::string& source, bool allowOpen);

}  // namespace molten
