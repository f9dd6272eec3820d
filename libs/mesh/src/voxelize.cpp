#include "molten/mesh/voxelize.h"

#include <openvdb/openvdb.h>
#include <openvdb/tools/LevelSetUtil.h>
#include <openvdb/tools/MeshToVolume.h>
#include <openvdb/tree/LeafManager.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <atomic>
#include <cmath>
#include <limits>

#include "molten/core/error.h"
#include "molten/core/peak_memory.h"
#include "molten/core/progress.h"
#include "molten/grid/vdb_io.h"
#include "molten/mesh/winding_number.h"

namespace molten {

namespace {

using openvdb::Coord;
using openvdb::FloatGrid;
using openvdb::FloatTree;

struct VdbMesh {
  std::vector<openvdb::Vec3s> points;
  std::vector<openvdb::Vec3I> triangles;
  std::vector<openvdb::Vec4I> quads;  // none; OpenVDB's API wants the argument
};

VdbMesh toVdb(const TriangleMesh& mesh) {
  VdbMesh m;
  m.points.reserve(mesh.points.size());
  for (const Vec3f& p : mesh.points) m.points.emplace_back(p.x, p.y, p.z);
  m.triangles.reserve(mesh.triangles.size());
  for (const auto& t : mesh.triangles) m.triangles.emplace_back(t[0], t[1], t[2]);
  return m;
}

FloatGrid::Ptr finishInterior(FloatTree::Ptr tree, const openvdb::math::Transform::Ptr& xform,
                              double voxelSize) {
  FloatGrid::Ptr grid = FloatGrid::create(tree);
  grid->setTransform(xform);
  grid->setName("distance");
  if (grid->activeVoxelCount() == 0) {
    throw InputError("no voxel centre lies inside the mesh at voxel size " +
                     std::to_string(voxelSize) + ": the mesh is flat or the voxels are too coarse");
  }
  return grid;
}

// Sign from OpenVDB's flood fill of a narrow band that is `depthVoxels` deep inside and one voxel
// outside; sdfInteriorMask turns the band plus the inactive inside tiles into the interior.
FloatGrid::Ptr floodFilledInterior(const VdbMesh& m, const openvdb::math::Transform::Ptr& xform,
                                   float depthVoxels, float depth, double voxelSize) {
  const FloatGrid::Ptr sdf = openvdb::tools::meshToSignedDistanceField<FloatGrid>(
      *xform, m.points, m.triangles, m.quads, /*exBandWidth=*/1.0f, depthVoxels);
  const openvdb::BoolGrid::Ptr mask = openvdb::tools::sdfInteriorMask(*sdf, 0.0);
  auto tree = std::make_shared<FloatTree>(mask->tree(), 0.0f, -depth, openvdb::TopologyCopy());
  const FloatTree& band = sdf->tree();
  openvdb::tree::LeafManager<FloatTree> leaves(*tree);
  leaves.foreach([&](FloatTree::LeafNodeType& leaf, std::size_t) {
    // Mask leaves come from band leaves; a leaf without one lies deeper than the band.
    const FloatTree::LeafNodeType* exact = band.probeConstLeaf(leaf.origin());
    if (!exact) return;
    for (auto it = leaf.beginValueOn(); it; ++it) {
      it.setValue(std::max(exact->getValue(it.pos()), -depth));
    }
  });
  return finishInterior(tree, xform, voxelSize);
}

// For open meshes: unsigned distance in the band, sign from the winding number there; deeper
// space classified per 8^3 block at its centre (the winding number is smooth away from the
// surface), blocks that touch the band voxel by voxel.
FloatGrid::Ptr windingNumberInterior(const TriangleMesh& mesh, const VdbMesh& m,
                                     const openvdb::math::Transform::Ptr& xform, float depthVoxels,
                                     float depth, double voxelSize, bool quiet,
                                     std::uint64_t& ambiguous) {
  const FloatGrid::Ptr udf = openvdb::tools::meshToUnsignedDistanceField<FloatGrid>(
      *xform, m.points, m.triangles, m.quads, depthVoxels);
  const FloatTree& band = udf->tree();
  constexpr int block = FloatTree::LeafNodeType::DIM;

  struct Query {
    Coord ijk;
    bool wholeBlock;
    float distance;  // band voxels: the unsigned distance; otherwise >= depth
  };
  std::vector<Query> queries;
  for (auto it = udf->cbeginValueOn(); it; ++it) queries.push_back({it.getCoord(), false, *it});
  const Bounds3d b = mesh.bounds();
  const openvdb::Vec3d lo = xform->worldToIndex(openvdb::Vec3d(b.min.x, b.min.y, b.min.z));
  const openvdb::Vec3d hi = xform->worldToIndex(openvdb::Vec3d(b.max.x, b.max.y, b.max.z));
  const Coord first = Coord::floor(lo) & ~(block - 1), last = Coord::ceil(hi);
  for (int x = first.x(); x <= last.x(); x += block) {
    for (int y = first.y(); y <= last.y(); y += block) {
      for (int z = first.z(); z <= last.z(); z += block) {
        const FloatTree::LeafNodeType* leaf = band.probeConstLeaf(Coord(x, y, z));
        if (!leaf) {
          queries.push_back({Coord(x, y, z), true, depth});
          continue;
        }
        for (auto it = leaf->cbeginValueOff(); it; ++it) queries.push_back({it.getCoord(), false, depth});
      }
    }
  }

  const FastWindingNumber windingNumber(mesh);
  std::vector<double> w(queries.size());
  Progress progress("winding numbers", queries.size(), "points", 1.0, quiet);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, queries.size(), 64),
                    [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      const Query& q = queries[i];
      const openvdb::Vec3d p = q.wholeBlock ? xform->indexToWorld(q.ijk.asVec3d() + 0.5 * (block - 1))
                                            : xform->indexToWorld(q.ijk);
      w[i] = windingNumber({p.x(), p.y(), p.z()});
    }
    progress.add(r.size());
  });
  progress.finish();

  auto tree = std::make_shared<FloatTree>(0.0f);
  openvdb::tree::ValueAccessor<FloatTree> acc(*tree);
  for (std::size_t i = 0; i < queries.size(); ++i) {
    const Query& q = queries[i];
    const std::uint64_t voxels = q.wholeBlock ? block * block * block : 1;
    if (w[i] > 0.25 && w[i] < 0.75) ambiguous += voxels;
    if (w[i] <= 0.5) continue;
    if (q.wholeBlock) tree->addTile(1, q.ijk, -depth, true);
    else acc.setValueOn(q.ijk, -std::min(q.distance, depth));
  }
  tree->prune();
  return finishInterior(tree, xform, voxelSize);
}

}  // namespace

double voxelizeMemoryEstimate(const TriangleMesh& mesh, const VoxelizeOptions& options) {
  const double h = options.voxelSize;
  const Bounds3d b = mesh.bounds();
  const Vec3d extent = b.extent();
  if (b.maxExtent() / h > double(1 << 30)) return std::numeric_limits<double>::infinity();
  double area = 0, volume = 0;
  for (const auto& t : mesh.triangles) {
    const Vec3d p0(mesh.points[t[0]]), p1(mesh.points[t[1]]), p2(mesh.points[t[2]]);
    area += 0.5 * length(cross(p1 - p0, p2 - p0));
    volume += dot(p0, cross(p1, p2)) / 6;
  }
  const double boxVoxels = (extent.x / h + 1) * (extent.y / h + 1) * (extent.z / h + 1);
  const double bandVoxels = std::max(2.0, std::ceil(options.exactDepth / h) + 1.0) + 1.0;
  constexpr double kLeafVoxels = 512, kLeafBytes = 512 * 4 + 128;
  const double leaves = area / (64 * h * h) * (std::ceil(bandVoxels / 8) + 1);
  // Internal nodes: each grid has one per 4096^3 and per 128^3 block of index space it touches
  // (32^3 and 16^3 eight-byte entries), a fixed cost that dominates coarse grids.
  auto blocks = [&](double voxels) {
    double n = 1;
    for (int a = 0; a < 3; ++a)
      n *= std::floor(b.max[a] / h / voxels) - std::floor(b.min[a] / h / voxels) + 1;
    return n;
  };
  const double nodeBytes = blocks(4096) * 32768 * 8.25 + blocks(128) * 4096 * 8.25;
  // distance + index + interior + emission nodes, leaves of the first three and the bool mask.
  double bytes = 4 * nodeBytes + leaves * (kLeafBytes * 3 + kLeafVoxels / 8);
  const double interiorVoxels =
      options.windingNumber ? boxVoxels : std::min(boxVoxels, std::fabs(volume) / (h * h * h));
  bytes += (interiorVoxels + leaves * kLeafVoxels) * 4.25 * options.emissionFloats;
  if (options.windingNumber)  // a query (24 bytes) and its winding number per band voxel, block
    bytes += (leaves * kLeafVoxels + boxVoxels / kLeafVoxels) * 40;
  return bytes;
}

Interior voxelizeInterior(const TriangleMesh& mesh, const VoxelizeOptions& options) {
  if (!(options.voxelSize > 0) || !std::isfinite(options.voxelSize)) {
    throw UsageError("voxel size must be positive (got " + std::to_string(options.voxelSize) + ")");
  }
  if (options.maxMemoryBytes > 0) {
    const double need = voxelizeMemoryEstimate(mesh, options);
    if (need > double(options.maxMemoryBytes))
      throw InputError("voxel size " + std::to_string(options.voxelSize) + " would need about " +
                       (std::isfinite(need) ? formatBytes(need)
                                            : std::string("more than 2^30 voxels across")) +
                       " for the mesh's " + std::to_string(mesh.triangles.size()) +
                       " triangles (bounds " + std::to_string(mesh.bounds().maxExtent()) +
                       " across), more than the memory limit of " +
                       formatBytes(double(options.maxMemoryBytes)) +
                       " (--max-memory; default: the available memory): choose a coarser voxel");
  }
  initializeVdb();
  const double h = options.voxelSize;
  const float depthVoxels = float(std::max(2.0, std::ceil(options.exactDepth / h) + 1.0));
  const float depth = float(depthVoxels * h);
  const auto xform = openvdb::math::Transform::createLinearTransform(h);
  const VdbMesh m = toVdb(mesh);
  Interior interior;
  interior.depth = depth;
  if (options.windingNumber) {
    interior.distance = windingNumberInterior(mesh, m, xform, depthVoxels, depth, h, options.quiet,
                                              interior.ambiguousVoxels);
  } else {
    interior.distance = floodFilledInterior(m, xform, depthVoxels, depth, h);
  }
  return interior;
}

}  // namespace molten
