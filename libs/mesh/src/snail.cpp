#include "molten/mesh/snail.h"

#include <openvdb/openvdb.h>
#include <openvdb/tools/LevelSetFilter.h>
#include <openvdb/tools/ParticlesToLevelSet.h>

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "molten/grid/vdb_io.h"
#include "molten/mesh/level_set_mesh.h"
#include "molten/mesh/mesh_check.h"

namespace molten {

namespace {

constexpr double pi = std::numbers::pi;

// Spheres whose union is the snail, in units where the snail is about 2 long.
class SnailSpheres {
 public:
  SnailSpheres(double turns, double voxelSize) {
    addShell(turns);
    addBody(voxelSize);
  }

  // The interface ParticlesToLevelSet reads, scaled to the requested size.
  using PosType = openvdb::Vec3R;
  double scale = 1.0;
  std::size_t size() const { return centres_.size(); }
  void getPos(std::size_t n, openvdb::Vec3R& p) const { p = centres_[n] * scale; }
  void getPosRad(std::size_t n, openvdb::Vec3R& p, openvdb::Real& r) const {
    p = centres_[n] * scale;
    r = radii_[n] * scale;
  }

 private:
  void add(const openvdb::Vec3R& c, double r) {
    centres_.push_back(c);
    radii_.push_back(r);
  }

  // Spheres along a segment, radius interpolated, spaced a tenth of the radius so the union's
  // scallops stay far below a voxel.
  void addChain(const openvdb::Vec3R& a, double ra, const openvdb::Vec3R& b, double rb) {
    const double len = (b - a).length();
    double s = 0;
    while (s < len) {
      const double t = s / len;
      const double r = ra + t * (rb - ra);
      add(a + (b - a) * t, r);
      s += 0.1 * r;
    }
    add(b, rb);
  }

  // A tube along a conical logarithmic spiral: centreline radius r = rEnd·g^(φ/2π) for φ <= 0,
  // tube radius c·r, and the apex pushed sideways (+z) as the whorls shrink. With growth g per
  // turn and c chosen so successive whorls overlap, the shell is one solid with spiral grooves.
  void addShell(double turns) {
    const openvdb::Vec3R centre(-0.2, 1.0, 0.0);
    const double growth = 2.2, tube = 0.48, cone = 0.5, rEnd = 0.45;
    const double b = std::log(growth) / (2 * pi);
    const double phiEnd = -0.5 * pi;  // the largest whorl ends at the bottom, on the foot
    const double step = tube / (10 * std::sqrt(1 + b * b * (1 + cone * cone)));
    for (double phi = -2 * pi * turns; phi <= 0; phi += step) {
      const double r = rEnd * std::exp(b * phi);
      add(centre + openvdb::Vec3R(r * std::cos(phiEnd - phi), r * std::sin(phiEnd - phi),
                                  cone * (rEnd - r)),
          tube * r);
    }
  }

  void addBody(double voxelSize) {
    // Foot: from a thin tail to the front, resting on y = 0.
    constexpr int pieces = 12;
    openvdb::Vec3R previous;
    double previousR = 0;
    for (int i = 0; i <= pieces; ++i) {
      const double s = double(i) / pieces;
      const double x = -1.0 + 1.75 * s;
      const double r = 0.05 + 0.17 * std::sin(0.5 * pi * std::min(1.0, s / 0.55));
      const openvdb::Vec3R c(x, r, 0.0);
      if (i > 0) addChain(previous, previousR, c, r);
      previous = c;
      previousR = r;
    }
    // Neck rising to the head.
    const openvdb::Vec3R head(0.92, 0.52, 0.0);
    addChain(previous, previousR, head, 0.15);
    // Eye stalks, never thinner than two voxels so they mesh as closed manifold tubes.
    const double stalk = std::max(0.028, 2.0 * voxelSize);
    for (double side : {-1.0, 1.0}) {
      const openvdb::Vec3R root(0.95, 0.6, 0.05 * side), tip(1.08, 0.95, 0.17 * side);
      addChain(root, stalk, tip, stalk);
      add(tip, std::max(0.05, 2.5 * voxelSize));
    }
  }

  std::vector<openvdb::Vec3R> centres_;
  std::vector<double> radii_;
};

// One level set of the union of all spheres.
openvdb::FloatGrid::Ptr snailLevelSet(const SnailOptions& options, double voxelSize) {
  const double scale = options.length / 2.17;  // tail at x = -1.05, eye tips at about x = 1.12
  SnailSpheres spheres(options.turns, voxelSize / scale);
  spheres.scale = scale;
  openvdb::FloatGrid::Ptr grid = openvdb::createLevelSet<openvdb::FloatGrid>(voxelSize, 3.0);
  openvdb::tools::ParticlesToLevelSet<openvdb::FloatGrid> raster(*grid);
  raster.rasterizeSpheres(spheres);
  raster.finalize(/*prune=*/true);
  // One pass of mean-curvature flow rounds the creases where shell, foot and neck meet.
  openvdb::tools::LevelSetFilter<openvdb::FloatGrid> filter(*grid);
  filter.meanCurvature();
  return grid;
}

}  // namespace

Snail makeSnail(const SnailOptions& options) {
  if (!(options.length > 0)) throw std::invalid_argument("snail length must be positive");
  if (!(options.turns >= 1 && options.turns <= 8)) {
    throw std::invalid_argument("snail turns must lie in [1, 8]");
  }
  if (options.targetTriangles < 2000 || options.targetTriangles > 20000000) {
    throw std::invalid_argument("snail triangle target must lie in [2000, 20000000]");
  }
  initializeVdb();
  // Triangles scale as area / voxel²: probe coarsely, then correct the voxel size until the count
  // is within 3% of the target.
  double voxelSize = options.length / 60.0;
  openvdb::FloatGrid::Ptr levelSet = snailLevelSet(options, voxelSize);
  LevelSetMesh meshed = meshLevelSet(*levelSet);
  for (int round = 0; round < 4; ++round) {
    const double ratio = double(meshed.mesh.triangles.size()) / double(options.targetTriangles);
    if (round > 0 && std::abs(ratio - 1.0) < 0.03) break;
    voxelSize *= std::sqrt(ratio);
    levelSet = snailLevelSet(options, voxelSize);
    meshed = meshLevelSet(*levelSet);
  }
  const MeshReport report = checkMesh(meshed.mesh);
  if (!report.closedManifold() || report.components != 1 || report.insideOut()) {
    throw std::runtime_error("the snail's level set meshed into a defective surface (" +
                             std::to_string(report.components) + " components, " +
                             std::to_string(report.boundaryEdges + report.nonManifoldEdges) +
                             " bad edges, volume " + std::to_string(report.volume) +
                             "); try another triangle count");
  }
  return {std::move(meshed.mesh), voxelSize, std::move(levelSet), meshed.areaWeightedNormals};
}

}  // namespace molten
