#include "materials.h"

#include <array>
#include <cmath>
#include <limits>
#include <type_traits>

#include "molten/image/image.h"
#include "sampler.h"

namespace molten::render {
namespace {

template <class T>
class ConstantTexture final : public Texture<T> {
 public:
  explicit ConstantTexture(T value) : value_(value) {}
  T evaluate(Vec2f) const override { return value_; }
  bool isConstant() const override { return true; }

 private:
  T value_;
};

template <class T>
using TexturePtr = std::shared_ptr<const Texture<T>>;

// pbrt-v4's uv mapping: (s, t) = (su·u + du, sv·v + dv).
struct UvMapping {
  float su = 1, sv = 1, du = 0, dv = 0;
  Vec2f operator()(Vec2f uv) const { return {su * uv.x + du, sv * uv.y + dv}; }
};

UvMapping readUvMapping(const ParamList& params, const std::string& className) {
  const std::string mapping = params.getString("mapping", "uv");
  if (mapping != "uv")
    throw InputError(params.find("mapping")->where,
                     className + ": only the \"uv\" mapping is supported", mapping);
  return {params.getFloat("uscale", 1), params.getFloat("vscale", 1), params.getFloat("udelta", 0),
          params.getFloat("vdelta", 0)};
}

// pbrt-v4's 2D checkerboard: tex1 where floor(s) + floor(t) is even.
template <class T>
class CheckerboardTexture final : public Texture<T> {
 public:
  CheckerboardTexture(TexturePtr<T> tex1, TexturePtr<T> tex2, UvMapping mapping)
      : tex1_(std::move(tex1)), tex2_(std::move(tex2)), mapping_(mapping) {}
  T evaluate(Vec2f uv) const override {
    const Vec2f st = mapping_(uv);
    const long parity = long(std::floor(st.x)) + long(std::floor(st.y));
    return (parity % 2 == 0 ? tex1_ : tex2_)->evaluate(uv);
  }

 private:
  TexturePtr<T> tex1_, tex2_;
  UvMapping mapping_;
};

// pbrt-v4's "scale": tex · scale, both textures.
template <class T>
class ScaleTexture final : public Texture<T> {
 public:
  ScaleTexture(TexturePtr<T> tex, TexturePtr<float> scale)
      : tex_(std::move(tex)), scale_(std::move(scale)) {}
  T evaluate(Vec2f uv) const override { return tex_->evaluate(uv) * scale_->evaluate(uv); }
  bool isConstant() const override { return tex_->isConstant() && scale_->isConstant(); }

 private:
  TexturePtr<T> tex_;
  TexturePtr<float> scale_;
};

// pbrt-v4's "mix": (1 − amount)·tex1 + amount·tex2.
template <class T>
class MixTexture final : public Texture<T> {
 public:
  MixTexture(TexturePtr<T> tex1, TexturePtr<T> tex2, TexturePtr<float> amount)
      : tex1_(std::move(tex1)), tex2_(std::move(tex2)), amount_(std::move(amount)) {}
  T evaluate(Vec2f uv) const override {
    const float a = amount_->evaluate(uv);
    return tex1_->evaluate(uv) * (1 - a) + tex2_->evaluate(uv) * a;
  }
  bool isConstant() const override {
    return tex1_->isConstant() && tex2_->isConstant() && amount_->isConstant();
  }

 private:
  TexturePtr<T> tex1_, tex2_;
  TexturePtr<float> amount_;
};

// pbrt-v4's "bilerp": v00 at (s, t) = (0, 0), v10 at (1, 0), v01 at (0, 1), v11 at (1, 1).
template <class T>
class BilerpTexture final : public Texture<T> {
 public:
  BilerpTexture(std::array<T, 4> v, UvMapping mapping) : v_(v), mapping_(mapping) {}
  T evaluate(Vec2f uv) const override {
    const Vec2f st = mapping_(uv);
    return v_[0] * ((1 - st.x) * (1 - st.y)) + v_[1] * ((1 - st.x) * st.y) +
           v_[2] * (st.x * (1 - st.y)) + v_[3] * (st.x * st.y);
  }

 private:
  std::array<T, 4> v_;  // v00, v01, v10, v11
  UvMapping mapping_;
};

// pbrt-v4's "imagemap": bilinear lookup with the uv mapping, t flipped so v = 0 is the image's
// bottom row. PNGs are sRGB-decoded unless "encoding" is "linear"; EXRs are linear. A float
// imagemap reads the first channel, as pbrt-v4's does.
template <class T>
class ImageTexture final : public Texture<T> {
 public:
  enum class Wrap { Repeat, Clamp, Black };
  ImageTexture(std::shared_ptr<const Image> image, Wrap wrap, float scale, bool invert,
               UvMapping mapping)
      : image_(std::move(image)), wrap_(wrap), scale_(scale), invert_(invert), mapping_(mapping) {}
  T evaluate(Vec2f uv) const override {
    const Vec2f st = mapping_(uv);
    const float s = st.x, t = 1 - st.y;
    const float x = s * float(image_->width) - 0.5f, y = t * float(image_->height) - 0.5f;
    const int xi = int(std::floor(x)), yi = int(std::floor(y));
    const float dx = x - float(xi), dy = y - float(yi);
    Rgb c = texel(xi, yi) * ((1 - dx) * (1 - dy)) + texel(xi + 1, yi) * (dx * (1 - dy)) +
            texel(xi, yi + 1) * ((1 - dx) * dy) + texel(xi + 1, yi + 1) * (dx * dy);
    c *= scale_;
    if (invert_) c = Rgb(std::max(0.f, 1 - c.r), std::max(0.f, 1 - c.g), std::max(0.f, 1 - c.b));
    if constexpr (std::is_same_v<T, float>)
      return c.r;
    else
      return c;
  }
  // pbrt-v4 folds a constant "scale" texture over an image into the image's scale, which
  // applies before "invert".
  std::shared_ptr<const ImageTexture> scaled(float factor) const {
    auto copy = std::make_shared<ImageTexture>(*this);
    copy->scale_ *= factor;
    return copy;
  }

 private:
  Rgb texel(int x, int y) const {
    const int w = image_->width, h = image_->height;
    if (wrap_ == Wrap::Repeat) {
      x = ((x % w) + w) % w;
      y = ((y % h) + h) % h;
    } else if (wrap_ == Wrap::Clamp) {
      x = std::clamp(x, 0, w - 1);
      y = std::clamp(y, 0, h - 1);
    } else if (x < 0 || y < 0 || x >= w || y >= h) {
      return {};
    }
    return {image_->at(x, y, 0), image_->at(x, y, 1), image_->at(x, y, 2)};
  }
  std::shared_ptr<const Image> image_;  // linear R, G, B
  Wrap wrap_;
  float scale_;
  bool invert_;
  UvMapping mapping_;
};

template <class T>
TexturePtr<T> createImageTexture(const ParamList& params, const FileLocation& where,
                                 const std::filesystem::path& dir) {
  const std::string name = params.getString("filename", "");
  if (name.empty()) throw InputError(where, "imagemap needs \"string filename\"");
  const std::filesystem::path file = sceneFilePath(name, dir);
  const FileLocation at = params.find("filename")->where;
  const std::string encoding =
      params.getString("encoding", file.extension() == ".png" ? "sRGB" : "linear");
  if (encoding != "sRGB" && encoding != "linear")
    throw InputError(params.find("encoding")->where, "imagemap: supported encodings: sRGB, linear",
                     encoding);
  auto rgb = std::make_shared<const Image>(readLinearRgb(file, at, encoding == "sRGB"));
  const std::string filter = params.getString("filter", "bilinear");
  if (filter != "bilinear")
    throw InputError(params.find("filter")->where, "imagemap: supported filter: bilinear", filter);
  const std::string wrap = params.getString("wrap", "repeat");
  using Wrap = typename ImageTexture<T>::Wrap;
  Wrap w;
  if (wrap == "repeat")
    w = Wrap::Repeat;
  else if (wrap == "clamp")
    w = Wrap::Clamp;
  else if (wrap == "black")
    w = Wrap::Black;
  else
    throw InputError(params.find("wrap")->where,
                     "imagemap: supported wrap modes: repeat, clamp, black", wrap);
  return std::make_shared<ImageTexture<T>>(std::move(rgb), w, params.getFloat("scale", 1),
                                           params.getBool("invert", false),
                                           readUvMapping(params, "imagemap"));
}

// A constant parameter of a texture or material: a spectrum (rgb or sampled) or a float.
template <class T>
std::optional<T> readValue(const ParamList& params, const std::string& name);
template <>
std::optional<Rgb> readValue(const ParamList& params, const std::string& name) {
  return params.getRgb(name, SpectrumType::Unbounded);
}
template <>
std::optional<float> readValue(const ParamList& params, const std::string& name) {
  const bool given = params.find(name) != nullptr;
  const float value = params.getFloat(name, 0);  // also records the name as supported
  return given ? std::optional<float>(value) : std::nullopt;
}

template <class T>
const std::map<std::string, TexturePtr<T>>& texturesOf(const TextureMap& textures) {
  if constexpr (std::is_same_v<T, float>)
    return textures.floats;
  else
    return textures.spectrum;
}

// A parameter that may be a value or the name of a texture of the same kind.
template <class T>
TexturePtr<T> valueOrTexture(const ParamList& params, const std::string& name, T fallback,
                             const TextureMap& textures) {
  if (auto texName = params.getTextureName(name)) {
    const auto& named = texturesOf<T>(textures);
    auto it = named.find(*texName);
    if (it == named.end())
      throw InputError(params.find(name)->where,
                       std::is_same_v<T, float> ? "undefined float texture"
                                                : "undefined spectrum texture",
                       *texName);
    return it->second;
  }
  return std::make_shared<ConstantTexture<T>>(readValue<T>(params, name).value_or(fallback));
}

template <class T>
TexturePtr<T> createScaleTexture(const ParamList& params, const TextureMap& textures) {
  TexturePtr<T> tex = valueOrTexture(params, "tex", T(1), textures);
  TexturePtr<float> scale = valueOrTexture(params, "scale", 1.f, textures);
  if (scale->isConstant()) {
    const float factor = scale->evaluate({});
    if (factor == 1) return tex;
    if (auto image = std::dynamic_pointer_cast<const ImageTexture<T>>(tex))
      return image->scaled(factor);
  }
  return std::make_shared<ScaleTexture<T>>(std::move(tex), std::move(scale));
}

template <class T>
TexturePtr<T> createTexture(const std::string& className, const ParamList& params,
                            const FileLocation& where, const TextureMap& textures,
                            const std::filesystem::path& dir) {
  if (className == "imagemap") return createImageTexture<T>(params, where, dir);
  if (className == "constant") return valueOrTexture(params, "value", T(1), textures);
  if (className == "scale") return createScaleTexture<T>(params, textures);
  if (className == "mix")
    return std::make_shared<MixTexture<T>>(valueOrTexture(params, "tex1", T(0), textures),
                                           valueOrTexture(params, "tex2", T(1), textures),
                                           valueOrTexture(params, "amount", 0.5f, textures));
  if (className == "bilerp") {
    auto corner = [&](const char* name, float fallback) {
      return readValue<T>(params, name).value_or(T(fallback));
    };
    return std::make_shared<BilerpTexture<T>>(
        std::array<T, 4>{corner("v00", 0), corner("v01", 1), corner("v10", 0), corner("v11", 1)},
        readUvMapping(params, "bilerp"));
  }
  if (className == "checkerboard") {
    if (params.getInt("dimension", 2) != 2)
      throw InputError(params.find("dimension")->where,
                       "checkerboard: only dimension 2 is supported");
    return std::make_shared<CheckerboardTexture<T>>(
        valueOrTexture(params, "tex1", T(1), textures),
        valueOrTexture(params, "tex2", T(0), textures), readUvMapping(params, "checkerboard"));
  }
  throw InputError(where,
                   "unsupported texture class; supported: constant, scale, mix, bilerp, "
                   "checkerboard, imagemap",
                   className);
}

Rgb clamp01(const Rgb& c) {
  return {std::clamp(c.r, 0.f, 1.f), std::clamp(c.g, 0.f, 1.f), std::clamp(c.b, 0.f, 1.f)};
}

class DiffuseMaterial final : public Material {
 public:
  explicit DiffuseMaterial(std::shared_ptr<const RgbTexture> reflectance)
      : reflectance_(std::move(reflectance)) {}
  Bxdf bxdf(const MaterialContext& ctx) const override {
    return DiffuseBxdf{clamp01(reflectance_->evaluate(ctx.uv))};
  }

 private:
  bool bxdfUsesUv() const override { return !reflectance_->isConstant(); }
  std::shared_ptr<const RgbTexture> reflectance_;
};

// pbrt-v4's "diffusetransmission": reflectance and transmittance scaled, then clamped to [0, 1].
class DiffuseTransmissionMaterial final : public Material {
 public:
  DiffuseTransmissionMaterial(std::shared_ptr<const RgbTexture> reflectance,
                              std::shared_ptr<const RgbTexture> transmittance, float scale)
      : reflectance_(std::move(reflectance)),
        transmittance_(std::move(transmittance)),
        scale_(scale) {}
  Bxdf bxdf(const MaterialContext& ctx) const override {
    return DiffuseTransmissionBxdf{clamp01(reflectance_->evaluate(ctx.uv) * scale_),
                                   clamp01(transmittance_->evaluate(ctx.uv) * scale_)};
  }

 private:
  bool bxdfUsesUv() const override {
    return !reflectance_->isConstant() || !transmittance_->isConstant();
  }
  std::shared_ptr<const RgbTexture> reflectance_, transmittance_;
  float scale_;
};

// pbrt-v4's "coateddiffuse": the reflectance may be a texture; the rest is uniform.
class CoatedDiffuseMaterial final : public Material {
 public:
  CoatedDiffuseMaterial(std::shared_ptr<const RgbTexture> reflectance, CoatedDiffuseBxdf bxdf)
      : reflectance_(std::move(reflectance)), bxdf_(bxdf) {}
  Bxdf bxdf(const MaterialContext& ctx) const override {
    CoatedDiffuseBxdf b = bxdf_;
    b.bottom.R = clamp01(reflectance_->evaluate(ctx.uv));
    return b;
  }

 private:
  bool bxdfUsesUv() const override { return !reflectance_->isConstant(); }
  std::shared_ptr<const RgbTexture> reflectance_;
  CoatedDiffuseBxdf bxdf_;
};

// A material whose BxDF does not vary over the surface.
template <class B>
class UniformMaterial final : public Material {
 public:
  explicit UniformMaterial(B bxdf) : bxdf_(bxdf) {}
  Bxdf bxdf(const MaterialContext&) const override { return bxdf_; }

 private:
  B bxdf_;
};

// pbrt-v4's "mix": at each point one of the two materials, the second with probability
// `amount`, chosen by a hash of the point and the outgoing direction (so the same hit always
// gets the same material, whatever the thread or the sample order).
class MixMaterial final : public Material {
 public:
  MixMaterial(const Material* first, const Material* second,
              std::shared_ptr<const FloatTexture> amount, std::uint64_t seed)
      : first_(first), second_(second), amount_(std::move(amount)), seed_(seed) {}
  Bxdf bxdf(const MaterialContext& ctx) const override { return resolve(ctx).bxdf(ctx); }
  const Material& resolve(const MaterialContext& ctx) const override {
    const float amount = amount_->evaluate(ctx.uv);
    if (amount <= 0) return first_->resolve(ctx);
    if (amount >= 1) return second_->resolve(ctx);
    const std::uint64_t h =
        hashValues(floatPairBits(ctx.p.x, ctx.p.y), floatPairBits(ctx.p.z, ctx.wo.x),
                   floatPairBits(ctx.wo.y, ctx.wo.z), seed_);
    const float u = float(h >> 40) * 0x1p-24f;
    return (amount < u ? *first_ : *second_).resolve(ctx);  // a mix of mixes resolves on
  }

 private:
  bool bxdfUsesUv() const override {
    return first_->usesUv() || second_->usesUv() || !amount_->isConstant();
  }
  const Material *first_, *second_;
  std::shared_ptr<const FloatTexture> amount_;
  std::uint64_t seed_;
};

constexpr const char* kMetalNames = "metal-{Ag,Al,Au,Cu,CuZn}-{eta,k}";
constexpr const char* kGlassNames = "glass-{BK7,BAF10,FK51A,LASF9,F5}";

// pbrt's named glass dispersion curves, reduced to their index at the d line (587.6 nm): this
// renderer works in RGB and does not disperse.
std::optional<Rgb> namedGlassIor(const std::string& name) {
  static const std::map<std::string, float> table = {{"glass-BK7", 1.5168f},
                                                     {"glass-BAF10", 1.6700f},
                                                     {"glass-FK51A", 1.4866f},
                                                     {"glass-LASF9", 1.8503f},
                                                     {"glass-F5", 1.6034f}};
  auto it = table.find(name);
  if (it == table.end()) return std::nullopt;
  return Rgb(it->second);
}

TrowbridgeReitz readRoughness(const ParamList& params) {
  const float roughness = params.getFloat("roughness", 0);
  float u = params.getFloat("uroughness", roughness);
  float v = params.getFloat("vroughness", roughness);
  if (u < 0 || v < 0)
    throw InputError(params.find("roughness") ? params.find("roughness")->where : FileLocation{},
                     "roughness must not be negative");
  if (params.getBool("remaproughness", true)) {
    u = TrowbridgeReitz::roughnessToAlpha(u);
    v = TrowbridgeReitz::roughnessToAlpha(v);
  }
  return {u, v};
}

// A dielectric's "eta": a float, or a spectrum (named glass, file, list) at its d-line index;
// > 0.
float readEta(const ParamList& params, const std::string& type) {
  const Param* etaParam = params.find("eta");
  float eta;
  if (etaParam && etaParam->type != "float") {
    if (auto spectrum = params.getSpectrum("eta", namedGlassIor, kGlassNames)) {
      eta = float(spectrum->at(587.6));  // the d line, as for the named glasses
    } else {
      const auto rgb = params.getRgb("eta", SpectrumType::Unbounded, namedGlassIor, kGlassNames);
      if (!rgb || rgb->r != rgb->g || rgb->g != rgb->b)
        throw InputError(etaParam->where,
                         type + " eta must be a float, a spectrum or a named glass spectrum");
      eta = rgb->g;
    }
  } else {
    eta = params.getFloat("eta", 1.5f);
  }
  if (!(eta > 0)) throw InputError(params.find("eta")->where, type + " eta must be > 0");
  return eta;
}

std::unique_ptr<Material> createMix(const ParamList& params, const FileLocation& where,
                                    const TextureMap& textures,
                                    const NamedMaterialMap& namedMaterials) {
  const std::vector<std::string> materials = params.getStrings("materials");
  const Param* names = params.find("materials");
  if (materials.size() != 2)
    throw InputError(names ? names->where : where,
                     "mix needs \"string materials\" naming two named materials");
  const Material* chosen[2];
  for (int i = 0; i < 2; ++i) {
    auto it = namedMaterials.find(materials[i]);
    if (it == namedMaterials.end())
      throw InputError(names->where, "mix: undefined named material", materials[i]);
    if (!it->second)
      throw InputError(names->where, "mix: an \"interface\" cannot be mixed", materials[i]);
    chosen[i] = it->second;
  }
  // The seed tells two mixes of the same materials apart (pbrt-v4 hashes their addresses).
  const std::uint64_t seed = (std::uint64_t(where.line) << 20) ^ std::uint64_t(where.column);
  return std::make_unique<MixMaterial>(chosen[0], chosen[1],
                                       valueOrTexture(params, "amount", 0.5f, textures), seed);
}

std::unique_ptr<Material> createCoatedDiffuse(const ParamList& params, const TextureMap& textures) {
  CoatedDiffuseBxdf bxdf;
  bxdf.top.eta = readEta(params, "coateddiffuse");
  bxdf.top.distribution = readRoughness(params);
  // pbrt-v4 keeps the thickness above 0 the same way.
  bxdf.thickness = std::max(params.getFloat("thickness", 0.01f), std::numeric_limits<float>::min());
  bxdf.albedo = clamp01(params.getRgb("albedo", SpectrumType::Unbounded).value_or(Rgb(0)));
  bxdf.g = params.getFloat("g", 0);
  if (!(bxdf.g > -1 && bxdf.g < 1))
    throw InputError(params.find("g")->where, "coateddiffuse: g must be in (-1, 1)");
  bxdf.maxDepth = params.getInt("maxdepth", 10);
  bxdf.nSamples = params.getInt("nsamples", 1);
  if (bxdf.maxDepth < 1 || bxdf.nSamples < 1) {
    const Param* bad = params.find(bxdf.maxDepth < 1 ? "maxdepth" : "nsamples");
    throw InputError(bad->where, "coateddiffuse: maxdepth and nsamples must be >= 1");
  }
  return std::make_unique<CoatedDiffuseMaterial>(
      valueOrTexture(params, "reflectance", Rgb(0.5f), textures), bxdf);
}

}  // namespace

std::optional<Rgb> namedMetalSpectrum(const std::string& name) {
  // Complex IOR averaged over the R, G and B bands of linear sRGB (the values used by RGB
  // renderers for pbrt's measured metal-*-eta / metal-*-k data).
  static const std::map<std::string, Rgb> table = {
      {"metal-Ag-eta", {0.15943f, 0.14512f, 0.13547f}},
      {"metal-Ag-k", {3.9291f, 3.1900f, 2.3808f}},
      {"metal-Al-eta", {1.65746f, 0.88037f, 0.52122f}},
      {"metal-Al-k", {9.22387f, 6.26952f, 4.83702f}},
      {"metal-Au-eta", {0.18299f, 0.42108f, 1.37340f}},
      {"metal-Au-k", {3.42420f, 2.34590f, 1.77040f}},
      {"metal-Cu-eta", {0.27105f, 0.67693f, 1.31640f}},
      {"metal-Cu-k", {3.60920f, 2.62480f, 2.29210f}},
      {"metal-CuZn-eta", {0.44400f, 0.52700f, 1.09400f}},
      {"metal-CuZn-k", {3.69500f, 2.76500f, 1.82900f}},
  };
  auto it = table.find(name);
  if (it == table.end()) return std::nullopt;
  return it->second;
}

void addTexture(TextureMap& textures, const std::string& name, const std::string& kind,
                const FileLocation& kindWhere, const std::string& className,
                const ParamList& params, const FileLocation& where,
                const std::filesystem::path& dir) {
  if (kind == "spectrum")
    textures.spectrum[name] = createTexture<Rgb>(className, params, where, textures, dir);
  else if (kind == "float")
    textures.floats[name] = createTexture<float>(className, params, where, textures, dir);
  else
    throw InputError(kindWhere, "unsupported texture type; supported: spectrum, float", kind);
}

namespace {

std::unique_ptr<Material> createScattering(const std::string& type, const ParamList& params,
                                           const FileLocation& where, const TextureMap& textures,
                                           const NamedMaterialMap& namedMaterials) {
  if (type == "diffuse")
    return std::make_unique<DiffuseMaterial>(
        valueOrTexture(params, "reflectance", Rgb(0.5f), textures));
  if (type == "dielectric") {
    DielectricBxdf bxdf;
    bxdf.eta = readEta(params, type);
    bxdf.distribution = readRoughness(params);
    return std::make_unique<UniformMaterial<DielectricBxdf>>(bxdf);
  }
  if (type == "conductor") {
    ConductorBxdf bxdf;
    if (auto r = params.getRgb("reflectance", SpectrumType::Unbounded)) {
      // pbrt-v4: an artist-friendly reflectance becomes eta = 1 and k = 2 sqrt(r) / sqrt(1 - r).
      auto kOf = [](float c) {
        c = std::clamp(c, 0.f, 0.9999f);
        return 2 * std::sqrt(c) / std::sqrt(1 - c);
      };
      bxdf.eta = Rgb(1);
      bxdf.k = {kOf(r->r), kOf(r->g), kOf(r->b)};
    } else {
      const auto etaSpectrum = params.getSpectrum("eta", namedMetalSpectrum, kMetalNames);
      const auto kSpectrum = params.getSpectrum("k", namedMetalSpectrum, kMetalNames);
      if (etaSpectrum && kSpectrum) {
        const ConductorRgb fit = conductorRgb(*etaSpectrum, *kSpectrum);
        bxdf.eta = fit.eta;
        bxdf.k = fit.k;
        bxdf.scale = fit.scale;
      } else {
        bxdf.eta = params.getRgb("eta", SpectrumType::Unbounded, namedMetalSpectrum, kMetalNames)
                       .value_or(*namedMetalSpectrum("metal-Cu-eta"));
        bxdf.k = params.getRgb("k", SpectrumType::Unbounded, namedMetalSpectrum, kMetalNames)
                     .value_or(*namedMetalSpectrum("metal-Cu-k"));
      }
    }
    bxdf.distribution = readRoughness(params);
    return std::make_unique<UniformMaterial<ConductorBxdf>>(bxdf);
  }
  if (type == "thindielectric")
    return std::make_unique<UniformMaterial<ThinDielectricBxdf>>(
        ThinDielectricBxdf{readEta(params, type)});
  if (type == "diffusetransmission")
    return std::make_unique<DiffuseTransmissionMaterial>(
        valueOrTexture(params, "reflectance", Rgb(0.25f), textures),
        valueOrTexture(params, "transmittance", Rgb(0.25f), textures), params.getFloat("scale", 1));
  if (type == "mix") return createMix(params, where, textures, namedMaterials);
  if (type == "coateddiffuse") return createCoatedDiffuse(params, textures);
  if (type == "interface") return nullptr;
  throw InputError(where,
                   "unsupported material type; supported: diffuse, diffusetransmission, "
                   "coateddiffuse, dielectric, thindielectric, conductor, mix, interface",
                   type);
}

// pbrt-v4 reads a normal map as linear RGB, bilinearly filtered and repeated, v = 0 at the
// image's bottom row (as an "imagemap" texture with the default settings).
std::shared_ptr<const RgbTexture> readNormalMap(const ParamList& params) {
  const std::string name = params.getString("normalmap", "");
  if (name.empty()) return nullptr;
  const Param* p = params.find("normalmap");
  auto image = std::make_shared<const Image>(
      readLinearRgb(sceneFilePath(name, p->dir), p->where, /*srgb=*/false));
  return std::make_shared<ImageTexture<Rgb>>(std::move(image), ImageTexture<Rgb>::Wrap::Repeat, 1.f,
                                             false, UvMapping{});
}

}  // namespace

std::shared_ptr<const FloatTexture> floatTextureParameter(const ParamList& params,
                                                          const std::string& name, float fallback,
                                                          const TextureMap& textures) {
  return valueOrTexture(params, name, fallback, textures);
}

std::unique_ptr<Material> createMaterial(const std::string& type, const ParamList& params,
                                         const FileLocation& where, const TextureMap& textures,
                                         const NamedMaterialMap& namedMaterials) {
  std::unique_ptr<Material> m = createScattering(type, params, where, textures, namedMaterials);
  // pbrt-v4's "mix" takes neither map: the material it chooses brings its own.
  if (!m || type == "mix") return m;
  if (params.find("displacement"))
    m->displacement = valueOrTexture(params, "displacement", 0.f, textures);
  m->normalMap = readNormalMap(params);
  return m;
}

}  // namespace molten::render
