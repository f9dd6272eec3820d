#pragma once
// Emission rules: grid in (the interior distance grid from voxelizeInterior), grid out (the
// emission field the renderer reads). Each output grid's metadata records the rule and all its
// parameters.

#include <optional>
#include <string>

#include "molten/core/blackbody.h"
#include "molten/core/rgb.h"
#include "molten/core/vec.h"
#include "molten/grid/vdb_fwd.h"

namespace molten {

enum class Ramp { Linear, Smoothstep };
Ramp parseRamp(const std::string& name);  // "linear" | "smoothstep", else UsageError
const char* rampName(Ramp ramp);

// Normalized height along an axis: 0 at `start`, 1 at `end`, clamped outside.
struct HeightRamp {
  int axis = 1;  // 0 = x, 1 = y, 2 = z
  double start = 0, end = 1;
  Ramp ramp = Ramp::Linear;

  double operator()(const Vec3d& p) const;  // the ramped value in [0, 1]
};

struct HeightRule {
  HeightRamp height;
  double startValue = 1, endValue = 0;  // emission at the two ends
  std::optional<Rgb> colour;            // when given: an RGB `Le` grid = colour * emission

  double emissionAt(const Vec3d& p) const;
};

struct TemperatureRule {
  HeightRamp height;
  double startKelvin = 1400, endKelvin = 1000;
  double skinDepth = 0;  // world units; 0 = no skin
  double skinDrop = 0;   // kelvin cooler at the surface, fading linearly to 0 at skinDepth

  // `depth` is the distance below the surface (>= 0).
  double kelvinAt(const Vec3d& p, double depth) const;
};

// Grid out, same active voxels as `interior` (tiles expanded, since the rules vary per voxel).
// Height: float `emission`, or Vec3f `Le` with a colour. Temperature: float `temperature` (K).
GridPtr applyHeightRule(const openvdb::GridBase& interior, const HeightRule& rule);
GridPtr applyTemperatureRule(const openvdb::GridBase& interior, const TemperatureRule& rule);

// Temperature grid in (kelvin), Vec3f `Le` grid out: scale · blackbodyRgb(T, mode) per voxel,
// keeping the temperature grid's metadata and recording the mode and scale.
GridPtr bakeBlackbody(const openvdb::GridBase& temperature, BlackbodyMode mode, double scale = 1.0);

}  // namespace molten
