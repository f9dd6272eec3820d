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
  T evaluate(const MaterialContext&) const override { return value_; }
  bool isConstant() const override { return true; }

 private:
  T value_;
};

template <class T>
using TexturePtr = std::shared_ptr<const Texture<T>>;

// pbrt-v4's 2D texture mappings from a hit to (s, t): "uv" (s, t) = (su·u + du, sv·v + dv); the
// others project the point in texture space (the inverse of the transformation at the Texture
// directive): "spherical" (θ/π, φ/2π) about the origin (θ from +z, φ from +x toward +y in
// [0, 2π)); "cylindrical" ((π + atan2(y, x))/2π, z); "planar" (du + p·v1, dv + p·v2).
class TextureMapping2D {
 public:
  enum class Kind { Uv, Spherical, Cylindrical, Planar };
  TextureMapping2D() = default;
  TextureMapping2D(Kind kind, const Transform& textureFromWorld)
      : kind_(kind), textureFromWorld_(textureFromWorld) {}
  static TextureMapping2D uv(float su, float sv, float du, float dv) {
    TextureMapping2D m;
    m.scale_ = {su, sv};
    m.delta_ = {du, dv};
    return m;
  }
  static TextureMapping2D planar(const Transform& textureFromWorld, const Vec3f& vs,
                                 const Vec3f& vt, float ds, float dt) {
    TextureMapping2D m(Kind::Planar, textureFromWorld);
    m.vs_ = vs;
    m.vt_ = vt;
    m.delta_ = {ds, dt};
    return m;
  }
  Vec2f operator()(const MaterialContext& ctx) const {
    switch (kind_) {
      case Kind::Uv:
        return {scale_.x * ctx.uv.x + delta_.x, scale_.y * ctx.uv.y + delta_.y};
      case Kind::Spherical: {
        const Vec3f d = normalize(textureFromWorld_.point(ctx.p));
        float phi = std::atan2(d.y, d.x);
        if (phi < 0) phi += 2 * kPi;
        return {std::acos(std::clamp(d.z, -1.f, 1.f)) * kInvPi, phi / (2 * kPi)};
      }
      case Kind::Cylindrical: {
        const Vec3f p = textureFromWorld_.point(ctx.p);
        return {(kPi + std::atan2(p.y, p.x)) / (2 * kPi), p.z};
      }
      case Kind::Planar: {
        const Vec3f p = textureFromWorld_.point(ctx.p);
        return {delta_.x + dot(p, vs_), delta_.y + dot(p, vt_)};
      }
    }
    return {};
  }

 private:
  Kind kind_ = Kind::Uv;
  Transform textureFromWorld_;
  Vec2f scale_{1, 1}, delta_{0, 0};
  Vec3f vs_{1, 0, 0}, vt_{0, 1, 0};
};

TextureMapping2D readMapping2D(const ParamList& params, const Transform& worldFromTexture) {
  const std::string mapping = params.getString("mapping", "uv");
  const Transform textureFromWorld = worldFromTexture.inverse();
  if (mapping == "uv")
    return TextureMapping2D::uv(params.getFloat("uscale", 1), params.getFloat("vscale", 1),
                                params.getFloat("udelta", 0), params.getFloat("vdelta", 0));
  if (mapping == "spherical") return {TextureMapping2D::Kind::Spherical, textureFromWorld};
  if (mapping == "cylindrical") return {TextureMapping2D::Kind::Cylindrical, textureFromWorld};
  if (mapping == "planar")
    return TextureMapping2D::planar(textureFromWorld,
                                    params.getPoint3("v1").value_or(Vec3f(1, 0, 0)),
                                    params.getPoint3("v2").value_or(Vec3f(0, 1, 0)),
                                    params.getFloat("udelta", 0), params.getFloat("vdelta", 0));
  throw InputError(params.find("mapping")->where,
                   "unsupported texture mapping; supported: uv, spherical, cylindrical, planar",
                   mapping);
}

// pbrt-v4's checkerboard: tex1 where the sum of the integer parts of the coordinates is even,
// over (s, t) of a 2D mapping or (dimension 3) over the point in texture space.
template <class T>
class CheckerboardTexture final : public Texture<T> {
 public:
  using Mapping = std::variant<TextureMapping2D, Transform>;  // 2D, or texture from world
  CheckerboardTexture(TexturePtr<T> tex1, TexturePtr<T> tex2, Mapping mapping)
      : tex1_(std::move(tex1)), tex2_(std::move(tex2)), mapping_(std::move(mapping)) {}
  T evaluate(const MaterialContext& ctx) const override {
    return (parity(ctx) % 2 == 0 ? tex1_ : tex2_)->evaluate(ctx);
  }

 private:
  long parity(const MaterialContext& ctx) const {
    if (const auto* map2D = std::get_if<TextureMapping2D>(&mapping_)) {
      const Vec2f st = (*map2D)(ctx);
      return long(std::floor(st.x)) + long(std::floor(st.y));
    }
    const Vec3f p = std::get<Transform>(mapping_).point(ctx.p);
    return long(std::floor(p.x)) + long(std::floor(p.y)) + long(std::floor(p.z));
  }
  TexturePtr<T> tex1_, tex2_;
  Mapping mapping_;
};

// pbrt-v4's "scale": tex · scale, both textures.
template <class T>
class ScaleTexture final : public Texture<T> {
 public:
  ScaleTexture(TexturePtr<T> tex, TexturePtr<float> scale)
      : tex_(std::move(tex)), scale_(std::move(scale)) {}
  T evaluate(const MaterialContext& ctx) const override {
    return tex_->evaluate(ctx) * scale_->evaluate(ctx);
  }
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
  T evaluate(const MaterialContext& ctx) const override {
    const float a = amount_->evaluate(ctx);
    return tex1_->evaluate(ctx) * (1 - a) + tex2_->evaluate(ctx) * a;
  }
  bool isConstant() const override {
    return tex1_->isConstant() && tex2_->isConstant() && amount_->isConstant();
  }

 private:
  TexturePtr<T> tex1_, tex2_;
  TexturePtr<float> amount_;
};

// pbrt-v4's "directionmix": a·tex1 + (1 − a)·tex2 with a = |n·dir|, n the geometric normal.
template <class T>
class DirectionMixTexture final : public Texture<T> {
 public:
  DirectionMixTexture(TexturePtr<T> tex1, TexturePtr<T> tex2, const Vec3f& dir)
      : tex1_(std::move(tex1)), tex2_(std::move(tex2)), dir_(dir) {}
  T evaluate(const MaterialContext& ctx) const override {
    const float a = absDot(ctx.n, dir_);
    return tex1_->evaluate(ctx) * a + tex2_->evaluate(ctx) * (1 - a);
  }

 private:
  TexturePtr<T> tex1_, tex2_;
  Vec3f dir_;  // unit, world space
};

// pbrt-v4's "bilerp": v00 at (s, t) = (0, 0), v10 at (1, 0), v01 at (0, 1), v11 at (1, 1).
template <class T>
class BilerpTexture final : public Texture<T> {
 public:
  BilerpTexture(std::array<T, 4> v, TextureMapping2D mapping) : v_(v), mapping_(mapping) {}
  T evaluate(const MaterialContext& ctx) const override {
    const Vec2f st = mapping_(ctx);
    return v_[0] * ((1 - st.x) * (1 - st.y)) + v_[1] * ((1 - st.x) * st.y) +
           v_[2] * (st.x * (1 - st.y)) + v_[3] * (st.x * st.y);
  }

 private:
  std::array<T, 4> v_;  // v00, v01, v10, v11
  TextureMapping2D mapping_;
};

// pbrt-v4's "imagemap": bilinear lookup at (s, t) of its 2D mapping, t flipped so t = 0 is the
// image's bottom row. PNGs are sRGB-decoded unless "encoding" is "linear"; EXRs are linear. A
// float imagemap reads the first channel, as pbrt-v4's does.
template <class T>
class ImageTexture final : public Texture<T> {
 public:
  enum class Wrap { Repeat, Clamp, Black };
  ImageTexture(std::shared_ptr<const Image> image, Wrap wrap, float scale, bool invert,
               TextureMapping2D mapping)
      : image_(std::move(image)), wrap_(wrap), scale_(scale), invert_(invert), mapping_(mapping) {}
  T evaluate(const MaterialContext& ctx) const override {
    const Vec2f st = mapping_(ctx);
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
  TextureMapping2D mapping_;
};

template <class T>
TexturePtr<T> createImageTexture(const ParamList& params, const FileLocation& where,
                                 TextureMapping2D mapping, const std::filesystem::path& dir) {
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
                                           params.getBool("invert", false), mapping);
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
                            const Transform& worldFromTexture, const std::filesystem::path& dir) {
  if (className == "imagemap")
    return createImageTexture<T>(params, where, readMapping2D(params, worldFromTexture), dir);
  if (className == "constant") return valueOrTexture(params, "value", T(1), textures);
  if (className == "scale") return createScaleTexture<T>(params, textures);
  if (className == "mix")
    return std::make_shared<MixTexture<T>>(valueOrTexture(params, "tex1", T(0), textures),
                                           valueOrTexture(params, "tex2", T(1), textures),
                                           valueOrTexture(params, "amount", 0.5f, textures));
  if (className == "directionmix") {
    const Vec3f dir = worldFromTexture.vector(params.getPoint3("dir").value_or(Vec3f(0, 1, 0)));
    if (lengthSquared(dir) == 0)
      throw InputError(params.find("dir")->where, "directionmix: dir must not be zero");
    return std::make_shared<DirectionMixTexture<T>>(valueOrTexture(params, "tex1", T(0), textures),
                                                    valueOrTexture(params, "tex2", T(1), textures),
                                                    normalize(dir));
  }
  if (className == "bilerp") {
    auto corner = [&](const char* name, float fallback) {
      return readValue<T>(params, name).value_or(T(fallback));
    };
    return std::make_shared<BilerpTexture<T>>(
        std::array<T, 4>{corner("v00", 0), corner("v01", 1), corner("v10", 0), corner("v11", 1)},
        readMapping2D(params, worldFromTexture));
  }
  if (className == "checkerboard") {
    const int dimension = params.getInt("dimension", 2);
    if (dimension != 2 && dimension != 3)
      throw InputError(params.find("dimension")->where, "checkerboard: dimension must be 2 or 3",
                       std::to_string(dimension));
    using Mapping = typename CheckerboardTexture<T>::Mapping;
    return std::make_shared<CheckerboardTexture<T>>(
        valueOrTexture(params, "tex1", T(1), textures),
        valueOrTexture(params, "tex2", T(0), textures),
        dimension == 2 ? Mapping(readMapping2D(params, worldFromTexture))
                       : Mapping(worldFromTexture.inverse()));
  }
  throw InputError(where,
                   "unsupported texture class; supported: constant, scale, mix, directionmix, "
                   "bilerp, checkerboard, imagemap",
                   className);
}

Rgb clamp01(const Rgb& c) {
  return {std::clamp(c.r, 0.f, 1.f), std::clamp(c.g, 0.f, 1.f), std::clamp(c.b, 0.f, 1.f)};
}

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

// A microfacet roughness as pbrt-v4's dielectric, conductor and coated materials read it: `<prefix>
// uroughness` and `<prefix>vroughness`, each `<prefix>roughness` (0) when absent, values or
// float textures, remapped to the GGX alpha unless "remaproughness" is false.
class RoughnessTextures {
 public:
  RoughnessTextures(const ParamList& params, const std::string& prefix, const TextureMap& textures)
      : u_(read(params, prefix, "uroughness", textures)),
        v_(read(params, prefix, "vroughness", textures)),
        remap_(params.getBool("remaproughness", true)) {}
  TrowbridgeReitz at(const MaterialContext& ctx) const {
    const float u = std::max(0.f, u_->evaluate(ctx)), v = std::max(0.f, v_->evaluate(ctx));
    if (!remap_) return {u, v};
    return {TrowbridgeReitz::roughnessToAlpha(u), TrowbridgeReitz::roughnessToAlpha(v)};
  }
  bool isConstant() const { return u_->isConstant() && v_->isConstant(); }

 private:
  static TexturePtr<float> read(const ParamList& params, const std::string& prefix,
                                const std::string& name, const TextureMap& textures) {
    const std::string given = params.find(prefix + name) ? prefix + name : prefix + "roughness";
    TexturePtr<float> t = valueOrTexture(params, given, 0.f, textures);
    if (t->isConstant() && t->evaluate({}) < 0)
      throw InputError(params.find(given)->where, given + " must not be negative");
    return t;
  }
  TexturePtr<float> u_, v_;
  bool remap_;
};

// A dielectric's index `name` (1.5): a float, or a spectrum (named glass, file, list) at its
// d-line index; > 0.
float readEta(const ParamList& params, const std::string& name, const std::string& type) {
  const Param* etaParam = params.find(name);
  float eta;
  if (etaParam && etaParam->type != "float") {
    if (auto spectrum = params.getSpectrum(name, namedGlassIor, kGlassNames)) {
      eta = float(spectrum->at(587.6));  // the d line, as for the named glasses
    } else {
      const auto rgb = params.getRgb(name, SpectrumType::Unbounded, namedGlassIor, kGlassNames);
      if (!rgb || rgb->r != rgb->g || rgb->g != rgb->b)
        throw InputError(etaParam->where, type + " " + name +
                                              " must be a float, a spectrum or a named glass "
                                              "spectrum");
      eta = rgb->g;
    }
  } else {
    eta = params.getFloat(name, 1.5f);
  }
  if (!(eta > 0)) throw InputError(params.find(name)->where, type + " " + name + " must be > 0");
  return eta;
}

// The complex index of a conductor as pbrt-v4's conductor materials read it: `<prefix>eta` and
// `<prefix>k` (rgb, named metal, spectra or spectrum textures; copper by default), or
// "reflectance" r (eta = 1, k = 2 sqrt(r) / sqrt(1 - r), as pbrt-v4's artist-friendly form);
// divided by the index `outsideEta` of the dielectric above it, as pbrt-v4 does under a coat.
// When both are spectra the per-channel pair is fitted to pbrt-v4's spectral Fresnel
// reflectance (spectrum.h, conductorRgb).
class ConductorTextures {
 public:
  ConductorTextures(const ParamList& params, const std::string& prefix, float outsideEta,
                    const TextureMap& textures, const FileLocation& where)
      : roughness_(params, prefix, textures), outsideEta_(outsideEta) {
    const std::string etaName = prefix + "eta", kName = prefix + "k";
    if (params.find("reflectance")) {
      if (params.find(etaName) || params.find(kName))
        throw InputError(where, "conductor: give \"reflectance\" or \"" + etaName + "\" and \"" +
                                    kName + "\", not both");
      reflectance_ = valueOrTexture(params, "reflectance", Rgb(1), textures);
      return;
    }
    const auto etaSpectrum = params.getSpectrum(etaName, namedMetalSpectrum, kMetalNames);
    const auto kSpectrum = params.getSpectrum(kName, namedMetalSpectrum, kMetalNames);
    if (etaSpectrum && kSpectrum) {
      const ConductorRgb fit = conductorRgb(*etaSpectrum, *kSpectrum, outsideEta);
      eta_ = std::make_shared<ConstantTexture<Rgb>>(fit.eta);
      k_ = std::make_shared<ConstantTexture<Rgb>>(fit.k);
      scale_ = fit.scale;
      return;
    }
    eta_ = relative(params, etaName, *namedMetalSpectrum("metal-Cu-eta"), textures);
    k_ = relative(params, kName, *namedMetalSpectrum("metal-Cu-k"), textures);
  }
  ConductorBxdf at(const MaterialContext& ctx) const {
    ConductorBxdf b;
    b.distribution = roughness_.at(ctx);
    b.scale = scale_;
    if (reflectance_) {
      const Rgb r = reflectance_->evaluate(ctx);
      auto kOf = [](float c) {
        c = std::clamp(c, 0.f, 0.9999f);
        return 2 * std::sqrt(c) / std::sqrt(1 - c);
      };
      b.eta = Rgb(1 / outsideEta_);
      b.k = Rgb(kOf(r.r), kOf(r.g), kOf(r.b)) / outsideEta_;
    } else {
      b.eta = eta_->evaluate(ctx);
      b.k = k_->evaluate(ctx);
    }
    return b;
  }
  bool isConstant() const {
    return roughness_.isConstant() &&
           (reflectance_ ? reflectance_->isConstant() : eta_->isConstant() && k_->isConstant());
  }

 private:
  // A value or spectrum texture divided by the outside index.
  TexturePtr<Rgb> relative(const ParamList& params, const std::string& name, const Rgb& fallback,
                           const TextureMap& textures) const {
    if (!params.getTextureName(name))
      return std::make_shared<ConstantTexture<Rgb>>(
          params.getRgb(name, SpectrumType::Unbounded, namedMetalSpectrum, kMetalNames)
              .value_or(fallback) /
          outsideEta_);
    TexturePtr<Rgb> t = valueOrTexture(params, name, fallback, textures);
    if (outsideEta_ == 1) return t;
    return std::make_shared<ScaleTexture<Rgb>>(
        std::move(t), std::make_shared<ConstantTexture<float>>(1 / outsideEta_));
  }
  RoughnessTextures roughness_;
  float outsideEta_;
  TexturePtr<Rgb> eta_, k_, reflectance_;  // eta and k, or reflectance
  Rgb scale_ = Rgb(1);
};

struct DielectricTextures {
  float eta;
  RoughnessTextures roughness;
  DielectricBxdf at(const MaterialContext& ctx) const { return {eta, roughness.at(ctx)}; }
  bool isConstant() const { return roughness.isConstant(); }
};

struct DiffuseTextures {
  TexturePtr<Rgb> reflectance;
  DiffuseBxdf at(const MaterialContext& ctx) const { return {clamp01(reflectance->evaluate(ctx))}; }
  bool isConstant() const { return reflectance->isConstant(); }
};

// The coat and slab of pbrt-v4's coated materials, over a base BxDF: the coat's roughness and
// index are named with `prefix` ("" for coateddiffuse, "interface." for coatedconductor);
// thickness (0.01), albedo (0), g (0) and the roughness may be textures.
class Coat {
 public:
  Coat(const ParamList& params, const std::string& type, const std::string& prefix,
       const TextureMap& textures)
      : roughness_(params, prefix, textures),
        eta_(readEta(params, prefix + "eta", type)),
        thickness_(valueOrTexture(params, "thickness", 0.01f, textures)),
        g_(valueOrTexture(params, "g", 0.f, textures)),
        albedo_(valueOrTexture(params, "albedo", Rgb(0), textures)),
        maxDepth_(params.getInt("maxdepth", 10)),
        nSamples_(params.getInt("nsamples", 1)) {
    if (g_->isConstant() && !(std::fabs(g_->evaluate({})) < 1))
      throw InputError(params.find("g")->where, type + ": g must be in (-1, 1)");
    if (maxDepth_ < 1 || nSamples_ < 1) {
      const Param* bad = params.find(maxDepth_ < 1 ? "maxdepth" : "nsamples");
      throw InputError(bad->where, type + ": maxdepth and nsamples must be >= 1");
    }
  }
  template <class Base>
  CoatedBxdf<Base> over(const Base& base, const MaterialContext& ctx) const {
    // pbrt-v4 keeps the thickness above 0 the same way; a textured g is kept off ±1, where the
    // phase function degenerates.
    constexpr float kMaxG = 0.999f;
    return {DielectricBxdf{eta_, roughness_.at(ctx)},
            base,
            std::max(thickness_->evaluate(ctx), std::numeric_limits<float>::min()),
            clamp01(albedo_->evaluate(ctx)),
            std::clamp(g_->evaluate(ctx), -kMaxG, kMaxG),
            maxDepth_,
            nSamples_};
  }
  bool isConstant() const {
    return roughness_.isConstant() && thickness_->isConstant() && g_->isConstant() &&
           albedo_->isConstant();
  }
  float eta() const { return eta_; }

 private:
  RoughnessTextures roughness_;
  float eta_;
  TexturePtr<float> thickness_, g_;
  TexturePtr<Rgb> albedo_;
  int maxDepth_, nSamples_;
};

// A material whose BxDF its textures give at each point (the *Textures above).
template <class Textures>
class TexturedMaterial final : public Material {
 public:
  explicit TexturedMaterial(Textures textures) : textures_(std::move(textures)) {}
  Bxdf bxdf(const MaterialContext& ctx) const override { return textures_.at(ctx); }
  bool bxdfUsesUv() const override { return !textures_.isConstant(); }

 private:
  Textures textures_;
};

// pbrt-v4's "coateddiffuse" and "coatedconductor": a coat over a textured base.
template <class Textures>
class CoatedMaterial final : public Material {
 public:
  CoatedMaterial(Coat coat, Textures base) : coat_(std::move(coat)), base_(std::move(base)) {}
  Bxdf bxdf(const MaterialContext& ctx) const override { return coat_.over(base_.at(ctx), ctx); }
  bool bxdfUsesUv() const override { return !coat_.isConstant() || !base_.isConstant(); }

 private:
  Coat coat_;
  Textures base_;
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
    return DiffuseTransmissionBxdf{clamp01(reflectance_->evaluate(ctx) * scale_),
                                   clamp01(transmittance_->evaluate(ctx) * scale_)};
  }

 private:
  bool bxdfUsesUv() const override {
    return !reflectance_->isConstant() || !transmittance_->isConstant();
  }
  std::shared_ptr<const RgbTexture> reflectance_, transmittance_;
  float scale_;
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
    const float amount = amount_->evaluate(ctx);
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
                const Transform& worldFromTexture, const std::filesystem::path& dir) {
  if (kind == "spectrum")
    textures.spectrum[name] =
        createTexture<Rgb>(className, params, where, textures, worldFromTexture, dir);
  else if (kind == "float")
    textures.floats[name] =
        createTexture<float>(className, params, where, textures, worldFromTexture, dir);
  else
    throw InputError(kindWhere, "unsupported texture type; supported: spectrum, float", kind);
}

namespace {

std::unique_ptr<Material> createScattering(const std::string& type, const ParamList& params,
                                           const FileLocation& where, const TextureMap& textures,
                                           const NamedMaterialMap& namedMaterials) {
  if (type == "diffuse")
    return std::make_unique<TexturedMaterial<DiffuseTextures>>(
        DiffuseTextures{valueOrTexture(params, "reflectance", Rgb(0.5f), textures)});
  if (type == "dielectric")
    return std::make_unique<TexturedMaterial<DielectricTextures>>(
        DielectricTextures{readEta(params, "eta", type), {params, "", textures}});
  if (type == "conductor")
    return std::make_unique<TexturedMaterial<ConductorTextures>>(
        ConductorTextures(params, "", 1, textures, where));
  if (type == "thindielectric")
    return std::make_unique<UniformMaterial<ThinDielectricBxdf>>(
        ThinDielectricBxdf{readEta(params, "eta", type)});
  if (type == "diffusetransmission")
    return std::make_unique<DiffuseTransmissionMaterial>(
        valueOrTexture(params, "reflectance", Rgb(0.25f), textures),
        valueOrTexture(params, "transmittance", Rgb(0.25f), textures), params.getFloat("scale", 1));
  if (type == "mix") return createMix(params, where, textures, namedMaterials);
  if (type == "coateddiffuse")
    return std::make_unique<CoatedMaterial<DiffuseTextures>>(
        Coat(params, type, "", textures),
        DiffuseTextures{valueOrTexture(params, "reflectance", Rgb(0.5f), textures)});
  if (type == "coatedconductor") {
    Coat coat(params, type, "interface.", textures);
    ConductorTextures base(params, "conductor.", coat.eta(), textures, where);
    return std::make_unique<CoatedMaterial<ConductorTextures>>(std::move(coat), std::move(base));
  }
  if (type == "interface") return nullptr;
  throw InputError(where,
                   "unsupported material type; supported: diffuse, diffusetransmission, "
                   "coateddiffuse, coatedconductor, dielectric, thindielectric, conductor, mix, "
                   "interface",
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
                                             false, TextureMapping2D::uv(1, 1, 0, 0));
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
