#pragma once
// The VolumeLight (DESIGN §3): every face of a closed dielectric shape is an area light whose
// radiance is the Fresnel-transmitted line integral of the emission field inside the shape.
// One VolumeEmitter per shape holds what all its faces share (field, IOR, integration rule); a
// face light is a pointer to the shape, its index and a pointer to the emitter.

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <utility>
#include <vector>

#include "lights.h"
#include "memory_budget.h"
#include "molten/grid/emission_field.h"
#include "molten/grid/grid_summary.h"

namespace molten::render {

class Accel;

// Per-face power estimates of one VolumeEmitter (DESIGN §5), in luminance.
struct FacePowers {
  std::vector<float> power;  // Φ_f by primitive
  double total = 0;          // Σ Φ_f
  // Of `total`, from the per-face sample variances (treating the Halton points as independent
  // samples, so an upper-side estimate of the low-discrepancy error); NaN with 1 sample.
  double relativeStandardError = 0;
};

class VolumeEmitter {
 public:
  // `objectFromWorld` maps world space into the shape's object space, where the grid lives.
  // `sigmaA` is per world unit; `eta` is the relative IOR of the shape's surface.
  VolumeEmitter(const Shape& shape, EmissionField field, LineIntegrator integrator,
                const Transform& objectFromWorld, float eta, Rgb sigmaA, bool internalEmission,
                int powerSamples);

  // Le_s(p, ωo) of DESIGN §3 at surface point si (outward normals), zero for n·ωo <= 0: the
  // emission of the whole internal-reflection chain behind p (only its first segment with
  // `internalemission false`). `u`, a sample dimension of the caller's, drives the stratified
  // jitter and the chain's Russian roulette.
  Rgb Le(const SurfaceInteraction& si, const Vec3f& wo, float u) const;
  // E(a, d, L): the attenuated emission along a world-space interior segment (d unit length).
  // `u` drives the stratified integrator.
  Rgb E(const Vec3f& a, const Vec3f& d, float length, float u) const;
  // exp(−σa·length): what a path keeps after an interior segment.
  Rgb transmittance(float length) const;
  bool absorbs() const { return !sigmaA_.isBlack(); }
  bool internalEmission() const { return internalEmission_; }
  float eta() const { return eta_; }

  // The scene that interior rays are traced in (needed by Le, E and estimateFacePowers).
  void attach(const Accel& accel);
  // Φ_f ≈ A_f·π·mean(luminance(Le_s)) for every primitive, over `powerSamples` Halton points on
  // the face and cosine-distributed directions (DESIGN §5), in parallel (TBB), with a progress
  // bar on stderr for large meshes unless `quiet`. Deterministic. Call after attach(). Throws
  // molten::Interrupted soon after `stopRequested` returns true (polled every few ms).
  FacePowers estimateFacePowers(bool quiet = false,
                                const std::function<bool()>& stopRequested = {}) const;
  // Installs the estimates (from estimateFacePowers or a cache of it) that phi() uses.
  void setFacePowers(FacePowers powers);
  const FacePowers& facePowers() const { return powers_; }
  float powerEstimate(std::uint32_t prim) const { return powers_.power[prim]; }  // Φ_f
  // What the power and BVH light samplers use: Φ_f plus a defensive share, 1/10 of the shape's
  // mean power per area times the face's area, so that a face whose estimate is 0 but that
  // emits keeps a non-zero probability (unless every face of the shape estimated 0).
  float phi(std::uint32_t prim) const;
  // For an interior ray from p along w that leaves an open mesh without hitting it: the distance
  // to where it leaves the field's bounds, which ends its segment in both modes. Counts it.
  float escapeLength(const Vec3f& p, const Vec3f& w) const;
  // Interior rays that left the shape without hitting it (open meshes).
  std::uint64_t escapes() const { return escapes_.load(std::memory_order_relaxed); }
  const Shape& shape() const { return *shape_; }

  // What the per-face power depends on besides the geometry (light_cache.h), from
  // createVolumeEmitter: the grid file and a hash of the light's settings.
  std::filesystem::path gridFile;
  std::uint64_t settingsKey = 0;
  FileLocation where;  // of its AreaLightSource line, for warnings

 private:
  // Σₖ (∏_{j<k} F(q_j)) T_k E_k of DESIGN §3 along the chain entering at si toward wi.
  Rgb interiorChain(SurfaceInteraction si, Vec3f wi, float u) const;
  // Mean and variance of luminance(Le_s) over the face's samples and hemisphere.
  std::pair<double, double> luminanceMoments(std::uint32_t prim) const;

  const Shape* shape_;
  EmissionField field_;
  LineIntegrator integrator_;
  Transform objectFromWorld_;
  Vec3d boundsLo_, boundsHi_;  // of the field, object space
  float eta_;
  Rgb sigmaA_;
  bool internalEmission_;
  const Accel* accel_ = nullptr;
  int powerSamples_;
  FacePowers powers_;
  float meanPowerPerArea_ = 0;
  mutable std::atomic<std::uint64_t> escapes_{0};
};

// The shading normal glass refracts and reflects `w` with: the interpolated normal, unless it
// puts w on the other side of the surface than the geometric normal does (silhouettes of
// smooth-shaded meshes), then the geometric one. Le_s and the path integrator share this rule,
// so both see the same surface.
inline Vec3f glassShadingNormal(const SurfaceInteraction& si, const Vec3f& w) {
  return (dot(si.ns, w) > 0) == (dot(si.n, w) > 0) ? si.ns : si.n;
}

// AreaLightSource "volume" on `shape` (placed by `worldFromObject`): reads the grid and the
// parameters; the shape's material must be "dielectric" or "interface". `warn` receives
// volumeLightWarnings' lines.
std::unique_ptr<VolumeEmitter> createVolumeEmitter(const AreaLightSpec& spec, const Shape& shape,
                                                   const Transform& worldFromObject,
                                                   MemoryBudget* memory = nullptr,
                                                   const WarningSink& warn = {});
// One line each ("file:line:column: warning: ...", at the light) for what loads but probably
// is not what was meant: a grid whose active box covers less than half of the shape's
// object-space bounds, "rgb L" on an Le or temperature grid (which ignore it), a scalar grid
// whose every value exceeds 100 (kelvin?) or a temperature grid none of whose voxels is above
// the cutoff (emission?).
std::vector<std::string> volumeLightWarnings(const AreaLightSpec& spec, const Shape& shape,
                                             const Transform& objectFromWorld,
                                             const GridSummary& grid, FieldKind kind,
                                             const EmissionParams& emission);
// One light per primitive of the emitter's shape.
std::vector<std::unique_ptr<Light>> createVolumeLights(const Shape& shape,
                                                       const VolumeEmitter& emitter);

}  // namespace molten::render
