// molten-mesh: mesh utilities for scenes; `convert` turns a PLY, OBJ, OFF or STL mesh into the
// PLY that a scene's Shape "plymesh" reads, optionally with vertex normals.

#include <cstdio>

#include "molten/cli/run_tool.h"
#include "molten/core/error.h"
#include "molten/mesh/mesh_check.h"
#include "molten/mesh/mesh_io.h"

int main(int argc, char** argv) {
  CLI::App app{"molten-mesh: mesh utilities for molten scenes.", "molten-mesh"};
  app.require_subcommand(1);
  std::string input, output;
  bool normals = false;
  auto* convert = app.add_subcommand(
      "convert",
      "convert a PLY, OBJ, OFF or STL mesh (ASCII or binary) into a binary PLY for a scene's "
      "Shape \"plymesh\" (and for molten-voxelize). Vertices and faces are kept as stored "
      "(polygons become triangle fans); the input's own normals are not read. A closed mesh "
      "that is inside-out is flipped. Prints the counts and whether the mesh is closed and "
      "manifold, which a VolumeLight needs.");
  convert->add_option("mesh", input, "input mesh: .ply, .obj, .off or .stl")->required();
  convert->add_option("output", output, "output .ply (written atomically)")->required();
  convert->add_flag("--normals", normals,
                    "add area-weighted vertex normals (each vertex: the sum of its triangles' "
                    "area-weighted face normals, normalized) for smooth shading");
  return molten::runTool(app, argc, argv, [&] {
    if (std::filesystem::path(output).extension() != ".ply")
      throw molten::UsageError("the output must be a .ply file (got '" + output + "')");
    molten::TriangleMesh mesh = molten::readMesh(input);
    const molten::MeshReport report = molten::checkMesh(mesh);
    // A VolumeLight emits out of the front side only: an inside-out glass would stay dark.
    if (report.closedManifold() && report.insideOut()) {
      molten::flipOrientation(mesh);
      std::printf("%s is inside-out (signed volume %g): flipped its triangles\n", input.c_str(),
                  report.volume);
    }
    if (normals) mesh.normals = molten::vertexNormals(mesh);
    molten::writeMesh(output, mesh);
    std::printf("%s: %zu triangles, %zu vertices, %s -> %s%s\n", input.c_str(),
                mesh.triangles.size(), mesh.points.size(),
                report.closedManifold() ? "closed and manifold"
                                        : "NOT closed and manifold (molten-voxelize --check "
                                          "lists the bad edges)",
                output.c_str(), normals ? " with area-weighted vertex normals" : "");
  });
}
