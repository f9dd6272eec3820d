#include "molten/mesh/emission_rules.h"

#include <openvdb/openvdb.h>
#include <openvdb/tree/LeafManager.h>

#include <algorithm>

#include "molten/core/error.h"

namespace molten {

namespace {

using openvdb::FloatGrid;

const FloatGrid& asDistanceGrid(const openvdb::GridBase& interior) {
  const auto* grid = dynamic_cast<const FloatGrid*>(&interior);
  if (!grid) throw UsageError("emission rules need the float distance grid from voxelizeInterior");
  return *grid;
}

// Copies the interior's topology and values with every active tile expanded into voxels.
template <typename GridT>
typename GridT::Ptr expandedCopy(const FloatGrid& interior) {
  using ValueT = typename GridT::ValueType;
  auto tree = std::make_shared<typename GridT::TreeType>(interior.tree(), ValueT(0.0f), ValueT(0.0f),
                                                         openvdb::TopologyCopy());
  tree->voxelizeActiveTiles();
  typename GridT::Ptr grid = GridT::create(tree);
  grid->setTransform(interior.transform().copy());
  return grid;
}

// Calls value(worldPosition, depthBelowSurface) for every active voxel of the expanded copy.
template <typename GridT, typename ValueFn>
typename GridT::Ptr fill(const FloatGrid& interior, const ValueFn& value) {
  typename GridT::Ptr out = expandedCopy<GridT>(interior);
  const openvdb::math::Transform& xform = interior.transform();
  openvdb::tree::LeafManager<typename GridT::TreeType> leaves(out->tree());
  leaves.foreach([&](typename GridT::TreeType::LeafNodeType& leaf, std::size_t) {
    openvdb::FloatGrid::ConstAccessor distance = interior.getConstAccessor();
    for (auto it = leaf.beginValueOn(); it; ++it) {
      const openvdb::Vec3d p = xform.indexToWorld(it.getCoord());
      it.setValue(value(Vec3d(p.x(), p.y(), p.z()), -double(distance.getValue(it.getCoord()))));
    }
  });
  return out;
}

void recordHeight(openvdb::GridBase& grid, const HeightRamp& h) {
  grid.insertMeta("molten_axis", openvdb::StringMetadata(std::string(1, "xyz"[h.axis])));
  grid.insertMeta("molten_range_start", openvdb::DoubleMetadata(h.start));
  grid.insertMeta("molten_range_end", openvdb::DoubleMetadata(h.end));
  grid.insertMeta("molten_ramp", openvdb::StringMetadata(rampName(h.ramp)));
}

}  // namespace

Ramp parseRamp(const std::string& name) {
  if (name == "linear") return Ramp::Linear;
  if (name == "smoothstep") return Ramp::Smoothstep;
  throw UsageError("unknown ramp '" + name + "' (choose linear or smoothstep)");
}

const char* rampName(Ramp ramp) { return ramp == Ramp::Linear ? "linear" : "smoothstep"; }

double HeightRamp::operator()(const Vec3d& p) const {
  const double t = std::clamp((p[axis] - start) / (end - start), 0.0, 1.0);
  return ramp == Ramp::Linear ? t : t * t * (3.0 - 2.0 * t);
}

double HeightRule::emissionAt(const Vec3d& p) const {
  const double t = height(p);
  return (1.0 - t) * startValue + t * endValue;
}

double TemperatureRule::kelvinAt(const Vec3d& p, double depth) const {
  const double t = height(p);
  const double core = (1.0 - t) * startKelvin + t * endKelvin;
  if (!(skinDepth > 0)) return core;
  return core - skinDrop * (1.0 - std::min(depth / skinDepth, 1.0));
}

GridPtr applyHeightRule(const openvdb::GridBase& interiorBase, const HeightRule& rule) {
  if (rule.height.end == rule.height.start) throw UsageError("the height range is empty");
  const FloatGrid& interior = asDistanceGrid(interiorBase);
  openvdb::GridBase::Ptr out;
  if (rule.colour) {
    const Rgb c = *rule.colour;
    auto grid = fill<openvdb::Vec3SGrid>(interior, [&](const Vec3d& p, double) {
      const float e = float(rule.emissionAt(p));
      return openvdb::Vec3s(c.r * e, c.g * e, c.b * e);
    });
    grid->setName("Le");
    grid->insertMeta("molten_colour", openvdb::Vec3SMetadata(openvdb::Vec3s(c.r, c.g, c.b)));
    out = grid;
  } else {
    auto grid = fill<FloatGrid>(interior, [&](const Vec3d& p, double) {
      return float(rule.emissionAt(p));
    });
    grid->setName("emission");
    out = grid;
  }
  out->insertMeta("molten_rule", openvdb::StringMetadata("height"));
  recordHeight(*out, rule.height);
  out->insertMeta("molten_start_value", openvdb::DoubleMetadata(rule.startValue));
  out->insertMeta("molten_end_value", openvdb::DoubleMetadata(rule.endValue));
  return out;
}

GridPtr applyTemperatureRule(const openvdb::GridBase& interiorBase, const TemperatureRule& rule) {
  if (rule.height.end == rule.height.start) throw UsageError("the height range is empty");
  const FloatGrid& interior = asDistanceGrid(interiorBase);
  auto grid = fill<FloatGrid>(interior, [&](const Vec3d& p, double depth) {
    return float(rule.kelvinAt(p, depth));
  });
  grid->setName("temperature");
  grid->insertMeta("molten_rule", openvdb::StringMetadata("temperature"));
  recordHeight(*grid, rule.height);
  grid->insertMeta("molten_start_kelvin", openvdb::DoubleMetadata(rule.startKelvin));
  grid->insertMeta("molten_end_kelvin", openvdb::DoubleMetadata(rule.endKelvin));
  grid->insertMeta("molten_skin_depth", openvdb::DoubleMetadata(rule.skinDepth));
  grid->insertMeta("molten_skin_drop", openvdb::DoubleMetadata(rule.skinDrop));
  return grid;
}

GridPtr bakeBlackbody(const openvdb::GridBase& temperatureBase, BlackbodyMode mode, double scale) {
  const auto* temperature = dynamic_cast<const FloatGrid*>(&temperatureBase);
  if (!temperature) throw UsageError("bakeBlackbody needs a float temperature grid");
  auto tree = std::make_shared<openvdb::Vec3STree>(temperature->tree(), openvdb::Vec3s(0.0f),
                                                   openvdb::Vec3s(0.0f), openvdb::TopologyCopy());
  tree->voxelizeActiveTiles();
  openvdb::tree::LeafManager<openvdb::Vec3STree> leaves(*tree);
  leaves.foreach([&](openvdb::Vec3STree::LeafNodeType& leaf, std::size_t) {
    const FloatGrid::ConstAccessor kelvin = temperature->getConstAccessor();
    for (auto it = leaf.beginValueOn(); it; ++it) {
      const Rgb c = blackbodyRgb(double(kelvin.getValue(it.getCoord())), mode) * float(scale);
      it.setValue(openvdb::Vec3s(c.r, c.g, c.b));
    }
  });
  openvdb::Vec3SGrid::Ptr grid = openvdb::Vec3SGrid::create(tree);
  grid->setTransform(temperature->transform().copy());
  for (auto meta = temperature->beginMeta(); meta != temperature->endMeta(); ++meta) {
    grid->insertMeta(meta->first, *meta->second);
  }
  grid->setName("Le");
  grid->insertMeta("molten_baked", openvdb::StringMetadata(mode == BlackbodyMode::Normalized
                                                               ? "blackbody normalized"
                                                               : "blackbody physical"));
  grid->insertMeta("molten_scale", openvdb::DoubleMetadata(scale));
  return grid;
}

}  // namespace molten
