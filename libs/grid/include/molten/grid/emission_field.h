#pragma once
// The emission field inside the glass (DESIGN §3) and its line integrals (DESIGN §4).
//
// A field wraps one VDB grid with its index->world transform and the light's parameters:
//   - a float grid (e.g. "emission"):   e = value · L · scale
//   - a Vec3f grid (e.g. "Le"):         e = value · scale
//   - a float "temperature" grid (K):   e = blackbodyRgb(T', mode) · scale when T' > cutoff,
//                                       T' = (T − temperatureOffset) · temperatureScale (pbrt-v4)
// plus an optional homogeneous attenuation sigmaA. Values are interpolated trilinearly between
// voxel centres (OpenVDB's BoxSampler convention); space outside the stored tree emits nothing.
// Any affine index->world transform works, including non-uniform voxel sizes: segments are
// mapped to index space and integrated there exactly. Frustum (non-linear) transforms are
// refused with an InputError.
//
// All member functions are const and thread-safe; each thread keeps its own tree accessors, so
// the hot path takes no lock and allocates nothing.

#include <memory>
#include <string_view>

#include "molten/core/blackbody.h"
#include "molten/core/rgb.h"
#include "molten/core/vec.h"
#include "molten/grid/vdb_fwd.h"

namespace molten {

// A world-space piece of ray: origin + t·direction for t in [0, length]; direction has unit
// length, so t is a world distance. A length that is not finite and > 0, or a non-finite
// origin or direction, integrates to 0 (clip escaping rays with worldBounds() first).
struct Segment {
  Vec3d origin;
  Vec3d direction;
  double length = 0;
};

enum class LineMethod {
  Midpoint,    // N samples at the midpoints of N equal steps (biased, the original method)
  Exact,       // every dual cell crossed, integrated in closed form
  Stratified,  // N samples, one jittered sample per equal step (unbiased)
};

// How a line integral is computed; `steps` is N for midpoint and stratified.
struct LineIntegrator {
  LineMethod method = LineMethod::Exact;
  int steps = 64;
};

// What one integral cost: dual cells integrated (exact) or points sampled (midpoint, stratified).
struct LineStats {
  long long cells = 0;
  long long points = 0;
};

// "midpoint" | "exact" | "stratified"; anything else, or steps < 1, is a UsageError.
LineIntegrator parseLineIntegrator(std::string_view name, int steps = 64);
std::string_view lineMethodName(LineMethod method);

enum class FieldKind {
  Auto,         // Vec3f grid -> Rgb; float grid named "temperature" -> Temperature; else Scalar
  Scalar,
  Rgb,
  Temperature,
};

struct EmissionParams {
  FieldKind kind = FieldKind::Auto;
  Rgb L{1.f};       // colour of a scalar grid
  float scale = 1;  // multiplies every kind
  float temperatureOffset = 0;
  float temperatureScale = 1;
  float temperatureCutoff = 100;  // K after offset and scale; pbrt-v4 emits only above 100 K
  BlackbodyMode blackbodyMode = BlackbodyMode::Normalized;
  Rgb sigmaA{0.f};  // homogeneous attenuation per world unit
};

class EmissionField {
 public:
  // Throws InputError for a grid type that is not float or Vec3f, a kind that does not match
  // the grid, a non-linear transform, a background that would emit, or negative sigmaA.
  explicit EmissionField(ConstGridPtr grid, const EmissionParams& params = {});
  ~EmissionField();
  EmissionField(EmissionField&&) noexcept;
  EmissionField& operator=(EmissionField&&) noexcept;

  FieldKind kind() const;  // never Auto

  // Interpolated emission e at a world point.
  Rgb emission(const Vec3d& worldPoint) const;

  // E = ∫_0^length e(origin + t·direction) · exp(−sigmaA·t) dt.
  // `u` in [0, 1) is the random number of `stratified` (a path tracer passes one value from its
  // sampler; the N jitters are derived from it, each uniform in its step); the others ignore it.
  // Exact: to float round-off for scalar and Rgb fields (closed form per dual cell, also with
  // sigmaA); temperature fields use 4-point Gauss–Legendre per cell piece, split where the
  // temperature crosses the cutoff, and a 4096-entry blackbody table in log T: 1e-4 relative.
  Rgb integrate(const Segment& segment, const LineIntegrator& integrator, float u = 0.5f,
                LineStats* stats = nullptr) const;

  // A world-space box holding everything that can emit (conservative: the dual cells of whole
  // stored leaves and emitting tiles), for clipping escaping rays; min > max when empty.
  void worldBounds(Vec3d& min, Vec3d& max) const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace molten
