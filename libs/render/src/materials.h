#pragma once
// Materials and textures: what a Material directive makes, and the BxDF it gives at a point.

#include <filesystem>
#include <map>
#include <memory>
#include <string>

#include "bxdf.h"
#include "params.h"

namespace molten::render {

// A spectrum-valued texture, evaluated at surface texture coordinates.
class RgbTexture {
 public:
  virtual ~RgbTexture() = default;
  virtual Rgb evaluate(Vec2f uv) const = 0;
  virtual bool isConstant() const { return false; }
};

using TextureMap = std::map<std::string, std::shared_ptr<const RgbTexture>>;

// Relative image file names resolve against `dir`.
std::shared_ptr<const RgbTexture> createTexture(const std::string& className,
                                                const ParamList& params, const FileLocation& where,
                                                const TextureMap& textures,
                                                const std::filesystem::path& dir);

class Material {
 public:
  virtual ~Material() = default;
  virtual Bxdf bxdf(Vec2f uv) const = 0;
  // Whether bxdf() depends on uv (so that hits can skip computing it).
  virtual bool usesUv() const { return false; }
  FileLocation where;  // of the Material or MakeNamedMaterial directive
};

// Creates a material; returns nullptr for "interface" (a boundary without scattering).
std::unique_ptr<Material> createMaterial(const std::string& type, const ParamList& params,
                                         const FileLocation& where, const TextureMap& textures);

// pbrt's named metal spectra (metal-Ag-eta, metal-Au-k, ...) reduced to linear Rec.709 RGB.
std::optional<Rgb> namedMetalSpectrum(const std::string& name);

}  // namespace molten::render
