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
  // Whether bxdf() depends on where it is evaluated (so that hits can skip computing uv).
  virtual bool usesUv() const { return false; }
  FileLocation where;  // of the Material or MakeNamedMaterial directive
};

// Named materials by name (nullptr for an "interface" one).
using NamedMaterialMap = std::map<std::string, const Material*>;

// Creates a material; returns nullptr for "interface" (a boundary without scattering). "mix"
// refers to `namedMaterials`, which must outlive it.
std::unique_ptr<Material> createMaterial(const std::string& type, const ParamList& params,
                                         const FileLocation& where, const TextureMap& textures,
                                         const NamedMaterialMap& namedMaterials = {});

// pbrt's named metal spectra (metal-Ag-eta, metal-Au-k, ...) reduced to linear Rec.709 RGB.
std::optional<Rgb> namedMetalSpectrum(const std::string& name);

}  // namespace molten::render
