#pragma once
// Materials and textures: what a Material directive makes, and the BxDF it gives at a point.

#include <filesystem>
#include <map>
#include <memory>
#include <string>

#include "bxdf.h"
#include "params.h"

namespace molten::render {

// Where a material and its textures are evaluated: the texture coordinates, the point (world
// space) and its geometric normal that texture mappings and "directionmix" read, and the outgoing
// direction that "mix" hashes with the point to choose one of its materials.
struct MaterialContext {
  Vec2f uv;
  Vec3f p, wo;
  Vec3f n{0, 0, 1};
};

// A texture of spectrum (Rgb) or float values.
template <class T>
class Texture {
 public:
  virtual ~Texture() = default;
  virtual T evaluate(const MaterialContext& ctx) const = 0;
  virtual bool isConstant() const { return false; }
};
using RgbTexture = Texture<Rgb>;
using FloatTexture = Texture<float>;

// The named textures of a scene; float and spectrum textures have separate names, as in pbrt-v4.
struct TextureMap {
  std::map<std::string, std::shared_ptr<const RgbTexture>> spectrum;
  std::map<std::string, std::shared_ptr<const FloatTexture>> floats;
};

// Makes the texture of a Texture directive, of `kind` "spectrum" or "float" (at `kindWhere`),
// and stores it in `textures` under `name`. `worldFromTexture` is the current transformation at
// the directive (the space of the spherical, cylindrical and planar mappings, the 3D
// checkerboard and directionmix's direction). Relative image file names resolve against `dir`.
void addTexture(TextureMap& textures, const std::string& name, const std::string& kind,
                const FileLocation& kindWhere, const std::string& className,
                const ParamList& params, const FileLocation& where,
                const Transform& worldFromTexture, const std::filesystem::path& dir);

class Material {
 public:
  virtual ~Material() = default;
  virtual Bxdf bxdf(const MaterialContext& ctx) const = 0;
  // The material that shades a point: "mix" chooses one of its two, the others are themselves.
  virtual const Material& resolve(const MaterialContext&) const { return *this; }
  // Whether shading depends on uv (so that hits can skip computing it).
  bool usesUv() const { return mapsNormals() || bxdfUsesUv(); }
  bool mapsNormals() const { return displacement || normalMap; }

  FileLocation where;  // of the Material or MakeNamedMaterial directive
  // pbrt-v4's "float displacement" (bump mapping) and "string normalmap" (a tangent-space RGB
  // image, read as a repeating linear texture), which takes precedence; surface_maps.h.
  std::shared_ptr<const FloatTexture> displacement;
  std::shared_ptr<const RgbTexture> normalMap;

 protected:
  virtual bool bxdfUsesUv() const { return false; }
};

// A float parameter of a shape or material that may name a float texture (like pbrt-v4's
// "alpha"): the texture, or a constant one of its value or `fallback`.
std::shared_ptr<const FloatTexture> floatTextureParameter(const ParamList& params,
                                                          const std::string& name, float fallback,
                                                          const TextureMap& textures);

// Named materials by name (nullptr for an "interface" one).
using NamedMaterialMap = std::map<std::string, const Material*>;

// Creates a material; returns nullptr for "interface" (a boundary without scattering). "mix"
// refers to `namedMaterials`, which must outlive it. Every other material takes
// "displacement" and "normalmap" (relative to the scene file naming it).
std::unique_ptr<Material> createMaterial(const std::string& type, const ParamList& params,
                                         const FileLocation& where, const TextureMap& textures,
                                         const NamedMaterialMap& namedMaterials = {});

// pbrt's named metal spectra (metal-Ag-eta, metal-Au-k, ...) reduced to linear Rec.709 RGB.
std::optional<Rgb> namedMetalSpectrum(const std::string& name);

}  // namespace molten::render
