// The baseline for molten-voxelize: one bare openvdb::tools::meshToLevelSet call (half width 3)
// on the same mesh at the same voxel size. Prints "seconds peak_MiB active_voxels".

#include <openvdb/openvdb.h>
#include <openvdb/tools/MeshToVolume.h>
#include <tbb/global_control.h>

#include <chrono>
#include <cstdio>
#include <optional>

#include "molten/cli/run_tool.h"
#include "molten/core/peak_memory.h"
#include "molten/mesh/mesh_io.h"
#include "molten/mesh/voxel_size.h"

int main(int argc, char** argv) {
  CLI::App app{"Times one bare OpenVDB meshToLevelSet call on a mesh.",
               "molten-bench-mesh-to-level-set"};
  std::string meshPath;
  int resolution = 512, threads = 0;
  app.add_option("mesh", meshPath, "Input mesh")->required();
  app.add_option("--resolution", resolution, "Voxels across the largest extent")->capture_default_str();
  app.add_option("--threads", threads, "Worker threads (default: all cores)");
  return molten::runTool(app, argc, argv, [&] {
    std::optional<tbb::global_control> limit;
    if (threads > 0) limit.emplace(tbb::global_control::max_allowed_parallelism, threads);
    openvdb::initialize();
    const molten::TriangleMesh mesh = molten::readMesh(meshPath);
    std::vector<openvdb::Vec3s> points;
    std::vector<openvdb::Vec3I> triangles;
    for (const auto& p : mesh.points) points.emplace_back(p.x, p.y, p.z);
    for (const auto& t : mesh.triangles) triangles.emplace_back(t[0], t[1], t[2]);
    const auto xform = openvdb::math::Transform::createLinearTransform(
        molten::voxelSizeForResolution(mesh, resolution));
    const auto start = std::chrono::steady_clock::now();
    const openvdb::FloatGrid::Ptr grid =
        openvdb::tools::meshToLevelSet<openvdb::FloatGrid>(*xform, points, triangles, 3.0f);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf("%.3f %.1f %llu\n", seconds, molten::peakMemoryMiB(),
                (unsigned long long)grid->activeVoxelCount());
  });
}
