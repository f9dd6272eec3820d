// molten-snail: writes the procedural glass snail as one closed, manifold triangle mesh.

#include <chrono>
#include <cstdio>
#include <stdexcept>

#include "molten/cli/run_tool.h"
#include "molten/core/error.h"
#include "molten/mesh/mesh_io.h"
#include "molten/mesh/snail.h"

int main(int argc, char** argv) {
  CLI::App app{
      "Builds the procedural snail: a shell swept along a logarithmic spiral plus foot, head and "
      "eye stalks, unioned as one OpenVDB level set and meshed with volumeToMesh, so the output is "
      "a single closed, manifold, outward-oriented triangle mesh. Every vertex carries the "
      "implicit surface's outward normal (the level set's normalised gradient), written as PLY "
      "nx/ny/nz or OBJ vn, so that renderers shade the glass smooth. y is up, the head points to "
      "+x, the foot rests on y = 0.",
      "molten-snail"};
  std::vector<std::string> outputs;
  molten::SnailOptions options;
  app.add_option("-o,--output", outputs,
                 "Output mesh, repeatable; format from the extension: .ply (binary), .obj, .off, "
                 ".stl (.off and .stl without normals)")
      ->required();
  app.add_option("--triangles", options.targetTriangles, "Target triangle count (met within 3%)")
      ->capture_default_str();
  app.add_option("--turns", options.turns, "Whorls of the shell, 1 to 8")->capture_default_str();
  app.add_option("--length", options.length, "Length from tail to eye tips, scene units")
      ->capture_default_str();
  return molten::runTool(app, argc, argv, [&] {
    const auto start = std::chrono::steady_clock::now();
    molten::Snail snail;
    try {
      snail = molten::makeSnail(options);
    } catch (const std::invalid_argument& e) {
      throw molten::UsageError(e.what());
    }
    for (const std::string& out : outputs) molten::writeMesh(out, snail.mesh);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const molten::Bounds3d b = snail.mesh.bounds();
    std::printf(
        "snail: %zu triangles, %zu vertices, bounds [%g %g %g] .. [%g %g %g], "
        "level-set voxel %g, normals from its gradient (%zu area-weighted where the "
        "gradient faced away from a triangle), %.2f s\n",
        snail.mesh.triangles.size(), snail.mesh.points.size(), b.min.x, b.min.y, b.min.z, b.max.x,
        b.max.y, b.max.z, snail.voxelSize, snail.areaWeightedNormals, seconds);
  });
}
