#include "volume_light.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <stdexcept>

#include "accel.h"
#include "area_lights.h"
#include "light_cache.h"
#include "materials.h"
#include "molten/core/interrupt.h"
#include "molten/core/progress.h"
#include "molten/grid/vdb_io.h"
#include "sampler.h"

namespace molten::render {
namespace {

// The internal-reflection chain of Le_s: segments whose weight ∏F·T is at least this are always
// traced; below it Russian roulette keeps the sum unbiased at the cost of a little noise (a
// sphere's second segment, weight F ≈ 0.04, survives 40 % of the time).
constexpr float kChainRouletteWeight = 0.1f;
// A chain trapped by total internal reflection ends after this many segments and loses the
// rest: rare on flat-shaded glass, but shading normals can let light into orbits that TIR then
// keeps (README: reference mode agrees at maxdepth >= 64).
constexpr int kMaxChainSegments = 64;

// The k-th uniform number of a chain from the caller's sample u (segment jitter and roulette).
float chainUniform(float u, int k) {
  std::uint32_t bits;
  std::memcpy(&bits, &u, sizeof bits);
  return float(mixBits(bits + 0x9e3779b97f4a7c15ull * std::uint64_t(k)) >> 40) * 0x1p-24f;
}

// The radical inverse of i in a prime base: the Halton sequence's coordinates.
float radicalInverse(std::uint32_t i, std::uint32_t base) {
  float inverse = 1.f / float(base), f = inverse, r = 0;
  for (; i > 0; i /= base, f *= inverse) r += float(i % base) * f;
  return std::min(r, kOneMinusEpsilon);
}

Rgb expRgb(const Rgb& v) { return {std::exp(v.r), std::exp(v.g), std::exp(v.b)}; }

struct VolumeEmission {
  const VolumeEmitter* emitter;
  Rgb L(const SurfaceInteraction& si, const Vec3f& w, float u) const {
    return emitter->Le(si, w, u);
  }
  float phi(const Shape&, std::uint32_t prim) const { return emitter->phi(prim); }
  bool emitsBothSides() const { return false; }  // only out of the glass (Le's n·ωo > 0)
};
static_assert(sizeof(TriangleLight<VolumeEmission>) <= 64, "a face light must stay small");

// What the grid will take in memory: OpenVDB's statistic, or else the file's size.
double gridMemoryEstimate(const std::filesystem::path& file, const std::string& name) {
  for (const GridEntry& entry : listGrids(file))
    if (entry.name == name && entry.memoryBytes > 0) return double(entry.memoryBytes);
  return double(std::filesystem::file_size(file));
}

}  // namespace

VolumeEmitter::VolumeEmitter(const Shape& shape, EmissionField field, LineIntegrator integrator,
                             const Transform& objectFromWorld, float eta, Rgb sigmaA,
                             bool internalEmission, int powerSamples)
    : shape_(&shape),
      field_(std::move(field)),
      integrator_(integrator),
      objectFromWorld_(objectFromWorld),
      eta_(eta),
      sigmaA_(sigmaA),
      internalEmission_(internalEmission),
      powerSamples_(powerSamples) {
  field_.worldBounds(boundsLo_, boundsHi_);
}

// DESIGN §3: Le_s(p, ωo) = (1 − F(cosθo, η)) / η² · (the emission of the chain behind p), with ωi
// the refraction of the outgoing ray into the interior.
Rgb VolumeEmitter::Le(const SurfaceInteraction& si, const Vec3f& wo, float u) const {
  if (!(dot(si.n, wo) > 0)) return {};  // one-sided; also a degenerate face's NaN normal
  const Vec3f ns = glassShadingNormal(si, wo);
  Vec3f wi;
  if (!refract(wo, ns, eta_, nullptr, &wi) || dot(si.n, wi) >= 0) return {};
  const Rgb Ls = interiorChain(si, wi, u) * ((1 - frDielectric(dot(ns, wo), eta_)) / sqr(eta_));
  return std::isfinite(Ls.luminance()) ? Ls : Rgb();
}

// Backwards from the entry point the chain is deterministic for smooth glass: a segment to the
// next hit q, the mirror reflection there with weight F(q) (1 under total internal reflection),
// and so on, as the path integrator's specular bounces inside would go.
Rgb VolumeEmitter::interiorChain(SurfaceInteraction si, Vec3f wi, float u) const {
  Rgb sum, weight(1);
  for (int k = 0; k < kMaxChainSegments; ++k) {
    const Vec3f origin = si.spawnOrigin(wi);
    RayHit hit;
    const bool found =
        accel_->intersect(origin, wi, std::numeric_limits<float>::infinity(), &hit);
    const float length =
        found ? molten::length(origin + wi * hit.t - si.p) : escapeLength(si.p, wi);
    sum += weight * E(si.p, wi, length, k == 0 ? u : chainUniform(u, 2 * k));
    // Another surface inside the glass, or an escape from an open mesh, ends the chain.
    if (!internalEmission_ || !found || &accel_->shape(hit) != shape_) break;
    const Vec3f wo = -wi;
    si = accel_->interaction(hit, origin, wi, false);
    if (!(dot(si.n, wo) < 0)) break;  // a face seen from its outside: not a closed interior
    const Vec3f ns = glassShadingNormal(si, wo);
    wi = reflect(wo, ns);
    if (!(dot(si.n, wi) < 0)) break;  // the shading normal reflects it out of the glass
    weight *= transmittance(length) * frDielectric(dot(ns, wo), eta_);
    const float w = weight.maxComponent();
    if (w < kChainRouletteWeight) {
      const float survive = w / kChainRouletteWeight;
      if (!(chainUniform(u, 2 * k + 1) < survive)) break;
      weight = weight / survive;
    }
  }
  return sum;
}

Rgb VolumeEmitter::E(const Vec3f& a, const Vec3f& d, float length, float u) const {
  if (!(length > 0)) return {};
  const Vec3f aObject = objectFromWorld_.point(a), dObject = objectFromWorld_.vector(d);
  const float k = molten::length(dObject);  // object units per world unit along d
  const Segment segment{Vec3d(aObject), Vec3d(dObject / k), double(length * k)};
  return field_.integrate(segment, integrator_, u) / k;
}

Rgb VolumeEmitter::transmittance(float length) const { return expRgb(sigmaA_ * -length); }

float VolumeEmitter::escapeLength(const Vec3f& p, const Vec3f& w) const {
  escapes_.fetch_add(1, std::memory_order_relaxed);
  const Vec3f o = objectFromWorld_.point(p), d = objectFromWorld_.vector(w);
  float tExit = std::numeric_limits<float>::infinity();
  for (int i = 0; i < 3; ++i) {
    if (d[i] == 0) continue;
    const float t0 = float((boundsLo_[i] - o[i]) / d[i]), t1 = float((boundsHi_[i] - o[i]) / d[i]);
    tExit = std::min(tExit, std::max(t0, t1));
  }
  return std::isfinite(tExit) ? std::max(0.f, tExit) : 0.f;
}

std::pair<double, double> VolumeEmitter::luminanceMoments(std::uint32_t prim) const {
  double sum = 0, sum2 = 0;
  // Each face's Halton points get their own random shift (Cranley-Patterson rotation): with the
  // same points on every face the faces' errors would be correlated, and the total's standard
  // error, which sums the faces' variances, would be far too small.
  const std::uint64_t h = mixBits(prim + 0x9e3779b97f4a7c15ull);
  const float shift[5] = {float(h & 0xffff) / 65536.f, float((h >> 16) & 0xffff) / 65536.f,
                          float((h >> 32) & 0xffff) / 65536.f, float(h >> 48) / 65536.f,
                          float(mixBits(h) >> 40) * 0x1p-24f};
  auto rotate = [](float u, float by) {
    return std::min(u + by - std::floor(u + by), kOneMinusEpsilon);
  };
  for (int s = 0; s < powerSamples_; ++s) {
    const std::uint32_t k = std::uint32_t(s) + 1;  // Halton index 0 is the corner (0, 0)
    const Vec2f uPoint{rotate(radicalInverse(k, 2), shift[0]),
                       rotate(radicalInverse(k, 3), shift[1])};
    const Vec2f uDir{rotate(radicalInverse(k, 5), shift[2]),
                     rotate(radicalInverse(k, 7), shift[3])};
    SurfaceInteraction si;
    if (std::holds_alternative<TriangleMesh>(shape_->geometry)) {
      const auto b = sampleUniformTriangle(uPoint);
      si = shape_->interaction(prim, b[1], b[2], {}, {}, 0, false);
    } else {
      const Sphere& sphere = std::get<Sphere>(shape_->geometry);
      si = shape_->interaction(0, 0, 0, sphere.center + sampleUniformSphere(uPoint) * sphere.radius,
                               {}, 0, false);
    }
    const Vec3f wo = Frame::fromZ(si.n).fromLocal(sampleCosineHemisphere(uDir));
    const double L = Le(si, wo, rotate(radicalInverse(k, 11), shift[4])).luminance();
    sum += L;
    sum2 += L * L;
  }
  const double n = powerSamples_, mean = sum / n;
  return {mean, n > 1 ? std::max(0.0, (sum2 - n * mean * mean) / (n - 1)) : 0.0};
}

void VolumeEmitter::attach(const Accel& accel) { accel_ = &accel; }

FacePowers VolumeEmitter::estimateFacePowers(bool quiet,
                                             const std::function<bool()>& stopRequested) const {
  const std::size_t n = shape_->primitiveCount();
  FacePowers out;
  out.power.assign(n, 0.f);
  std::vector<double> variance(n, 0.0);
  Progress progress("light power", n, "faces", 1, quiet || n < 10000);
  std::atomic<bool> stopped{false};
  // Chunks of about 16K Le evaluations (1024 faces at the default 16 samples): milliseconds,
  // so that a stop request is seen soon.
  const std::size_t grain = std::max<std::size_t>(1, 16384 / std::size_t(powerSamples_));
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, grain),
                    [&](const tbb::blocked_range<std::size_t>& r) {
                      if (stopped || (stopRequested && stopRequested())) {
                        stopped = true;
                        return;
                      }
                      for (std::size_t prim = r.begin(); prim != r.end(); ++prim) {
                        const auto [mean, var] = luminanceMoments(std::uint32_t(prim));
                        const double scale = kPi * shape_->area(std::uint32_t(prim));
                        out.power[prim] = float(scale * mean);
                        variance[prim] = scale * scale * var / powerSamples_;
                      }
                      progress.add(r.size());
                    },
                    tbb::simple_partitioner());
  progress.finish();
  if (stopped) throw Interrupted("while estimating the per-face light power");
  double totalVariance = 0;
  for (std::size_t prim = 0; prim < n; ++prim) {
    out.total += out.power[prim];
    totalVariance += variance[prim];
  }
  out.relativeStandardError = powerSamples_ < 2 ? std::numeric_limits<double>::quiet_NaN()
                              : out.total > 0   ? std::sqrt(totalVariance) / out.total
                                                : 0.0;
  return out;
}

void VolumeEmitter::setFacePowers(FacePowers powers) {
  if (powers.power.size() != shape_->primitiveCount())
    throw std::invalid_argument("VolumeEmitter::setFacePowers: one power per primitive needed");
  powers_ = std::move(powers);
  double area = 0;
  for (std::uint32_t prim = 0; prim < powers_.power.size(); ++prim) area += shape_->area(prim);
  meanPowerPerArea_ = area > 0 ? float(powers_.total / area) : 0.f;
}

float VolumeEmitter::phi(std::uint32_t prim) const {
  return powerEstimate(prim) + 0.1f * meanPowerPerArea_ * shape_->area(prim);
}

// The shape's bounds in its object space, where the grid lives.
Bounds3f objectBounds(const Shape& shape, const Transform& objectFromWorld) {
  Bounds3f b;
  if (const auto* mesh = std::get_if<TriangleMesh>(&shape.geometry)) {
    for (const Vec3f& p : mesh->p) b.extend(objectFromWorld.point(p));
  } else {
    const Sphere& sphere = std::get<Sphere>(shape.geometry);
    const Vec3f center = objectFromWorld.point(sphere.center);
    const float radius = sphere.radius * length(objectFromWorld.vector({1, 0, 0}));
    b.extend(center - Vec3f(radius, radius, radius));
    b.extend(center + Vec3f(radius, radius, radius));
  }
  return b;
}

std::string describeBox(const Vec3f& lo, const Vec3f& hi) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "[%g %g %g] .. [%g %g %g]", lo.x, lo.y, lo.z, hi.x, hi.y, hi.z);
  return buf;
}

std::vector<std::string> volumeLightWarnings(const AreaLightSpec& spec, const Shape& shape,
                                             const Transform& objectFromWorld,
                                             const GridSummary& grid, FieldKind kind,
                                             const EmissionParams& emission) {
  std::vector<std::string> warnings;
  auto warn = [&](const std::string& what) {
    warnings.push_back(spec.where.str() + ": warning: VolumeLight: " + what);
  };
  const std::string gridName = "the grid '" + grid.name + "'";
  const Bounds3f shapeBox = objectBounds(shape, objectFromWorld);
  const Vec3f gridLo(float(grid.worldBounds[0]), float(grid.worldBounds[1]),
                     float(grid.worldBounds[2]));
  const Vec3f gridHi(float(grid.worldBounds[3]), float(grid.worldBounds[4]),
                     float(grid.worldBounds[5]));
  double shapeVolume = 1, covered = 1;
  for (int i = 0; i < 3; ++i) {
    shapeVolume *= double(shapeBox.hi[i]) - shapeBox.lo[i];
    covered *= std::max(0.0, double(std::min(gridHi[i], shapeBox.hi[i])) -
                                 double(std::max(gridLo[i], shapeBox.lo[i])));
  }
  if (grid.empty)
    warn(gridName + " has no active voxels: the glass stays dark");
  else if (shapeVolume > 0 && covered < 0.5 * shapeVolume)
    warn("the active box " + describeBox(gridLo, gridHi) + " of " + gridName + " covers " +
         std::to_string(int(std::floor(100 * covered / shapeVolume))) +
         "% of the shape's bounds " + describeBox(shapeBox.lo, shapeBox.hi) +
         " (the grid lives in the shape's object space, before its transform)");
  if (spec.params.find("L") && kind != FieldKind::Scalar)
    warn(std::string("\"rgb L\" is ignored: ") + gridName +
         (kind == FieldKind::Rgb ? " is a Vec3f grid, whose values are the colour"
                                 : " holds temperatures, whose colour is the blackbody's") +
         " (\"float scale\" applies)");
  char range[96];
  std::snprintf(range, sizeof range, "%g to %g", grid.minValue, grid.maxValue);
  if (kind == FieldKind::Scalar && !grid.empty && grid.minValue > 100)
    warn(gridName + " holds " + range +
         ", values that look like temperatures in kelvin but are rendered as emission (a "
         "temperature grid must be named 'temperature')");
  const auto kelvin = [&](double v) {
    return (v - emission.temperatureOffset) * emission.temperatureScale;
  };
  if (kind == FieldKind::Temperature && !grid.empty &&
      std::max(kelvin(grid.minValue), kelvin(grid.maxValue)) <= emission.temperatureCutoff)
    warn(gridName + " holds " + range + ", no voxel above the temperaturecutoff of " +
         std::to_string(int(emission.temperatureCutoff)) +
         " K after temperatureoffset and temperaturescale: values that look like emission, "
         "which a float grid named 'emission' would render");
  return warnings;
}

namespace {

// The refractive index of the glass around the VolumeLight: its shape's smooth "dielectric",
// or 1 for "interface" (no material).
float volumeLightEta(const AreaLightSpec& spec, const Shape& shape) {
  if (!shape.material) return 1;  // "interface"
  const Bxdf bxdf = shape.material->bxdf({});
  const auto* dielectric = std::get_if<DielectricBxdf>(&bxdf);
  if (!dielectric)
    throw InputError(shape.where,
                     "AreaLightSource \"volume\" (" + spec.where.str() +
                         ") needs a \"dielectric\" or \"interface\" material on its shape");
  // Le_s refracts with the interpolated normals; a bump or normal map would bend the camera's
  // rays one way and the light's chain another.
  if (shape.material->mapsNormals())
    throw InputError(spec.where,
                     "AreaLightSource \"volume\" does not support a bump or normal "
                     "map on its glass (\"displacement\" or \"normalmap\" of the "
                     "Material at " +
                         shape.material->where.str() + ")");
  // Le_s follows smooth refraction and mirror reflections; rough glass would need the
  // microfacet BSDF inside the chain, which it does not model, so it is refused (also a
  // roughness texture, which varies over the surface).
  if (!dielectric->distribution.effectivelySmooth() || shape.material->usesUv())
    throw InputError(spec.where,
                     "AreaLightSource \"volume\" needs smooth glass, but the shape's "
                     "dielectric (Material at " + shape.material->where.str() +
                         ") is rough: the VolumeLight refracts through smooth glass only; "
                         "remove its \"float roughness\" (or uroughness, vroughness)");
  return dielectric->eta;
}

// The field's emission: its colour and scale, the temperature mapping and the blackbody mode.
EmissionParams emissionParams(const ParamList& params) {
  EmissionParams emission;
  emission.L = params.getRgb("L", SpectrumType::Illuminant).value_or(Rgb(1));
  emission.scale = params.getFloat("scale", 1);
  emission.temperatureOffset = params.getFloat("temperatureoffset", 0);
  emission.temperatureScale = params.getFloat("temperaturescale", 1);
  emission.temperatureCutoff = params.getFloat("temperaturecutoff", 100);
  const std::string blackbody = params.getString("blackbody", "normalized");
  if (blackbody != "normalized" && blackbody != "physical")
    throw InputError(params.find("blackbody")->where,
                     "volume light: blackbody must be normalized or physical", blackbody);
  emission.blackbodyMode =
      blackbody == "physical" ? BlackbodyMode::Physical : BlackbodyMode::Normalized;
  return emission;
}

}  // namespace

std::unique_ptr<VolumeEmitter> createVolumeEmitter(const AreaLightSpec& spec, const Shape& shape,
                                                   const Transform& worldFromObject,
                                                   MemoryBudget* memory, const WarningSink& warn) {
  const ParamList& params = spec.params;
  const float eta = volumeLightEta(spec, shape);
  const std::string name = params.getString("filename", "");
  if (name.empty()) throw InputError(spec.where, "volume light: needs \"string filename\"");
  const std::filesystem::path file = sceneFilePath(name, spec.dir);

  EmissionParams emission = emissionParams(params);
  const Param* sigmaParam = params.find("sigma_a");
  const Rgb sigmaA = sigmaParam && sigmaParam->type == "float"
                         ? Rgb(params.getFloat("sigma_a", 0))
                         : params.getRgb("sigma_a", SpectrumType::Unbounded).value_or(Rgb(0));
  if (!sigmaA.isBlack()) {
    // The field attenuates per object unit; that is one scale per world unit only when the
    // transform scales uniformly.
    const double s = worldFromObject.uniformScale();
    if (s == 0)
      throw InputError(sigmaParam->where,
                       "volume light: sigma_a needs a transform without non-uniform scale");
    emission.sigmaA = sigmaA * float(s);
  }
  LineIntegrator integrator;
  const Param* integration = params.find("integration");
  try {
    // stratified 4 is the default: at equal render time it beat exact 1.7-2.1x in MSE on the
    // speed charts (docs/BENCHMARKS.md), and stays unbiased; midpoint keeps the original's 64.
    const std::string method = params.getString("integration", "stratified");
    integrator = parseLineIntegrator(method, params.getInt("steps", method == "midpoint" ? 64 : 4));
  } catch (const UsageError& e) {
    throw InputError(integration ? integration->where : spec.where, e.what());
  }
  const bool internalEmission = params.getBool("internalemission", true);
  // 16 per face: the estimate only steers light selection (image noise did not change from 1
  // to 256 samples, docs/BENCHMARKS.md), while each sample traces the interior chain: on the
  // 118K-face snail 64 samples took 22.7 s of set-up, 16 take 6.2 s (total power within 5e-5).
  const int powerSamples = params.getInt("powersamples", 16);
  if (powerSamples < 1)
    throw InputError(params.find("powersamples")->where, "volume light: powersamples must be >= 1");

  initializeVdb();
  const std::string gridName = params.getString("grid", "emission");
  if (memory) {
    const FileLocation& where = params.find("filename")->where;
    memory->addGrid(gridMemoryEstimate(file, gridName), where,
                    "the grid '" + gridName + "' of " + file.string());
  }
  const GridPtr grid = readGrid(file, gridName);
  const GridSummary summary = summarizeGrid(*grid);
  EmissionField field(grid, emission);
  if (warn)
    for (const std::string& line : volumeLightWarnings(spec, shape, worldFromObject.inverse(),
                                                       summary, field.kind(), emission))
      warn(line);
  auto emitter = std::make_unique<VolumeEmitter>(shape, std::move(field), integrator,
                                                 worldFromObject.inverse(), eta, sigmaA,
                                                 internalEmission, powerSamples);
  emitter->gridFile = file;
  emitter->settingsKey = volumeLightKey(params, eta, worldFromObject);
  emitter->where = spec.where;
  return emitter;
}

std::vector<std::unique_ptr<Light>> createVolumeLights(const Shape& shape,
                                                       const VolumeEmitter& emitter) {
  return createShapeLights(shape, VolumeEmission{&emitter});
}

}  // namespace molten::render
